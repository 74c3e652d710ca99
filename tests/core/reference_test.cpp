// The optimised path against the literal reference (reference.h), which shares no code with it.
#include "wrinkles/reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "test_mesh.h"
#include "wrinkles/procedural.h"

namespace wr {
namespace {

constexpr Smoothing kAllModes[] = {Smoothing::angle, Smoothing::uniform, Smoothing::none,
                                   Smoothing::vertex_index};

void expect_matches_reference(const std::vector<uint32_t>& indices, const std::vector<float>& rest,
                              const std::vector<float>& deformed, Smoothing mode, float eps,
                              const WeightParams& params, unsigned threads) {
  const Topology t = test::build(indices, rest, {.smoothing = mode, .weld_epsilon = eps, .block_faces = 700});
  const auto fast = test::weigh(t, deformed, params, threads);
  const ReferenceMesh m = make_reference_mesh(indices, rest.data(), rest.size() / 3, 0, mode, eps);
  std::vector<float> vertex(rest.size() / 3), face(indices.size() / 3);
  const FrameStats slow = reference_weights(vertex, face, m, deformed.data(), 0, params);
  for (size_t v = 0; v < vertex.size(); ++v)
    ASSERT_NEAR(fast.vertex[v], vertex[v], 1e-6) << to_string(mode) << " vertex " << v;
  for (size_t f = 0; f < face.size(); ++f)
    ASSERT_NEAR(fast.face[f], face[f], 1e-6) << to_string(mode) << " face " << f;
  EXPECT_EQ(fast.stats.skipped_faces, slow.skipped_faces);
  EXPECT_EQ(fast.stats.degenerate_faces, slow.degenerate_faces);
  EXPECT_EQ(fast.stats.ill_conditioned_faces, slow.ill_conditioned_faces);
  EXPECT_EQ(fast.stats.nonfinite_positions, slow.nonfinite_positions);
}

TEST(Reference, OptimisedMatchesReferenceOnABentSleeve) {
  const TubeMesh tube = make_tube({.rings = 60, .segments = 40});
  std::vector<float> deformed(tube.positions.size());
  std::vector<float> bias(tube.vertex_count());
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f), jitter(-0.003f, 0.003f);
  for (float& b : bias) b = u(rng);
  for (float degrees : {-60.0f, 35.0f, 120.0f}) {
    bend_tube(deformed.data(), tube, degrees);
    for (float& x : deformed) x += jitter(rng);
    for (Smoothing mode : kAllModes) {
      expect_matches_reference(tube.indices, tube.positions, deformed, mode, 0.0f, {}, 2);
      expect_matches_reference(tube.indices, tube.positions, deformed, mode, 0.0f,
                               {.gain_stretch = 1.7f, .gain_compress = 0.6f, .bias = bias.data()}, 3);
    }
  }
}

TEST(Reference, OptimisedMatchesReferenceWithToleranceWelding) {
  // A seam grid whose twins are 1e-6 apart, plus noise: eps = 1e-5 welds them in both paths.
  test::SeamGrid g = test::make_seam_grid(20, 7);
  for (auto [a, b] : g.twins) g.positions[3 * b + 1] += 1e-6f;
  std::vector<float> deformed = g.positions;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> jitter(-0.1f, 0.1f);
  for (float& x : deformed) x += jitter(rng);
  for (Smoothing mode : kAllModes)
    expect_matches_reference(g.indices, g.positions, deformed, mode, 1e-5f, {}, 2);
}

TEST(Reference, OptimisedMatchesReferenceOnDegenerateInput) {
  // Random soup-ish mesh over few positions: repeated vertices, zero-area faces, a NaN and an Inf
  // deformed position, an unused vertex.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> coord(0, 3);
  std::vector<float> rest;
  for (int v = 0; v < 80; ++v)
    rest.insert(rest.end(), {float(coord(rng)), float(coord(rng)), float(coord(rng))});
  std::uniform_int_distribution<uint32_t> pick(0, 78);  // vertex 79 unused
  std::vector<uint32_t> indices;
  for (int f = 0; f < 300; ++f) indices.insert(indices.end(), {pick(rng), pick(rng), pick(rng)});
  std::vector<float> deformed = rest;
  std::uniform_real_distribution<float> jitter(-0.5f, 0.5f);
  for (float& x : deformed) x += jitter(rng);
  deformed[3 * 10] = std::numeric_limits<float>::quiet_NaN();
  deformed[3 * 20 + 2] = -std::numeric_limits<float>::infinity();
  for (Smoothing mode : kAllModes) expect_matches_reference(indices, rest, deformed, mode, 0.0f, {}, 2);
}

TEST(Reference, OptimisedMatchesReferenceOnSliversFarFromTheOrigin) {
  // Triangles at x = 3000 whose apex heights straddle the sliver threshold (3001 x 2^-16 = 0.046):
  // heights 2^-12 .. 2^-2, so about half are ill-conditioned. Both paths must drop the same faces.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> exponent(-12.0f, -2.0f), unit(0.0f, 1.0f);
  std::vector<float> rest;
  std::vector<uint32_t> indices;
  for (uint32_t f = 0; f < 200; ++f) {
    const float x = 3000.0f + float(f % 20), y = float(f / 20), h = std::exp2(exponent(rng));
    rest.insert(rest.end(), {x, y, 0, x + 1, y, 0, x + unit(rng), y + h, 0.25f * h});
    indices.insert(indices.end(), {3 * f, 3 * f + 1, 3 * f + 2});
  }
  std::vector<float> deformed = rest;
  for (size_t v = 0; v < deformed.size() / 3; ++v)
    deformed[3 * v + 1] = 3.0f + 1.25f * (rest[3 * v + 1] - 3.0f);
  const Topology t = test::build(indices, rest);
  EXPECT_GT(t.ill_conditioned_face_count(), 40u);
  EXPECT_LT(t.ill_conditioned_face_count(), 160u);
  for (Smoothing mode : kAllModes) expect_matches_reference(indices, rest, deformed, mode, 0.0f, {}, 2);
}

TEST(Reference, MatchesOnPaperValue) {
  // The reference itself, on the triangle whose area halves (docs/definition.md: s = (A - A') / A = 0.5).
  const std::vector<float> rest = {0, 0, 0, 2, 0, 0, 0, 2, 0};
  const std::vector<float> deformed = {0, 0, 0, 2, 0, 0, 0, 1, 0};
  const ReferenceMesh m =
      make_reference_mesh(std::vector<uint32_t>{0, 1, 2}, rest.data(), 3, 0, Smoothing::angle);
  std::vector<float> vertex(3), face(1);
  reference_weights(vertex, face, m, deformed.data(), 0, {});
  EXPECT_DOUBLE_EQ(face[0], 0.5);
  for (float w : vertex) EXPECT_FLOAT_EQ(w, 0.5f);
}

}  // namespace
}  // namespace wr
