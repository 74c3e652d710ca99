#include "wrinkles/procedural.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>

namespace wr {

TubeMesh make_tube(const TubeDesc& desc) {
  assert(desc.rings >= 2 && desc.segments >= 3);
  TubeMesh t;
  t.rings = desc.rings;
  t.segments = desc.segments;
  t.length = desc.length;
  const uint32_t columns = desc.segments + 1;
  const size_t n = size_t(desc.rings) * columns;
  t.positions.resize(3 * n);
  t.uvs.resize(2 * n);
  t.forearm_weight.resize(n);
  for (uint32_t r = 0; r < desc.rings; ++r) {
    const float v = float(r) / float(desc.rings - 1);
    const float y = v * desc.length;
    // Skin weight of the forearm: a smoothstep across the middle 30% of the length.
    const float x = std::clamp((v - 0.35f) / 0.3f, 0.0f, 1.0f);
    const float w = x * x * (3.0f - 2.0f * x);
    for (uint32_t j = 0; j < columns; ++j) {
      // Column 0 (and its seam twin, j == segments, which takes the same angle so its position is
      // bit-identical) lies 45 degrees round from -Z: the seam runs along the underside, across the
      // compressed inner elbow, as on a real sleeve (and off the bend's plane of symmetry).
      const double a = -0.25 * std::numbers::pi +
                       2.0 * std::numbers::pi * double(j % desc.segments) / double(desc.segments);
      const size_t i = t.vertex(r, j);
      t.positions[3 * i + 0] = float(desc.radius * std::cos(a));
      t.positions[3 * i + 1] = y;
      t.positions[3 * i + 2] = float(desc.radius * std::sin(a));
      t.uvs[2 * i + 0] = float(j) / float(desc.segments);
      t.uvs[2 * i + 1] = v;
      t.forearm_weight[i] = w;
    }
  }
  t.indices.reserve(size_t(6) * (desc.rings - 1) * desc.segments);
  for (uint32_t r = 0; r + 1 < desc.rings; ++r)
    for (uint32_t j = 0; j < desc.segments; ++j) {
      // Counter-clockwise seen from outside: (ring, col), (ring+1, col), (ring, col+1), ...
      const uint32_t a = t.vertex(r, j), b = t.vertex(r + 1, j), c = t.vertex(r, j + 1),
                     d = t.vertex(r + 1, j + 1);
      t.indices.insert(t.indices.end(), {a, b, c, c, b, d});
    }
  return t;
}

void shuffle_tube(TubeMesh& tube, uint32_t seed) {
  std::mt19937 rng(seed);
  const size_t V = tube.vertex_count(), F = tube.indices.size() / 3;
  std::vector<uint32_t> to(V), faces(F);
  std::iota(to.begin(), to.end(), 0u);
  std::iota(faces.begin(), faces.end(), 0u);
  std::shuffle(to.begin(), to.end(), rng);
  std::shuffle(faces.begin(), faces.end(), rng);
  auto permute = [&](std::vector<float>& a, size_t n) {
    std::vector<float> b(a.size());
    for (size_t v = 0; v < V; ++v)
      for (size_t k = 0; k < n; ++k) b[n * to[v] + k] = a[n * v + k];
    a.swap(b);
  };
  permute(tube.positions, 3);
  permute(tube.uvs, 2);
  permute(tube.forearm_weight, 1);
  std::vector<uint32_t> indices(3 * F);
  for (size_t f = 0; f < F; ++f)
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = to[tube.indices[3 * faces[f] + k]];
  tube.indices.swap(indices);
}

void bend_tube(float* out, const TubeMesh& tube, float degrees) {
  const double phi = -double(degrees) * std::numbers::pi / 180.0;  // far half towards -Z
  const double cs = std::cos(phi), sn = std::sin(phi), pivot = 0.5 * tube.length;
  for (size_t i = 0; i < tube.vertex_count(); ++i) {
    const double x = tube.positions[3 * i], y = tube.positions[3 * i + 1] - pivot,
                 z = tube.positions[3 * i + 2];
    const double ry = y * cs - z * sn, rz = y * sn + z * cs;  // rotation about X through the pivot
    const double w = tube.forearm_weight[i];
    out[3 * i + 0] = float(x);
    out[3 * i + 1] = float(pivot + (1.0 - w) * y + w * ry);
    out[3 * i + 2] = float((1.0 - w) * z + w * rz);
  }
}

std::vector<float> tube_normals(const TubeMesh& tube) {
  std::vector<float> n(tube.positions.size());
  for (size_t i = 0; i < tube.vertex_count(); ++i) {
    const float x = tube.positions[3 * i], z = tube.positions[3 * i + 2], l = std::sqrt(x * x + z * z);
    n[3 * i] = l > 0 ? x / l : 1.0f;
    n[3 * i + 1] = 0;
    n[3 * i + 2] = l > 0 ? z / l : 0.0f;
  }
  return n;
}

}  // namespace wr
