#version 450
// The talk's texture smoothing, step 1: UVs as projected positions (the mesh unwrapped).
#include "common.glsl"
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTICES) readonly buffer Vertices { VertexIn vertices[]; };
void main() {
  vec2 uv = vertices[uint(WR_VERTEX_ID)].uv;
  gl_Position = vec4(uv * 2.0 - 1.0, 0.0, 1.0);
}
