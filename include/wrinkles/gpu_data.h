// The dynamic-wrinkle topology as the GPU compute path reads it: what a host on Vulkan, D3D or Metal
// (or its own GL code) uploads to run the shipped compute shaders, in the shaders' own layouts and
// the caller's face and vertex order. The GL backend uploads exactly these arrays. The binding each
// array goes to is named beside it (the numbers are in wrinkles/gl/wrinkles_gpu.h, installed with
// the core; docs/gl-contract.md lists them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "wrinkles/topology.h"

namespace wr {

struct GpuTopologyData {
  // WR_SSBO_FACE_REST, 2 floats a face: the rest twice-area the per-frame kernel compares against
  // (the kernel's own float formula, so the rest pose gives exactly 0) and its inverse; (0, 0) for a
  // face that contributes nothing. Not 2 * Topology::rest_areas(), which is computed in double.
  std::vector<float> face_rest;
  // WR_SSBO_GROUP_OFFSETS (vertex_count + 1) and WR_SSBO_GROUP_CORNERS (every corner 3f + c, by group,
  // ascending): the corners each group's gather sums, in the order it sums them.
  std::vector<uint32_t> group_offsets, group_corners;
  // WR_SSBO_CORNER_WEIGHTS, 3 floats a face: Topology::corner_weights().
  std::vector<float> corner_weights;
  // Per vertex, for the VertexIn records of WR_SSBO_VERTICES: `group` (Topology::vertex_groups()),
  // `point` (Topology::point_ids()) and whether the vertex shares its point with another (normal.w).
  std::vector<uint32_t> vertex_group, vertex_point;
  std::vector<unsigned char> vertex_on_seam;
};

// Fills `out` for `topology` (allocates; once per mesh).
void gpu_topology_data(const Topology& topology, GpuTopologyData& out);

}  // namespace wr
