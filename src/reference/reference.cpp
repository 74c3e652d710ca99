// The talk, literally (see reference.h). Deliberately simple and slow: it is the oracle.
#include "wrinkles/reference.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>

namespace wr {
namespace {

struct V3 {
  double x, y, z;
};
V3 sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double len(V3 a) { return std::sqrt(dot(a, a)); }

V3 load(const float* base, size_t stride, uint32_t v) {
  const float* p = reinterpret_cast<const float*>(reinterpret_cast<const char*>(base) + size_t(v) * stride);
  return {p[0], p[1], p[2]};
}
bool finite(V3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

// The definition's sliver rule, as written there: height 2A / (longest edge) below 2^-16 times the
// largest absolute rest coordinate of the three corners.
bool is_sliver(V3 a, V3 b, V3 c, double area) {
  const double longest = std::max({len(sub(b, a)), len(sub(c, b)), len(sub(a, c))});
  double largest = 0.0;
  for (const V3& p : {a, b, c}) largest = std::max({largest, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
  return 2.0 * area / longest < largest / 65536.0;
}

// Corner angle as the talk's shader would: acos of the normalised dot product, every frame.
double corner_angle(V3 at, V3 u, V3 v) {
  const V3 a = sub(u, at), b = sub(v, at);
  return std::acos(std::clamp(dot(a, b) / (len(a) * len(b)), -1.0, 1.0));
}

uint32_t root(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) v = parent[v];
  return v;
}

}  // namespace

ReferenceMesh make_reference_mesh(std::span<const uint32_t> indices, const float* rest_positions,
                                  size_t vertex_count, size_t stride, Smoothing smoothing,
                                  float weld_epsilon) {
  if (stride == 0) stride = 3 * sizeof(float);
  ReferenceMesh m;
  m.indices.assign(indices.begin(), indices.end());
  m.smoothing = smoothing;
  m.rest.resize(3 * vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) {
    const V3 p = load(rest_positions, stride, uint32_t(v));
    m.rest[3 * v] = p.x, m.rest[3 * v + 1] = p.y, m.rest[3 * v + 2] = p.z;
  }

  // Point ids, independently of welding.cpp: union-find over pairs found by an ordered map (exact)
  // or by sorting on x and sweeping (tolerance).
  std::vector<uint32_t> parent(vertex_count);
  std::iota(parent.begin(), parent.end(), 0u);
  auto unite = [&](uint32_t a, uint32_t b) {
    a = root(parent, a), b = root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  std::vector<uint32_t> finite_vertices;
  for (uint32_t v = 0; v < vertex_count; ++v) {
    const V3 p = load(rest_positions, stride, v);
    if (!std::isnan(p.x) && !std::isnan(p.y) && !std::isnan(p.z)) finite_vertices.push_back(v);
  }
  if (weld_epsilon == 0.0f) {
    std::map<std::tuple<double, double, double>, uint32_t> first;  // -0.0 == +0.0 as doubles
    for (uint32_t v : finite_vertices) {
      const V3 p = load(rest_positions, stride, v);
      auto [it, inserted] = first.emplace(std::make_tuple(p.x, p.y, p.z), v);
      if (!inserted) unite(it->second, v);
    }
  } else {
    std::erase_if(finite_vertices, [&](uint32_t v) { return !finite(load(rest_positions, stride, v)); });
    std::sort(finite_vertices.begin(), finite_vertices.end(), [&](uint32_t a, uint32_t b) {
      return load(rest_positions, stride, a).x < load(rest_positions, stride, b).x;
    });
    const double eps = weld_epsilon;
    for (size_t i = 0; i < finite_vertices.size(); ++i) {
      const V3 p = load(rest_positions, stride, finite_vertices[i]);
      for (size_t j = i + 1; j < finite_vertices.size(); ++j) {
        const V3 q = load(rest_positions, stride, finite_vertices[j]);
        if (q.x - p.x > eps) break;
        const V3 d = sub(p, q);
        if (dot(d, d) <= eps * eps) unite(finite_vertices[i], finite_vertices[j]);
      }
    }
  }
  const bool by_point = smoothing == Smoothing::angle || smoothing == Smoothing::uniform;
  m.group.resize(vertex_count);
  std::vector<uint32_t> id(vertex_count, ~0u);
  for (uint32_t v = 0; v < vertex_count; ++v) {
    if (!by_point) {
      m.group[v] = v;
      continue;
    }
    const uint32_t r = root(parent, v);
    if (id[r] == ~0u) id[r] = uint32_t(m.group_count++);
    m.group[v] = id[r];
  }
  if (!by_point) m.group_count = vertex_count;

  m.first_face.assign(vertex_count, ~0u);
  for (size_t f = 0; f * 3 < indices.size(); ++f) {
    const V3 a = load(rest_positions, stride, indices[3 * f]),
             b = load(rest_positions, stride, indices[3 * f + 1]),
             c = load(rest_positions, stride, indices[3 * f + 2]);
    const double area = 0.5 * len(cross(sub(b, a), sub(c, a)));
    if (!(std::isfinite(area) && area >= double(FLT_MIN)) || is_sliver(a, b, c, area)) continue;
    for (int k = 0; k < 3; ++k)
      if (m.first_face[indices[3 * f + k]] == ~0u) m.first_face[indices[3 * f + k]] = uint32_t(f);
  }
  return m;
}

FrameStats reference_weights(std::span<float> vertex_weights, std::span<float> face_weights,
                             const ReferenceMesh& m, const float* deformed, size_t stride,
                             const WeightParams& params) {
  if (stride == 0) stride = 3 * sizeof(float);
  const size_t vertex_count = m.group.size(), face_count = m.indices.size() / 3;
  FrameStats stats;
  std::vector<double> accumulator(m.group_count, 0.0), counter(m.group_count, 0.0);
  std::vector<double> face(face_count, 0.0);
  std::vector<unsigned char> contributed(face_count, 0);
  for (size_t f = 0; f < face_count; ++f) {
    const uint32_t i0 = m.indices[3 * f], i1 = m.indices[3 * f + 1], i2 = m.indices[3 * f + 2];
    const V3 r0{m.rest[3 * i0], m.rest[3 * i0 + 1], m.rest[3 * i0 + 2]};
    const V3 r1{m.rest[3 * i1], m.rest[3 * i1 + 1], m.rest[3 * i1 + 2]};
    const V3 r2{m.rest[3 * i2], m.rest[3 * i2 + 1], m.rest[3 * i2 + 2]};
    const V3 d0 = load(deformed, stride, i0), d1 = load(deformed, stride, i1),
             d2 = load(deformed, stride, i2);
    // Object-space and skinned areas, as in the talk's geometry shader.
    const double area_rest = 0.5 * len(cross(sub(r1, r0), sub(r2, r0)));
    const double area_now = 0.5 * len(cross(sub(d1, d0), sub(d2, d0)));
    const bool degenerate = !(std::isfinite(area_rest) && area_rest >= double(FLT_MIN));
    const bool sliver = !degenerate && is_sliver(r0, r1, r2, area_rest);
    stats.degenerate_faces += degenerate;
    stats.ill_conditioned_faces += sliver;
    if (degenerate || sliver || !finite(d0) || !finite(d1) || !finite(d2)) {
      ++stats.skipped_faces;
      continue;
    }
    const double weight = std::clamp((area_rest - area_now) / area_rest, -1.0, 1.0);
    face[f] = weight;
    contributed[f] = 1;
    const double theta[3] = {corner_angle(r0, r1, r2), corner_angle(r1, r2, r0), corner_angle(r2, r0, r1)};
    for (int c = 0; c < 3; ++c) {
      const double corner = m.smoothing == Smoothing::uniform ? 1.0 : theta[c];
      const uint32_t g = m.group[m.indices[3 * f + c]];
      accumulator[g] += corner * weight;  // RGB += weight * corner weight (additive blending)
      counter[g] += corner;               // A += corner weight
    }
  }
  for (size_t v = 0; v < vertex_count; ++v) {
    double s = 0.0;
    if (m.smoothing == Smoothing::none) {
      const uint32_t f = m.first_face[v];
      s = f != ~0u && contributed[f] ? face[f] : 0.0;
    } else {
      const uint32_t g = m.group[v];
      s = counter[g] > 0.0 ? accumulator[g] / counter[g] : 0.0;
    }
    const float bias =
        params.bias
            ? *reinterpret_cast<const float*>(reinterpret_cast<const char*>(params.bias) +
                                              v * (params.bias_stride ? params.bias_stride : sizeof(float)))
            : 0.0f;
    vertex_weights[v] = finish_weight(float(s), params.gain_stretch, params.gain_compress, bias);
    if (!finite(load(deformed, stride, uint32_t(v)))) ++stats.nonfinite_positions;
  }
  for (size_t f = 0; f < face_weights.size(); ++f) face_weights[f] = float(face[f]);
  return stats;
}

}  // namespace wr
