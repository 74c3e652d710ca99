#include "wrinkles/topology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "frame_layout.h"  // the kernel's blocks and face order (private to the library)
#include "test_mesh.h"
#include "wrinkles/procedural.h"
#include "wrinkles/reference.h"

namespace wr {
namespace {

TEST(Topology, RejectsOutOfRangeIndexAndSaysWhere) {
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::vector<uint32_t> indices = {0, 1, 2, 2, 1, 3};
  Topology t;
  const Status s = build_topology(t, indices, rest.data(), 3, 0);
  EXPECT_EQ(s.code, Result::invalid_argument);
  EXPECT_EQ(s.message, "index out of range: indices[5] = 3 (3 vertices)");
  EXPECT_EQ(t.face_count(), 0u);  // left empty
  const std::vector<uint32_t> huge = {0, 1, 0xffffffffu};
  EXPECT_EQ(build_topology(t, huge, rest.data(), 3, 0).message,
            "index out of range: indices[2] = 4294967295 (3 vertices)");
}

TEST(Topology, RejectsIndexCountNotMultipleOfThree) {
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::vector<uint32_t> indices = {0, 1, 2, 0};
  Topology t;
  const Status s = build_topology(t, indices, rest.data(), 3, 0);
  EXPECT_EQ(s.code, Result::invalid_argument);
  EXPECT_EQ(s.message, "index count 4 is not a multiple of 3");
}

TEST(Topology, RejectsBadWeldEpsilon) {
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::vector<uint32_t> indices = {0, 1, 2};
  Topology t;
  EXPECT_EQ(build_topology(t, indices, rest.data(), 3, 0, {.weld_epsilon = -1.0f}).message,
            "weld epsilon must be finite and >= 0");
  EXPECT_EQ(
      build_topology(t, indices, rest.data(), 3, 0, {.weld_epsilon = std::numeric_limits<float>::quiet_NaN()})
          .code,
      Result::invalid_argument);
}

TEST(Topology, EmptyMeshIsFine) {
  Topology t;
  EXPECT_TRUE(build_topology(t, {}, nullptr, 0, 0));
  EXPECT_EQ(t.face_count(), 0u);
}

// Right isosceles triangle with legs 1 and 2: area 1, angles pi/2 at the origin and atan(2), atan(1/2).
TEST(Topology, RestAreasAndCornerAnglesOnPaper) {
  const Topology t = test::build({0, 1, 2}, {0, 0, 0, 1, 0, 0, 0, 2, 0});
  ASSERT_EQ(t.face_count(), 1u);
  EXPECT_FLOAT_EQ(t.rest_areas()[0], 1.0f);
  EXPECT_FLOAT_EQ(t.corner_angles()[0], float(std::numbers::pi / 2));
  EXPECT_FLOAT_EQ(t.corner_angles()[1], float(std::atan(2.0)));
  EXPECT_FLOAT_EQ(t.corner_angles()[2], float(std::atan(0.5)));
  EXPECT_EQ(t.degenerate_face_count(), 0u);
}

TEST(Topology, PointToCornersListsEveryCornerOfThePoint) {
  // A quad (two triangles) whose right edge is split: vertices 3, 4 duplicate 1, 2 in position.
  //   2/4 --- 5        faces: (0, 1, 2) and (3, 5, 4)
  //    |  \   |
  //    0 -- 1/3
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  const Topology t = test::build({0, 1, 2, 3, 5, 4}, rest);
  EXPECT_EQ(t.point_count(), 4u);
  EXPECT_EQ(t.seam_vertex_count(), 4u);
  const auto ids = t.point_ids();
  EXPECT_EQ(ids[1], ids[3]);
  EXPECT_EQ(ids[2], ids[4]);
  const uint32_t p = ids[1];
  const auto off = t.point_corner_offsets();
  std::vector<uint32_t> corners(t.point_corners().begin() + off[p], t.point_corners().begin() + off[p + 1]);
  EXPECT_EQ(corners, (std::vector<uint32_t>{1, 3}));  // corner 3f + c: (0, 1) and (1, 0)
}

TEST(Topology, CountsDegenerateFaces) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Face 0 valid, face 1 collinear (zero area), face 2 repeats a vertex, face 3 touches a NaN vertex,
  // face 4 has an area below FLT_MIN.
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, nan, 0, 0, 1e-20f, 0, 0, 0, 1e-20f, 0};
  const Topology t = test::build({0, 1, 2, 0, 1, 3, 0, 0, 1, 0, 1, 4, 0, 5, 6}, rest);
  EXPECT_EQ(t.degenerate_face_count(), 4u);
  EXPECT_EQ(t.rest_areas()[1], 0.0f);
  EXPECT_EQ(t.rest_areas()[3], 0.0f);
  EXPECT_EQ(t.rest_areas()[4], 0.0f);
  EXPECT_EQ(t.corner_angles()[3], 0.0f);
}

TEST(Topology, TubeSeamVerticesSharePoints) {
  const TubeMesh tube = make_tube({.rings = 5, .segments = 8});
  const Topology t = test::build(tube.indices, tube.positions);
  EXPECT_EQ(t.vertex_count(), 5u * 9u);
  EXPECT_EQ(t.point_count(), 5u * 8u);
  EXPECT_EQ(t.seam_vertex_count(), 2u * 5u);
  for (uint32_t r = 0; r < 5; ++r)
    EXPECT_EQ(t.point_ids()[tube.vertex(r, 0)], t.point_ids()[tube.vertex(r, 8)]);
}

TEST(Topology, BlocksCoverEveryFaceAndRespectTheLimit) {
  const TubeMesh tube = make_tube({.rings = 40, .segments = 30});
  const Topology t = test::build(tube.indices, tube.positions, {.block_faces = 100});
  const FrameLayout& L = t.layout();
  uint32_t next = 0;
  for (const FrameLayout::Block& b : L.blocks) {
    EXPECT_EQ(b.face_begin, next);
    EXPECT_LE(b.face_end - b.face_begin, 100u);
    next = b.face_end;
  }
  EXPECT_EQ(next, t.face_count());
  EXPECT_GT(L.slot_count, 0u);  // some groups straddle blocks
}

// The kernel's own face order (FrameLayout::face_order): a tube whose faces and vertices are shuffled,
// as an unoptimised export leaves them, still gets compact blocks, and every output stays in the
// caller's order: vertex and face weights match the literal reference (1e-6) face for face.
TEST(Topology, ShuffledMeshGetsCompactBlocksAndCallerOrderOutputs) {
  const TubeMesh tube = make_tube({.rings = 60, .segments = 40});  // 4720 faces
  TubeMesh shuffled = tube;
  shuffle_tube(shuffled, 3);
  std::vector<float> deformed(shuffled.positions.size());
  bend_tube(deformed.data(), shuffled, 75.0f);
  const std::vector<float>& rest = shuffled.positions;
  const std::vector<uint32_t>& indices = shuffled.indices;
  const size_t V = shuffled.vertex_count(), F = indices.size() / 3;

  const Topology t = test::build(indices, rest, {.block_faces = 256});
  const FrameLayout& L = t.layout();
  ASSERT_EQ(L.face_order.size(), F);
  // Compact: in the caller's (random) order nearly every group would straddle several blocks; sorted,
  // there are at most twice the shared partial sums of the same tube in its generated ring-by-ring
  // order (measured: 1875 against 1520).
  const Topology rows = test::build(tube.indices, tube.positions, {.block_faces = 256});
  EXPECT_TRUE(rows.layout().face_order.empty()) << "a local order (rings of quads) is kept";
  EXPECT_LE(L.slot_count, 2 * rows.layout().slot_count)
      << L.slot_count << " slots, rows " << rows.layout().slot_count;

  const test::Result got = test::weigh(t, deformed, {}, 2);
  const ReferenceMesh ref = make_reference_mesh(indices, rest.data(), V, 0, Smoothing::angle);
  std::vector<float> want(V), want_faces(F);
  reference_weights(want, want_faces, ref, deformed.data(), 0, {});
  float worst = 0, worst_face = 0;
  for (size_t v = 0; v < V; ++v) worst = std::max(worst, std::fabs(got.vertex[v] - want[v]));
  for (size_t f = 0; f < F; ++f) worst_face = std::max(worst_face, std::fabs(got.face[f] - want_faces[f]));
  EXPECT_LE(worst, 1e-6f);
  EXPECT_LE(worst_face, 1e-6f);
  // One block keeps the caller's order.
  EXPECT_TRUE(test::build(indices, rest, {.block_faces = 65536}).layout().face_order.empty());
}

}  // namespace
}  // namespace wr
