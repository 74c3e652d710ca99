#version 450
// Deforms every vertex once per frame: position, normal and tangent (read by the compute and
// texture paths and by the shading pass).
#include "common.glsl"
#include "deform.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_DEFORMED) writeonly buffer Deformed { DeformedVertex deformed[]; };

void main() {
  uint v = gl_GlobalInvocationID.x;
  if (v >= mesh.vertex_count) return;
  vec3 n = wr_deform_direction(v, vertices[v].normal.xyz);
  vec3 t = wr_deform_direction(v, vertices[v].tangent.xyz);
  deformed[v].position = vec4(wr_deform_position(v), 1.0);
  deformed[v].normal = vec4(wr_normalize_or_up(n), 0.0);
  deformed[v].tangent = vec4(t, vertices[v].tangent.w);
}
