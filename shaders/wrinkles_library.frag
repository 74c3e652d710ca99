#version 450
// The function library in a shader that calls each of its functions: the test suite compiles it
// (GLSL and Vulkan SPIR-V, so a syntax or type error anywhere fails), and the build translates it with
// spirv-cross into share/wrinkles/shaders/hlsl/wrinkles.hlsl and msl/wrinkles.metal (cmake/shaders.cmake).
#extension GL_GOOGLE_include_directive : require
#include "wrinkles_shared.h"
#include "wrinkles.glsl"

layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;
layout(binding = 0) uniform sampler2D base_map;
layout(binding = 1) uniform sampler2D stretch_map;
layout(binding = 2) uniform sampler2D compress_map;
layout(binding = 3) uniform sampler2D masks0;
layout(binding = 4) uniform sampler2D masks1;
layout(binding = 5) uniform Params { vec4 signed0; vec4 signed1; int blend_mode; float dynamic_weight; };

void main() {
  vec3 n = wr_decode_normal(texture(base_map, uv).rgb, false);
  vec3 s = wr_decode_normal_xy(texture(stretch_map, uv).rg, true);
  vec3 c = wr_decode_normal(texture(compress_map, uv).rgb, false);
  vec2 i = wr_influences_signed(texture(masks0, uv), texture(masks1, uv), signed0, signed1);
  i = wr_combine_influences(i, dynamic_weight);
  vec3 w = wr_wrinkle_normal2(i, s, c);
  vec3 r = wr_blend(blend_mode, n, w) + wr_blend_whiteout(n, w) + wr_blend_rnm(n, w) + wr_blend_udn(n, w) +
           wr_blend_partial_derivative(n, w) + wr_blend_linear(n, w);
  float k = wr_influence(texture(masks0, uv), signed0);
  w = wr_normalize_or_up(wr_add_wrinkle(wr_add_wrinkle(vec3(0.0, 0.0, 1.0), i.x, s), i.y, c));
  r += w + clamp(wr_add_layer(texture(masks1, uv), i.y, texture(masks1, uv), texture(masks0, uv)), 0.0, 1.0).rgb;
  color = vec4(wr_normalize_or_up(r) * 0.5 + 0.5, k);
}
