// The GPU data contract (gpu_data.h): the arrays a non-GL host uploads, in the caller's order.
// Expected values from independent paths: the per-frame kernel's own twice-area formula (area.h) on
// the rest positions, group_corners, and the point ids' seam count.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

#include "area.h"
#include "frame_layout.h"              // the kernel's face order
#include "wrinkles/gl/wrinkles_gpu.h"  // WR_GATHER_END
#include "wrinkles/gpu_data.h"
#include "wrinkles/procedural.h"

namespace wr {
namespace {

TEST(GpuData, FaceRestIsTheKernelsTwiceAreaInTheCallersFaceOrder) {
  TubeMesh tube = make_tube({.rings = 40, .segments = 30});
  shuffle_tube(tube, 5);  // several blocks in the kernel's own face order
  Topology t;
  ASSERT_TRUE(
      build_topology(t, tube.indices, tube.positions.data(), tube.vertex_count(), 0, {.block_faces = 256}));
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
  EXPECT_EQ(size_t(std::accumulate(g.vertex_on_seam.begin(), g.vertex_on_seam.end(), 0)),
            t.seam_vertex_count());
}

// The plain gather's order: per group the same corners as group_corners, sorted by the block of
// their face (the layout's blocks, mapped back through its face order), ascending within a block, and
// WR_GATHER_END on exactly the last corner of each block's run. One block: group_corners as it is.
TEST(GpuData, GatherCornersRunBlockByBlockInTheCpusOrder) {
  TubeMesh tube = make_tube({.rings = 40, .segments = 30});
  shuffle_tube(tube, 5);
  for (uint32_t block_faces : {256u, 0u}) {
    Topology t;
    ASSERT_TRUE(build_topology(t, tube.indices, tube.positions.data(), tube.vertex_count(), 0,
                               {.block_faces = block_faces}));
    const FrameLayout& L = t.layout();
    std::vector<uint32_t> block_of_face(t.face_count());
    for (size_t b = 0; b < L.blocks.size(); ++b)
      for (uint32_t i = L.blocks[b].face_begin; i < L.blocks[b].face_end; ++i)
        block_of_face[L.face_of(i)] = uint32_t(b);
    GpuTopologyData g;
    gpu_topology_data(t, g);
    ASSERT_EQ(g.gather_corners.size(), g.group_corners.size());
    size_t runs = 0, shared = 0;
    for (size_t grp = 0; grp + 1 < g.group_offsets.size(); ++grp) {
      const uint32_t begin = g.group_offsets[grp], end = g.group_offsets[grp + 1];
      std::vector<uint32_t> plain(g.group_corners.begin() + begin, g.group_corners.begin() + end), ordered;
      std::vector<uint32_t> blocks;
      for (uint32_t i = begin; i < end; ++i) {
        const uint32_t k = g.gather_corners[i] & ~WR_GATHER_END;
        ordered.push_back(k);
        if (blocks.empty() || blocks.back() != block_of_face[k / 3]) blocks.push_back(block_of_face[k / 3]);
        const bool last_of_run =
            i + 1 == end ||
            block_of_face[(g.gather_corners[i + 1] & ~WR_GATHER_END) / 3] != block_of_face[k / 3];
        EXPECT_EQ((g.gather_corners[i] & WR_GATHER_END) != 0, last_of_run)
            << "group " << grp << " entry " << i;
        if (i > begin && block_of_face[ordered[ordered.size() - 2] / 3] == block_of_face[k / 3]) {
          EXPECT_LT(ordered[ordered.size() - 2], k) << "ascending within a block";
        }
        runs += last_of_run;
      }
      EXPECT_TRUE(std::is_sorted(blocks.begin(), blocks.end())) << "group " << grp << ": blocks in order";
      std::sort(ordered.begin(), ordered.end());
      EXPECT_EQ(ordered, plain) << "group " << grp;
      shared += blocks.size() > 1;
    }
    if (block_faces == 256) {
      EXPECT_GT(shared, 100u) << "the shuffled tube has groups across blocks";
    } else {
      ASSERT_EQ(L.blocks.size(), 1u);
      EXPECT_EQ(shared, 0u);
      for (size_t grp = 0; grp + 1 < g.group_offsets.size(); ++grp)
        for (uint32_t i = g.group_offsets[grp]; i < g.group_offsets[grp + 1]; ++i)
          EXPECT_EQ(g.gather_corners[i],
                    g.group_corners[i] | (i + 1 == g.group_offsets[grp + 1] ? WR_GATHER_END : 0u));
    }
    EXPECT_GT(runs, 0u);
  }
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
