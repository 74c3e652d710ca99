// The per-vertex weight each path hands to shading, and to read-back (weights_readback.comp).
// Needs `vertices` (deform.glsl or an equivalent block) declared before it.
#ifndef WR_VERTEX_WEIGHT_GLSL
#define WR_VERTEX_WEIGHT_GLSL

layout(WR_SET_TEX binding = WR_TEX_ACCUMULATION) uniform sampler2D accumulation;
layout(WR_SET_TEX binding = WR_TEX_SMOOTHED) uniform sampler2D smoothed;

// Geometry path: "the shading pass fetches the texel per vertex and divides" (sum of s * w / sum of w).
float wr_accumulated_point_weight(uint v) {
  vec4 a = texelFetch(accumulation, wr_bin_texel(vertices[v].group), 0);
  return a.a > 0.0 ? a.r / a.a : 0.0;
}

// Texture path: the blurred raster holds (sum of s * coverage, sum of coverage); dividing after the
// bilinear fetch normalises by what is covered, so texels outside every UV island do not pull the
// weight towards 0 (docs/definition.md).
float wr_smoothed_weight(vec2 uv) {
  vec2 t = texture(smoothed, uv).rg;
  return t.g > 1e-6 ? t.r / t.g : 0.0;
}

#endif
