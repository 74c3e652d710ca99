#version 450
// The talk's pipeline, vertex stage: skin the vertex and pass the object-space (rest) and skinned
// positions down to the geometry shader, with the bin (point id; vertex id in vertex-index mode).
#include "common.glsl"
#include "deform.glsl"
layout(location = 0) out VertexData {
  vec3 rest;
  vec3 deformed;
  flat uint bin;
} vs_out;

void main() {
  uint v = uint(WR_VERTEX_ID);
  vs_out.rest = vertices[v].rest.xyz;
  vs_out.deformed = wr_deform_position(v);
  vs_out.bin = vertices[v].group;
  gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
