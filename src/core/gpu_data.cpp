#include "wrinkles/gpu_data.h"

namespace wr {

void gpu_topology_data(const Topology& topology, GpuTopologyData& out) {
  const FrameLayout& L = topology.layout();
  const size_t F = topology.face_count(), V = topology.vertex_count();
  out.face_rest.assign(2 * F, 0.0f);
  for (size_t i = 0; i < F; ++i) {  // the layout's faces are in the kernel's order
    const size_t f = L.face_of(i);
    out.face_rest[2 * f] = L.rest_twice_area[i], out.face_rest[2 * f + 1] = L.inv_rest_twice_area[i];
  }
  group_corners(topology, out.group_offsets, out.group_corners);
  out.corner_weights.assign(topology.corner_weights().begin(), topology.corner_weights().end());
  out.vertex_group.assign(topology.vertex_groups().begin(), topology.vertex_groups().end());
  out.vertex_point.assign(topology.point_ids().begin(), topology.point_ids().end());
  std::vector<uint32_t> vertices_of_point(topology.point_count(), 0);
  for (uint32_t p : out.vertex_point) ++vertices_of_point[p];
  out.vertex_on_seam.resize(V);
  for (size_t v = 0; v < V; ++v) out.vertex_on_seam[v] = vertices_of_point[out.vertex_point[v]] > 1;
}

}  // namespace wr
