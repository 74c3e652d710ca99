// The dynamic-wrinkle topology as the GPU compute path reads it: what a host on Vulkan, D3D or Metal
// (or its own GL code) uploads to run the shipped compute shaders, in the shaders' own layouts and
// the caller's face and vertex order. The GL backend uploads exactly these arrays. The binding each
// array goes to is named beside it (the numbers are in wrinkles/gl/wrinkles_gpu.h, installed with
// the core; docs/gl-contract.md lists them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "wrinkles/strain.h"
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
  // WR_SSBO_GATHER_CORNERS, one uint per corner, the same count per group as group_corners (so
  // group_offsets index both): the plain frame's gather order, which is the CPU's. A group's corners
  // by the CPU block their face is in (blocks of up to 16,384 faces, in the kernel's order), ascending
  // within a block; bit 31 (WR_GATHER_END) marks the last corner of each block's run. The gather sums
  // each run from 0 and adds the runs' sums in order, as the CPU adds each block's partial sum: the
  // GPU's weights are then the CPU's bits on meshes of any number of blocks.
  std::vector<uint32_t> gather_corners;
  // WR_SSBO_CORNER_WEIGHTS, 3 floats a face: Topology::corner_weights().
  std::vector<float> corner_weights;
  // Precision::compact (weights.h), read by face_weights_compact.comp and gather_weights_compact.comp
  // in place of face_rest and corner_weights. WR_SSBO_FACE_INVERSE, a float
  // a face: the compact 1 / rest twice-area the CPU decodes (0 = contributes nothing), so the GPU's
  // s_f = max(1 - A' (1 / A), -1) is the CPU's. WR_SSBO_CORNER_WEIGHTS16, a uint per two corners: the
  // 16-bit weight q of corner k in bits 16 (k & 1) .. 16 (k & 1) + 15 of word k / 2, read as
  // q * (1.0f / 65535.0f) (WR_COMPACT_WEIGHT_SCALE).
  std::vector<float> face_inverse;
  std::vector<uint32_t> corner_weights16;
  // Per vertex, for the VertexIn records of WR_SSBO_VERTICES: `group` (Topology::vertex_groups()),
  // `point` (Topology::point_ids()) and whether the vertex shares its point with another (normal.w).
  std::vector<uint32_t> vertex_group, vertex_point;
  std::vector<unsigned char> vertex_on_seam;
};

// Fills `out` for `topology` (allocates; once per mesh).
void gpu_topology_data(const Topology& topology, GpuTopologyData& out);

// The beyond-the-talk measures' per-mesh data, in the shaders' layouts.
struct GpuStrainData {
  // WR_SSBO_EDGES, 2 words an edge: the other group's id (uint bits), its rest length (float bits).
  std::vector<uint32_t> edges;
  // WR_SSBO_FACE_UV, 8 floats a face: (a, b, c, d), (1 / |T|, 1 / |B|, 0, 0).
  std::vector<float> face_uv;
  // WR_SSBO_EDGE_GROUPS, WR_SSBO_EDGE_REPS and WR_SSBO_EDGE_OFFSETS are StrainTopology's
  // edge_groups(), edge_representatives() and edge_offsets() as they are.
};

// Fills `out` for `strain` (the edge measure's edges or the directional measure's face data; the
// other stays empty).
void gpu_strain_data(const StrainTopology& strain, GpuStrainData& out);

}  // namespace wr
