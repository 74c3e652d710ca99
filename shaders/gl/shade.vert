#version 450
// Shading pass, vertex stage: the deformed vertex (deform.comp), and its dynamic weight: the
// compute path's per-vertex result, or, for the geometry path, the accumulated texel divided by its
// alpha (the talk's "look up a smooth wrinkle weight for each vertex").
#include "common.glsl"
#include "deform.glsl"
#include "frame.glsl"
#include "vertex_weight.glsl"
layout(std430, WR_SET_SSBO binding = WR_SSBO_DEFORMED) readonly buffer Deformed { DeformedVertex deformed[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTEX_WEIGHTS) readonly buffer VertexWeights { float vertex_weights[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTEX_WEIGHTS_V) readonly buffer VertexWeightsV { float vertex_weights_v[]; };

layout(location = 0) out ShadeData {
  vec3 world_position;
  vec3 world_normal;
  vec4 world_tangent;
  vec2 uv;
  vec2 color_uv;
  vec4 vertex_color;
  float weight;  // s_v (geometry and compute paths); the directional measure's s_u
  float weight_v;  // the directional measure's s_v (mesh.channels == 2)
  float bias;
  float seam;
} vs_out;

void main() {
  uint v = uint(WR_VERTEX_ID);
  DeformedVertex d = deformed[v];
  vec4 world = frame.model * vec4(d.position.xyz, 1.0);
  mat3 normal_matrix = mat3(frame.model);
  vs_out.world_position = world.xyz;
  vs_out.world_normal = normal_matrix * d.normal.xyz;
  vs_out.world_tangent = vec4(normal_matrix * d.tangent.xyz, d.tangent.w);
  vs_out.uv = vertices[v].uv;
  vs_out.color_uv = vertices[v].color_uv;
  vs_out.vertex_color = vec4(unpackHalf2x16(vertices[v].color_rg), unpackHalf2x16(vertices[v].color_ba));
  vs_out.bias = vertices[v].rest.w;
  vs_out.seam = vertices[v].normal.w;
  float s = 0.0;
  if (mesh.weight_path == WR_PATH_COMPUTE) s = vertex_weights[v];
  else if (mesh.weight_path == WR_PATH_GEOMETRY) s = wr_finish_weight(wr_accumulated_point_weight(v), vs_out.bias);
  vs_out.weight = s;
  vs_out.weight_v = mesh.weight_path == WR_PATH_COMPUTE && mesh.channels == 2u ? vertex_weights_v[v] : 0.0;
  gl_Position = frame.view_projection * world;
}
