#version 450
// Per-vertex weights of the geometry and texture paths, for `wrinkles weights --device gl-*` and the
// tests (the compute path writes vertex_weights itself).
#include "common.glsl"
#include "deform.glsl"
#include "vertex_weight.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTEX_WEIGHTS) writeonly buffer VertexWeights { float vertex_weights[]; };

void main() {
  uint v = gl_GlobalInvocationID.x;
  if (v >= mesh.vertex_count) return;
  float value = mesh.weight_path == WR_PATH_TEXTURE ? wr_smoothed_weight(vertices[v].uv) : wr_accumulated_point_weight(v);
  vertex_weights[v] = wr_finish_weight(value, vertices[v].rest.w);
}
