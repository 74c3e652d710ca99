#include "wrinkles/gpu_data.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "frame_layout.h"
#include "wrinkles/gl/wrinkles_gpu.h"

// The shaders read MeshParams.smoothing and the measure as these numbers: pinned to the enums here, so
// a reordered enum fails to compile instead of computing another mode on the GPU.
static_assert(int(wr::Smoothing::angle) == WR_SMOOTH_ANGLE &&
              int(wr::Smoothing::uniform) == WR_SMOOTH_UNIFORM &&
              int(wr::Smoothing::none) == WR_SMOOTH_NONE &&
              int(wr::Smoothing::vertex_index) == WR_SMOOTH_VERTEX_INDEX);
static_assert(std::bit_cast<uint32_t>(1.0f / 65535.0f) == WR_COMPACT_WEIGHT_SCALE);
static_assert(int(wr::Measure::area) == WR_MEASURE_AREA && int(wr::Measure::edge) == WR_MEASURE_EDGE &&
              int(wr::Measure::directional) == WR_MEASURE_DIRECTIONAL);

namespace wr {

void gpu_topology_data(const Topology& topology, GpuTopologyData& out) {
  const FrameLayout& L = topology.layout();
  const size_t F = topology.face_count(), V = topology.vertex_count();
  out.face_rest.assign(2 * F, 0.0f);
  for (size_t i = 0; i < F; ++i) {  // the layout's faces are in the kernel's order
    const size_t f = L.face_of(i);
    out.face_rest[2 * f] = L.rest_twice_area[i];
    out.face_rest[2 * f + 1] = L.inv_rest_twice_area[i];
  }
  group_corners(topology, out.group_offsets, out.group_corners);
  // The plain gather's order: by the block of the corner's face, then ascending (group_corners is
  // ascending, and the sort is stable), each block's run ended by WR_GATHER_END.
  std::vector<uint32_t> block_of_face(F, 0);
  for (size_t b = 0; b < L.blocks.size(); ++b)
    for (uint32_t i = L.blocks[b].face_begin; i < L.blocks[b].face_end; ++i)
      block_of_face[L.face_of(i)] = uint32_t(b);
  out.gather_corners = out.group_corners;
  for (size_t g = 0; g + 1 < out.group_offsets.size(); ++g) {
    const auto first = out.gather_corners.begin() + out.group_offsets[g],
               last = out.gather_corners.begin() + out.group_offsets[g + 1];
    std::stable_sort(first, last,
                     [&](uint32_t x, uint32_t y) { return block_of_face[x / 3] < block_of_face[y / 3]; });
    for (auto k = first; k != last; ++k)
      if (k + 1 == last || block_of_face[*k / 3] != block_of_face[k[1] / 3]) *k |= WR_GATHER_END;
  }
  out.corner_weights.assign(topology.corner_weights().begin(), topology.corner_weights().end());
  // The compact tables in the caller's order: each face's decoded inverse (its batch is the kernel's),
  // each corner's 16-bit weight by the rounding derive_compact gives the ELL entry of that corner.
  out.face_inverse.assign(F, 0.0f);
  for (size_t b = 0; b < L.blocks.size(); ++b)
    for (uint32_t i = L.blocks[b].face_begin; i < L.blocks[b].face_end; ++i)
      out.face_inverse[L.face_of(i)] = compact_inverse_value(
          L.compact_inverse[i],
          L.compact_exponent[L.compact_batch_begin[b] +
                             (i - L.blocks[b].face_begin) / FrameLayout::kCompactBatch]);
  out.corner_weights16.assign((out.corner_weights.size() + 1) / 2, 0u);
  for (size_t k = 0; k < out.corner_weights.size(); ++k)
    out.corner_weights16[k / 2] |= uint32_t(compact_weight_code(out.corner_weights[k])) << (16 * (k % 2));
  out.vertex_group.assign(topology.vertex_groups().begin(), topology.vertex_groups().end());
  out.vertex_point.assign(topology.point_ids().begin(), topology.point_ids().end());
  std::vector<uint32_t> vertices_of_point(topology.point_count(), 0);
  for (uint32_t p : out.vertex_point) ++vertices_of_point[p];
  out.vertex_on_seam.resize(V);
  for (size_t v = 0; v < V; ++v) out.vertex_on_seam[v] = vertices_of_point[out.vertex_point[v]] > 1;
}

void gpu_strain_data(const StrainTopology& strain, GpuStrainData& out) {
  out.edges.clear();
  out.face_uv.clear();
  if (strain.measure() == Measure::directional) {
    out.face_uv.assign(8 * strain.face_count(), 0.0f);
    for (size_t f = 0; f < strain.face_count(); ++f)
      for (size_t k = 0; k < 6; ++k) out.face_uv[8 * f + k] = strain.face_uv()[6 * f + k];
    return;
  }
  out.edges.resize(2 * strain.edge_others().size());
  for (size_t k = 0; k < strain.edge_others().size(); ++k) {
    out.edges[2 * k] = strain.edge_others()[k];
    std::memcpy(&out.edges[2 * k + 1], &strain.edge_rest_lengths()[k], 4);
  }
}

}  // namespace wr
