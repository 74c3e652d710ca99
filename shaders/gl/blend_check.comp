#version 450
// Tests only (tests/gl/glsl_test.cpp): every blend of wrinkles.glsl on pairs of normals, and the
// decode and wrinkle-normal functions, so they can be compared with the C++ functions.
#include "common.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
struct Pair { vec4 base; vec4 wrinkle; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_TEST_IN) readonly buffer Inputs { Pair pairs[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_TEST_OUT) writeonly buffer Outputs { vec4 results[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= uint(pairs.length())) return;
  vec3 n = pairs[i].base.xyz, w = pairs[i].wrinkle.xyz;
  results[8u * i + 0u] = vec4(wr_blend(WR_BLEND_WHITEOUT, n, w), 0.0);
  results[8u * i + 1u] = vec4(wr_blend(WR_BLEND_RNM, n, w), 0.0);
  results[8u * i + 2u] = vec4(wr_blend(WR_BLEND_UDN, n, w), 0.0);
  results[8u * i + 3u] = vec4(wr_blend(WR_BLEND_PARTIAL_DERIVATIVE, n, w), 0.0);
  results[8u * i + 4u] = vec4(wr_blend(WR_BLEND_LINEAR, n, w), 0.0);
  // decode of a texel-like value, and the two-map wrinkle normal with influences from .w
  results[8u * i + 5u] = vec4(wr_decode_normal(n * 0.5 + 0.5, false), 0.0);
  vec2 influence = wr_influences_signed(vec4(pairs[i].base.w, 0.0, 0.0, 0.0), vec4(0.0), vec4(pairs[i].wrinkle.w, 0.0, 0.0, 0.0), vec4(0.0));
  results[8u * i + 6u] = vec4(wr_wrinkle_normal2(influence, n, w), 0.0);
  results[8u * i + 7u] = vec4(influence, 0.0, 0.0);
}
