// Precision::compact (docs/definition.md, "Compact precision"): its tables round as documented, and a
// frame equals a double-precision evaluation of the compact definition written here from the public
// data (Topology::corner_weights, the kernel's rest areas from gpu_topology_data, group_corners), with
// its own rounding code (std::ilogb rather than the library's frexp). The bound against the exact
// kernel on real files is tests/io/compact_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "frame_layout.h"
#include "test_mesh.h"
#include "wrinkles/gpu_data.h"
#include "wrinkles/weights.h"

namespace wr {
namespace {

// A grid whose column widths grow by sqrt(2) a column (face areas over 2^20), jittered, plus pairs of
// a metre-sized and a micrometre-sized triangle (areas 2^40 apart inside one batch of 8 faces: the
// large one's inverse is out of the batch's range), and a degenerate face.
struct Mesh {
  std::vector<float> rest, deformed;
  std::vector<uint32_t> indices;
};
Mesh varied_mesh() {
  Mesh m;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> jitter(-0.1f, 0.1f);
  const int cols = 41, rows = 12;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      m.rest.insert(m.rest.end(),
                    {std::exp2(0.5f * float(c)) + jitter(rng) * std::exp2(0.5f * float(c) - 2.0f),
                     float(r) + jitter(rng), jitter(rng)});
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      const uint32_t a = uint32_t(r * cols + c), b = a + 1, d = a + uint32_t(cols), e = d + 1;
      m.indices.insert(m.indices.end(), {a, b, d, d, b, e});
    }
  for (int k = 0; k < 8; ++k) {
    // The small ones near the origin, so they are not slivers (topology.h): 1e-6 is well above 2^-16
    // of their largest coordinate.
    const float size = k % 2 ? 1e-6f : 1.0f, x = k % 2 ? 0.001f * float(k) : 10.0f * float(k),
                y = k % 2 ? 0.0f : -5.0f;
    const uint32_t v = uint32_t(m.rest.size() / 3);
    m.rest.insert(m.rest.end(), {x, y, 0, x + size, y, 0, x, y + size, 0.3f * size});
    m.indices.insert(m.indices.end(), {v, v + 1, v + 2});
  }
  m.indices.insert(m.indices.end(), {0, 0, 1});
  m.deformed = m.rest;
  for (size_t i = 0; i < m.deformed.size(); i += 3) {
    m.deformed[i] *= 1.0f + 0.2f * std::sin(m.rest[i + 1]);  // stretch and compress by rows
    m.deformed[i + 2] += 0.05f * std::cos(float(i));
  }
  return m;
}

// x rounded to 13 significant bits, to nearest (ties away from zero, as std::round).
double round13(double x) {
  const int e = std::ilogb(x);
  return std::ldexp(std::round(std::ldexp(x, 12 - e)), e - 12);
}

TEST(Compact, TablesRoundAsDocumented) {
  const Mesh m = varied_mesh();
  for (uint32_t block_faces : {0u, 100u}) {
    const Topology t = test::build(m.indices, m.rest, {.block_faces = block_faces});
    const FrameLayout& L = t.layout();
    ASSERT_EQ(L.ell_weight16.size(), L.ell_weight.size());
    for (size_t e = 0; e < L.ell_weight.size(); ++e)
      EXPECT_LE(std::fabs(double(compact_weight(L.ell_weight16[e])) - L.ell_weight[e]), 0.5 / 65535 + 1e-9);
    size_t saturated = 0;
    for (size_t b = 0; b < L.blocks.size(); ++b)
      for (uint32_t f = L.blocks[b].face_begin; f < L.blocks[b].face_end; ++f) {
        const uint8_t exponent =
            L.compact_exponent[L.compact_batch_begin[b] + (f - L.blocks[b].face_begin) / 8];
        const double inv = L.inv_rest_twice_area[f],
                     decoded = compact_inverse_value(L.compact_inverse[f], exponent);
        if (inv == 0) {
          EXPECT_EQ(L.compact_inverse[f] >> 12, 0) << "face " << f;
          continue;
        }
        // The batch's exponent is its largest rounded inverse's (biased), so the largest decodes to
        // 2^(E - 127) times [1, 2).
        const double top = std::ldexp(1.0, int(exponent) - 127);
        if (round13(inv) < std::ldexp(top, -14)) {
          EXPECT_EQ(decoded, 0.0) << "face " << f;  // out of the batch's range: contributes nothing
          ++saturated;
        } else {
          EXPECT_EQ(decoded, round13(inv)) << "face " << f;
        }
      }
    EXPECT_GT(saturated, 0u);  // the micrometre triangles
  }
}

TEST(Compact, MatchesADoubleEvaluationOfItsDefinition) {
  const Mesh m = varied_mesh();
  // One block: the kernel keeps the caller's face order, so batch k is faces 8k .. 8k + 7.
  const Topology t = test::build(m.indices, m.rest);
  ASSERT_EQ(t.layout().blocks.size(), 1u);
  GpuTopologyData g;
  gpu_topology_data(t, g);
  const size_t faces = t.face_count();
  std::vector<double> inv(faces, 0.0);
  for (size_t f0 = 0; f0 < faces; f0 += 8) {
    double top = 0;
    for (size_t f = f0; f < std::min(faces, f0 + 8); ++f)
      if (g.face_rest[2 * f + 1] != 0.0f) top = std::max(top, round13(g.face_rest[2 * f + 1]));
    for (size_t f = f0; f < std::min(faces, f0 + 8); ++f)
      if (g.face_rest[2 * f + 1] != 0.0f)
        if (const double r = round13(g.face_rest[2 * f + 1]); r >= std::ldexp(1.0, std::ilogb(top) - 14))
          inv[f] = r;  // else out of the batch's range: contributes nothing
  }
  std::vector<uint32_t> offsets, corners;
  group_corners(t, offsets, corners);
  const test::Result r = test::weigh(t, m.deformed, {.precision = Precision::compact}, 2);
  auto p = [&](uint32_t v, int k) { return double(m.deformed[3 * size_t(v) + size_t(k)]); };
  double worst = 0;
  for (size_t v = 0; v < t.vertex_count(); ++v) {
    const uint32_t grp = t.vertex_groups()[v];
    double sum = 0;
    for (uint32_t i = offsets[grp]; i < offsets[grp + 1]; ++i) {
      const uint32_t corner = corners[i], f = corner / 3;
      const uint32_t* id = &m.indices[3 * size_t(f)];
      const double e1[3] = {p(id[1], 0) - p(id[0], 0), p(id[1], 1) - p(id[0], 1), p(id[1], 2) - p(id[0], 2)};
      const double e2[3] = {p(id[2], 0) - p(id[0], 0), p(id[2], 1) - p(id[0], 1), p(id[2], 2) - p(id[0], 2)};
      const double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                   cz = e1[0] * e2[1] - e1[1] * e2[0];
      const double s =
          inv[f] == 0 ? 0 : std::max(1.0 - std::sqrt(cx * cx + cy * cy + cz * cz) * inv[f], -1.0);
      sum += std::round(double(t.corner_weights()[corner]) * 65535.0) / 65535.0 * s;
    }
    worst = std::max(worst, std::fabs(double(r.vertex[v]) - std::clamp(sum, -1.0, 1.0)));
  }
  EXPECT_LT(worst, 2e-6);  // float's rounding of the area and of the sums, nothing of the definition
}

}  // namespace
}  // namespace wr
