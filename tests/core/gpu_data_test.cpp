// The GPU data contract (gpu_data.h): the arrays a non-GL host uploads, in the caller's order.
// Expected values from independent paths: the per-frame kernel's own twice-area formula (area.h) on
// the rest positions, group_corners, and the point ids' seam count.
#include <gtest/gtest.h>

#include <numeric>
#include <vector>

#include "area.h"
#include "frame_layout.h"  // the kernel's face order
#include "wrinkles/gpu_data.h"
#include "wrinkles/procedural.h"

namespace wr {
namespace {

TEST(GpuData, FaceRestIsTheKernelsTwiceAreaInTheCallersFaceOrder) {
  TubeMesh tube = make_tube({.rings = 40, .segments = 30});
  shuffle_tube(tube, 5);  // several blocks in the kernel's own face order
  Topology t;
  ASSERT_TRUE(build_topology(t, tube.indices, tube.positions.data(), tube.vertex_count(), 0, {.block_faces = 256}));
  ASSERT_FALSE(t.layout().face_order.empty());
  GpuTopologyData g;
  gpu_topology_data(t, g);
  ASSERT_EQ(g.face_rest.size(), 2 * t.face_count());
  size_t differs_from_double = 0;
  for (size_t f = 0; f < t.face_count(); ++f) {
    const float* p = tube.positions.data();
    const uint32_t* i = &tube.indices[3 * f];
    float twice = 0.0f;
    ASSERT_TRUE(detail::twice_area(p + 3 * i[0], p + 3 * i[1], p + 3 * i[2], twice));
    // Every face of the tube contributes: its rest pose gives exactly 0 through (A - A') * (1 / A).
    EXPECT_EQ(g.face_rest[2 * f], twice) << f;
    EXPECT_EQ(g.face_rest[2 * f + 1], 1.0f / twice) << f;
    differs_from_double += g.face_rest[2 * f] != 2.0f * t.rest_areas()[f];
  }
  EXPECT_GT(differs_from_double, 0u) << "the reason the contract names the kernel's float formula";
  std::vector<uint32_t> offsets, corners;
  group_corners(t, offsets, corners);
  EXPECT_EQ(g.group_offsets, offsets);
  EXPECT_EQ(g.group_corners, corners);
  EXPECT_TRUE(std::equal(g.corner_weights.begin(), g.corner_weights.end(), t.corner_weights().begin()));
  EXPECT_TRUE(std::equal(g.vertex_group.begin(), g.vertex_group.end(), t.vertex_groups().begin()));
  EXPECT_EQ(size_t(std::accumulate(g.vertex_on_seam.begin(), g.vertex_on_seam.end(), 0)), t.seam_vertex_count());
}

TEST(GpuData, DegenerateFacesContributeNothing) {
  // Face 1 is collinear: (0, 0) in face_rest, and its corners weigh 0.
  const std::vector<uint32_t> indices = {0, 1, 2, 0, 1, 3};
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0};
  Topology t;
  ASSERT_TRUE(build_topology(t, indices, rest.data(), 4, 0));
  GpuTopologyData g;
  gpu_topology_data(t, g);
  EXPECT_EQ(g.face_rest[2], 0.0f);
  EXPECT_EQ(g.face_rest[3], 0.0f);
  EXPECT_EQ(g.corner_weights[3] + g.corner_weights[4] + g.corner_weights[5], 0.0f);
  EXPECT_EQ(g.face_rest[0], 1.0f);  // |cross((1,0,0), (0,1,0))|
}

}  // namespace
}  // namespace wr
