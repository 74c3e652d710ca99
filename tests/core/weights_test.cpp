#include "wrinkles/weights.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "test_mesh.h"
#include "wrinkles/procedural.h"

namespace wr {
namespace {

using test::build;
using test::weigh;

constexpr Smoothing kAllModes[] = {Smoothing::angle, Smoothing::uniform, Smoothing::none,
                                   Smoothing::vertex_index};

TEST(Weights, RestPoseGivesZeroEverywhereInEveryMode) {
  const TubeMesh tube = make_tube({.rings = 12, .segments = 10});
  for (Smoothing mode : kAllModes) {
    const Topology t = build(tube.indices, tube.positions, {.smoothing = mode});
    const auto r = weigh(t, tube.positions);
    for (float w : r.vertex) EXPECT_EQ(w, 0.0f) << to_string(mode);
    for (float w : r.face) EXPECT_EQ(w, 0.0f) << to_string(mode);
    EXPECT_EQ(r.stats.skipped_faces, 0u);
  }
}

// Scaling every length by s scales every area by s^2, so s_f = (A - s^2 A) / A = 1 - s^2, and every
// average of equal values is that value: s = 0.5 -> 0.75, s = 1.2 -> -0.44, s = 2 -> -3, clamped to -1.
TEST(Weights, UniformScaleGivesOneMinusScaleSquared) {
  const TubeMesh tube = make_tube({.rings = 9, .segments = 7});
  for (Smoothing mode : kAllModes) {
    const Topology t = build(tube.indices, tube.positions, {.smoothing = mode});
    for (auto [s, expected] : {std::pair{0.5f, 0.75f}, std::pair{1.2f, -0.44f}, std::pair{2.0f, -1.0f}}) {
      const auto r = weigh(t, test::scaled(tube.positions, s));
      for (float w : r.vertex) ASSERT_NEAR(w, expected, 1e-6) << to_string(mode) << " s=" << s;
      for (float w : r.face) ASSERT_NEAR(w, expected, 1e-6) << to_string(mode) << " s=" << s;
    }
  }
}

TEST(Weights, HalvingATrianglesAreaGivesOneHalf) {
  // (0,0,0) (2,0,0) (0,2,0): area 2. Moving the third vertex to (0,1,0) halves it: s = (2 - 1) / 2.
  const Topology t = build({0, 1, 2}, {0, 0, 0, 2, 0, 0, 0, 2, 0});
  const auto r = weigh(t, {0, 0, 0, 2, 0, 0, 0, 1, 0});
  EXPECT_FLOAT_EQ(r.face[0], 0.5f);
  for (float w : r.vertex) EXPECT_FLOAT_EQ(w, 0.5f);  // one face: every average is its weight
}

TEST(Weights, AngleWeightedAverageOnPaper) {
  // Two triangles sharing the edge 1-2 of the unit square: face 0 = (0,1,2), face 1 = (1,3,2).
  // Stretch face 1 to twice its area by moving vertex 3 from (1,1) to (2,2)... its area becomes
  // |(1,0)x(-1,1)|... computed below: face 1 = (1,0),(2,2),(0,1): e1 = (1,2), e2 = (-1,1), cross = 3,
  // area 1.5 against 0.5 at rest: s_1 = (0.5 - 1.5) / 0.5 = -2 -> clamped -1; s_0 = 0.
  // Vertex 1 has corners (f0, pi/4) and (f1, pi/4)  -> (0 + -1) / 2 = -0.5 in angle and uniform.
  // Vertex 0 only touches face 0 -> 0; vertex 3 only face 1 -> -1.
  // Vertex 2 has (f0, pi/4) and (f1, pi/4) as well -> -0.5.
  const Topology ta = build({0, 1, 2, 1, 3, 2}, {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  const std::vector<float> deformed = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 2, 0};
  const auto r = weigh(ta, deformed);
  EXPECT_FLOAT_EQ(r.face[0], 0.0f);
  EXPECT_FLOAT_EQ(r.face[1], -1.0f);
  EXPECT_FLOAT_EQ(r.vertex[0], 0.0f);
  EXPECT_FLOAT_EQ(r.vertex[1], -0.5f);
  EXPECT_FLOAT_EQ(r.vertex[2], -0.5f);
  EXPECT_FLOAT_EQ(r.vertex[3], -1.0f);
}

TEST(Weights, AngleAndUniformDifferWhereAnglesDiffer) {
  // Vertex 0 is shared by a face with a right angle there (face 0) and one with a 45 degree angle
  // (face 1). Face 0 compressed to a quarter: s_0 = 0.75; face 1 kept: s_1 = 0.
  // angle: (pi/2 * 0.75 + pi/4 * 0) / (3 pi / 4) = 0.5; uniform: 0.75 / 2 = 0.375.
  const std::vector<float> rest = {0, 0, 0, 2, 0, 0, 0, 2, 0, -2, -2, 0, -2, 0, 0};
  const std::vector<uint32_t> idx = {0, 1, 2, 0, 3, 4};
  // Shrink face 0 about vertex 0 by half in each direction (area / 4) without touching face 1.
  const std::vector<float> deformed = {0, 0, 0, 1, 0, 0, 0, 1, 0, -2, -2, 0, -2, 0, 0};
  EXPECT_NEAR(weigh(build(idx, rest, {.smoothing = Smoothing::angle}), deformed).vertex[0], 0.5f, 1e-6);
  EXPECT_NEAR(weigh(build(idx, rest, {.smoothing = Smoothing::uniform}), deformed).vertex[0], 0.375f, 1e-6);
}

// A grid cut by a UV seam: both copies of a seam vertex must get the same weight when welding by
// point, and (under a deformation that differs on the two sides) different ones by vertex index.
TEST(Weights, UvSeamIsInvisibleByPointAndVisibleByVertexIndex) {
  const test::SeamGrid g = test::make_seam_grid(6, 3);
  std::vector<float> deformed = g.positions;
  for (size_t v = 0; v < deformed.size() / 3; ++v) {
    const float x = deformed[3 * v], y = deformed[3 * v + 1];
    deformed[3 * v] = x * (1.0f + 0.05f * x);  // stretches more to the right of the seam
    deformed[3 * v + 1] = y * (1.0f - 0.03f * x);
  }
  for (Smoothing mode : {Smoothing::angle, Smoothing::uniform}) {
    const auto r = weigh(build(g.indices, g.positions, {.smoothing = mode}), deformed);
    for (auto [a, b] : g.twins) EXPECT_EQ(r.vertex[a], r.vertex[b]) << to_string(mode);
  }
  const auto r = weigh(build(g.indices, g.positions, {.smoothing = Smoothing::vertex_index}), deformed);
  size_t differing = 0;
  for (auto [a, b] : g.twins) differing += std::fabs(r.vertex[a] - r.vertex[b]) > 1e-3f;
  EXPECT_EQ(differing, g.twins.size());
}

TEST(Weights, NoneModeTakesTheFirstFaceOfEachVertex) {
  const Topology t =
      build({0, 1, 2, 1, 3, 2}, {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, {.smoothing = Smoothing::none});
  const auto r = weigh(t, {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 2, 0});  // as in AngleWeightedAverageOnPaper
  EXPECT_EQ(r.vertex, (std::vector<float>{0.0f, 0.0f, 0.0f, -1.0f}));
}

TEST(Weights, ZeroAreaRestTriangleContributesNothing) {
  // The valid face (0,1,2) alone, then with a collinear face (0,1,3) sharing vertices 0 and 1.
  const std::vector<float> rest = {0, 0, 0, 2, 0, 0, 0, 2, 0, 1, 0, 0};
  const std::vector<float> deformed = {0, 0, 0, 2, 0, 0, 0, 1, 0, 1, 0.5f, 0};  // face 0 area halves
  for (Smoothing mode : kAllModes) {
    const auto r = weigh(build({0, 1, 2, 0, 1, 3}, rest, {.smoothing = mode}), deformed);
    EXPECT_FLOAT_EQ(r.vertex[0], 0.5f) << to_string(mode);
    EXPECT_FLOAT_EQ(r.vertex[1], 0.5f) << to_string(mode);
    EXPECT_EQ(r.vertex[3], 0.0f) << to_string(mode);  // only the degenerate face: no weight
    EXPECT_EQ(r.face[1], 0.0f);
    EXPECT_EQ(r.stats.degenerate_faces, 1u);
    EXPECT_EQ(r.stats.skipped_faces, 1u);
  }
}

// The sliver rule, on paper. A unit-base triangle of apex height h has
// 2A / (longest edge) = h (the base, length 1, is its longest edge when h < 0.87). It is ill-conditioned
// when h < 2^-16 x (its largest absolute coordinate).
std::vector<float> sliver_mesh(float offset, float height) {
  // A valid right triangle (0,1,2) of legs 1, and the sliver (0,1,3): base 0-1, apex 3 at height h.
  return {offset, 0, 0, offset + 1, 0, 0, offset, 1, 0, offset + 0.5f, height, 0};
}

TEST(Weights, SliverFarFromTheOriginContributesNothing) {
  // At x = 1024 the threshold is 1025 x 2^-16 = 0.0156; a height of 2^-20 is far below it (and about
  // 8 float steps of 1024: its area is mostly rounding). Stretching everything by 1.5 in y makes the
  // valid face give 1 - 1.5 = -0.5; the sliver, which would also give -0.5, gives nothing: vertex 3,
  // used only by it, keeps its bias (0), and vertices 0 and 1 average over the valid face alone.
  const float h = std::ldexp(1.0f, -20);
  const std::vector<float> rest = sliver_mesh(1024.0f, h);
  std::vector<float> deformed = rest;
  for (size_t v = 0; v < 4; ++v) deformed[3 * v + 1] *= 1.5f;
  for (Smoothing mode : kAllModes) {
    const Topology t = build({0, 1, 2, 0, 1, 3}, rest, {.smoothing = mode});
    EXPECT_EQ(t.ill_conditioned_face_count(), 1u);
    EXPECT_EQ(t.degenerate_face_count(), 0u);
    EXPECT_EQ(t.rest_areas()[1], 0.0f);
    const auto r = weigh(t, deformed);
    EXPECT_EQ(r.stats.ill_conditioned_faces, 1u);
    EXPECT_EQ(r.stats.degenerate_faces, 0u);
    EXPECT_EQ(r.stats.skipped_faces, 1u);
    EXPECT_EQ(r.face[1], 0.0f) << to_string(mode);
    EXPECT_EQ(r.vertex[3], 0.0f) << to_string(mode);
    EXPECT_NEAR(r.vertex[0], -0.5f, 1e-6) << to_string(mode);
    EXPECT_NEAR(r.vertex[1], -0.5f, 1e-6) << to_string(mode);
  }
}

TEST(Weights, SameSliverNearTheOriginAtALargerHeightContributes) {
  // At the origin the largest coordinate is 1, the threshold 2^-16: a height of 2^-10 is above it, so
  // the sliver counts and gives 1 - 1.5 = -0.5 like the valid face (vertex 3 then has -0.5 too). A
  // height of 2^-20 there is still below 2^-16 and is dropped.
  std::vector<float> rest = sliver_mesh(0.0f, std::ldexp(1.0f, -10));
  std::vector<float> deformed = rest;
  for (size_t v = 0; v < 4; ++v) deformed[3 * v + 1] *= 1.5f;
  const auto r = weigh(build({0, 1, 2, 0, 1, 3}, rest), deformed);
  EXPECT_EQ(r.stats.ill_conditioned_faces, 0u);
  EXPECT_EQ(r.stats.skipped_faces, 0u);
  EXPECT_NEAR(r.face[1], -0.5f, 1e-5);
  EXPECT_NEAR(r.vertex[3], -0.5f, 1e-5);
  rest = sliver_mesh(0.0f, std::ldexp(1.0f, -20));
  EXPECT_EQ(build({0, 1, 2, 0, 1, 3}, rest).ill_conditioned_face_count(), 1u);
  // Just either side of the threshold at the origin: 2^-16 x 1.01 counts, 2^-16 x 0.99 does not.
  EXPECT_EQ(build({0, 1, 3}, sliver_mesh(0.0f, std::ldexp(1.01f, -16))).ill_conditioned_face_count(), 0u);
  EXPECT_EQ(build({0, 1, 3}, sliver_mesh(0.0f, std::ldexp(0.99f, -16))).ill_conditioned_face_count(), 1u);
}

TEST(Weights, VertexUsedByNoTriangleGetsItsBias) {
  const std::vector<float> rest = {0, 0, 0, 2, 0, 0, 0, 2, 0, 5, 5, 5};
  const std::vector<float> bias = {0.0f, 0.0f, 0.0f, 0.3f};
  for (Smoothing mode : kAllModes) {
    const auto r = weigh(build({0, 1, 2}, rest, {.smoothing = mode}), {0, 0, 0, 2, 0, 0, 0, 1, 0, 9, 9, 9},
                         {.bias = bias.data()});
    EXPECT_FLOAT_EQ(r.vertex[3], 0.3f) << to_string(mode);
    EXPECT_FLOAT_EQ(r.vertex[0], 0.5f) << to_string(mode);
  }
}

TEST(Weights, NonFiniteDeformedPositionDropsItsFacesAndIsCounted) {
  // Strip of 3 faces over vertices 0..4; vertex 4 goes NaN, vertex 3 goes +Inf in another frame.
  //   1 - 3      faces (0,1,2), (2,1,3), (2,3,4)
  //   | \ | \ .
  //   0 - 2 - 4
  const std::vector<float> rest = {0, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 2, 0, 0};
  const std::vector<uint32_t> idx = {0, 2, 1, 2, 3, 1, 2, 4, 3};
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  std::vector<float> deformed = test::scaled(rest, 0.5f);  // every face compresses to 0.75
  deformed[3 * 4] = nan;
  for (Smoothing mode : kAllModes) {
    const auto r = weigh(build(idx, rest, {.smoothing = mode}), deformed);
    EXPECT_EQ(r.stats.nonfinite_positions, 1u);
    EXPECT_EQ(r.stats.skipped_faces, 1u);
    EXPECT_EQ(r.face[2], 0.0f);
    // Faces 0 and 1 still give 0.75, and the dropped face neither adds nor dilutes: vertices 2 and 3
    // average over what is left.
    for (uint32_t v : {0u, 1u, 2u, 3u}) EXPECT_NEAR(r.vertex[v], 0.75f, 1e-6) << to_string(mode) << " v" << v;
    EXPECT_EQ(r.vertex[4], 0.0f) << "every face of vertex 4 dropped: bias only";
  }
  deformed[3 * 4] = 1.0f;
  deformed[3 * 3 + 1] = inf;
  const auto r = weigh(build(idx, rest), deformed);
  EXPECT_EQ(r.stats.nonfinite_positions, 1u);
  EXPECT_EQ(r.stats.skipped_faces, 2u);
  for (float w : r.vertex) EXPECT_FALSE(std::isnan(w));
  EXPECT_EQ(r.vertex[3], 0.0f);
}

TEST(Weights, HugeFiniteCoordinatesDoNotOverflow) {
  // Edges near 3e38 overflow float products; the double fallback keeps the true ratio.
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const Topology t = build({0, 1, 2}, rest);
  const auto r = weigh(t, {-1.5e38f, 0, 0, 1.5e38f, 0, 0, -1.5e38f, 1, 0});
  EXPECT_EQ(r.face[0], -1.0f);  // hugely stretched
  EXPECT_EQ(r.stats.skipped_faces, 0u);
  EXPECT_EQ(r.stats.nonfinite_positions, 0u);
}

TEST(Weights, GainsThenBiasThenClamp) {
  // Uniform scale 1.2 gives s_p = -0.44; scale 0.5 gives 0.75 (see UniformScaleGivesOneMinusScaleSquared).
  const TubeMesh tube = make_tube({.rings = 4, .segments = 5});
  const Topology t = build(tube.indices, tube.positions);
  std::vector<float> bias(t.vertex_count(), 0.1f);
  const auto stretch = weigh(t, test::scaled(tube.positions, 1.2f),
                             {.gain_stretch = 0.5f, .gain_compress = 9.0f, .bias = bias.data()});
  for (float w : stretch.vertex) ASSERT_NEAR(w, 0.5f * -0.44f + 0.1f, 1e-6);
  const auto compress = weigh(t, test::scaled(tube.positions, 0.5f),
                              {.gain_stretch = 9.0f, .gain_compress = 0.8f, .bias = bias.data()});
  for (float w : compress.vertex) ASSERT_NEAR(w, 0.8f * 0.75f + 0.1f, 1e-6);
  const auto clamped =
      weigh(t, test::scaled(tube.positions, 0.5f), {.gain_compress = 2.0f, .bias = bias.data()});
  for (float w : clamped.vertex) ASSERT_EQ(w, 1.0f);
  // A NaN bias never reaches the output.
  std::vector<float> nan_bias(t.vertex_count(), std::numeric_limits<float>::quiet_NaN());
  for (float w : weigh(t, tube.positions, {.bias = nan_bias.data()}).vertex) ASSERT_FALSE(std::isnan(w));
}

TEST(Weights, StridedBiasEqualsPacked) {
  const TubeMesh tube = make_tube({.rings = 4, .segments = 5});
  const Topology t = build(tube.indices, tube.positions);
  std::vector<float> packed(t.vertex_count()), rgba(4 * t.vertex_count());
  for (size_t v = 0; v < packed.size(); ++v) packed[v] = rgba[4 * v + 2] = 0.01f * float(v % 13) - 0.05f;
  const auto a = weigh(t, test::scaled(tube.positions, 0.9f), {.bias = packed.data()});
  const auto b = weigh(t, test::scaled(tube.positions, 0.9f), {.bias = rgba.data() + 2, .bias_stride = 16});
  EXPECT_EQ(a.vertex, b.vertex);
}

std::vector<float> bent_and_jittered(const TubeMesh& tube, float degrees, unsigned seed) {
  std::vector<float> d(tube.positions.size());
  bend_tube(d.data(), tube, degrees);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jitter(-0.002f, 0.002f);
  for (float& x : d) x += jitter(rng);
  return d;
}

TEST(Weights, InterleavedInputEqualsPacked) {
  const TubeMesh tube = make_tube({.rings = 20, .segments = 16});
  const std::vector<float> deformed = bent_and_jittered(tube, 70.0f, 1);
  // Interleave position, normal-ish padding and uv: 8 floats a vertex, for rest and deformed.
  const size_t n = tube.vertex_count();
  std::vector<float> rest8(8 * n, 0.25f), def8(8 * n, -3.0f);
  for (size_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) {
      rest8[8 * v + k] = tube.positions[3 * v + k];
      def8[8 * v + k] = deformed[3 * v + k];
    }
  for (Smoothing mode : kAllModes) {
    Topology strided;
    ASSERT_TRUE(build_topology(strided, tube.indices, rest8.data(), n, 32, {.smoothing = mode}));
    const Topology packed = build(tube.indices, tube.positions, {.smoothing = mode});
    const auto a = weigh(packed, deformed);
    const auto b = weigh(strided, def8, {}, 1, 32);
    EXPECT_EQ(a.vertex, b.vertex) << to_string(mode);
    EXPECT_EQ(a.face, b.face) << to_string(mode);
  }
}

TEST(Weights, BitIdenticalForAnyThreadCount) {
  const TubeMesh tube = make_tube({.rings = 200, .segments = 90});  // ~35k faces
  std::vector<float> deformed = bent_and_jittered(tube, 110.0f, 2);
  deformed[3 * 777] = std::numeric_limits<float>::quiet_NaN();  // also the exact (re-divided) path
  for (Smoothing mode : kAllModes) {
    for (uint32_t block_faces : {0u, 512u, 1000u}) {  // 512: many blocks and shared groups
      const Topology t = build(tube.indices, tube.positions, {.smoothing = mode, .block_faces = block_faces});
      for (bool with_nan : {false, true}) {
        std::vector<float> d = bent_and_jittered(tube, 110.0f, 2);
        if (with_nan) d = deformed;
        const auto one = weigh(t, d, {.gain_compress = 1.5f}, 1);
        for (unsigned threads : {2u, 3u, 8u}) {
          const auto many = weigh(t, d, {.gain_compress = 1.5f}, threads);
          ASSERT_EQ(0, std::memcmp(one.vertex.data(), many.vertex.data(), one.vertex.size() * sizeof(float)))
              << to_string(mode) << " blocks of " << block_faces << ", " << threads << " threads";
          ASSERT_EQ(0, std::memcmp(one.face.data(), many.face.data(), one.face.size() * sizeof(float)));
        }
      }
    }
  }
}

TEST(Weights, ToleranceWeldJoinsNearlyCoincidentSeam) {
  // Move the right copies of the seam by 1e-5: exact welding splits them, eps = 1e-4 joins them.
  test::SeamGrid g = test::make_seam_grid(4, 2);
  for (auto [a, b] : g.twins) g.positions[3 * b] += 1e-5f;
  std::vector<float> deformed = g.positions;
  for (size_t v = 0; v < deformed.size() / 3; ++v) deformed[3 * v] *= 1.0f + 0.1f * deformed[3 * v];
  const auto exact = weigh(build(g.indices, g.positions), deformed);
  const auto welded = weigh(build(g.indices, g.positions, {.weld_epsilon = 1e-4f}), deformed);
  size_t split = 0;
  for (auto [a, b] : g.twins) {
    split += exact.vertex[a] != exact.vertex[b];
    EXPECT_EQ(welded.vertex[a], welded.vertex[b]);
  }
  EXPECT_EQ(split, g.twins.size());
}

TEST(Weights, EveryVertexIsWritten) {
  // weigh() fills outputs with -7 first; a topology with shared groups, unused and isolated vertices
  // must overwrite all of them.
  TubeMesh tube = make_tube({.rings = 30, .segments = 20});
  // an isolated vertex, and an unused one on the point of vertex 0
  tube.positions.insert(tube.positions.end(),
                        {9, 9, 9, tube.positions[0], tube.positions[1], tube.positions[2]});
  tube.forearm_weight.insert(tube.forearm_weight.end(), {0.0f, 0.0f});
  const Topology t = build(tube.indices, tube.positions, {.block_faces = 64});
  std::vector<float> deformed(tube.positions);
  bend_tube(deformed.data(), tube, 45.0f);
  const auto r = weigh(t, deformed, {}, 2);
  const uint32_t extra = uint32_t(t.vertex_count() - 1);
  for (float w : r.vertex) ASSERT_GE(w, -1.0f);
  // The unused copy of vertex 0 takes that point's weight; the isolated vertex gets the bias (0).
  EXPECT_EQ(r.vertex[extra - 1], 0.0f);
  for (uint32_t v = 0; v < extra; ++v) {
    if (t.point_ids()[v] == t.point_ids()[extra]) {
      EXPECT_EQ(r.vertex[v], r.vertex[extra]);
    }
  }
}

}  // namespace
}  // namespace wr
