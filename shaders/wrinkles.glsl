// wrinkles.glsl: the per-texel functions of wrinkle maps (docs/definition.md), for a renderer to
// include in its fragment (or compute) shaders. Same names and math as the C++ headers
// (include/wrinkles/vec3.h, normal_map.h, blend.h, masks.h), with a wr_ prefix for namespace wr::.
// Needs GLSL 3.30 / GLSL ES 3.00 or later; the constants come from wrinkles_shared.h, which must be
// included first (or pasted above this file).
//
// Conventions: tangent-space normals, stored c = n * 0.5 + 0.5; OpenGL green (+Y) unless a function
// takes `directx`; signed weight s > 0 compress, s < 0 stretch.

#ifndef WRINKLES_GLSL
#define WRINKLES_GLSL

// v / |v|; a zero, tiny or non-finite vector gives +Z (the flat normal), never NaN.
vec3 wr_normalize_or_up(vec3 v) {
  float len2 = dot(v, v);
  if (!(len2 > 1e-30) || !(len2 < 1e30)) return vec3(0.0, 0.0, 1.0);
  return v * (1.0 / sqrt(len2));
}

// c: the sampled texel in [0, 1] (a UNORM texture read).
vec3 wr_decode_normal(vec3 c, bool directx) {
  vec3 n = wr_normalize_or_up(2.0 * c - 1.0);
  if (directx) n.y = -n.y;
  return n;
}

// Two-channel maps: z = sqrt(max(0, 1 - x^2 - y^2)).
vec3 wr_decode_normal_xy(vec2 c, bool directx) {
  vec2 xy = 2.0 * c - 1.0;
  vec3 n = wr_normalize_or_up(vec3(xy, sqrt(max(0.0, 1.0 - xy.x * xy.x - xy.y * xy.y))));
  if (directx) n.y = -n.y;
  return n;
}

// The talk's blend ("Whiteout"): normalize(float3(w.xy + n.xy, w.z * n.z)).
vec3 wr_blend_whiteout(vec3 base, vec3 wrinkle) {
  return wr_normalize_or_up(vec3(base.x + wrinkle.x, base.y + wrinkle.y, base.z * wrinkle.z));
}

// Reoriented normal mapping: the wrinkle rotated by the shortest arc from +Z to the base.
vec3 wr_blend_rnm(vec3 base, vec3 wrinkle) {
  vec3 t = vec3(base.x, base.y, base.z + 1.0);
  vec3 u = vec3(-wrinkle.x, -wrinkle.y, wrinkle.z);
  if (!(t.z > 1e-6)) return wr_normalize_or_up(wrinkle);
  float k = dot(t, u) / t.z;
  return wr_normalize_or_up(vec3(t.x * k - u.x, t.y * k - u.y, t.z * k - u.z));
}

// UDN: slopes add, the base's z is kept.
vec3 wr_blend_udn(vec3 base, vec3 wrinkle) {
  return wr_normalize_or_up(vec3(base.x + wrinkle.x, base.y + wrinkle.y, base.z));
}

// Partial derivatives: the normal of the sum of the two height fields.
vec3 wr_blend_partial_derivative(vec3 base, vec3 wrinkle) {
  return wr_normalize_or_up(vec3(base.x * wrinkle.z + wrinkle.x * base.z, base.y * wrinkle.z + wrinkle.y * base.z,
                                 base.z * wrinkle.z));
}

// normalize(base + wrinkle), for comparison (details fade).
vec3 wr_blend_linear(vec3 base, vec3 wrinkle) { return wr_normalize_or_up(base + wrinkle); }

// mode: one of WR_BLEND_* (wrinkles_shared.h).
vec3 wr_blend(int mode, vec3 base, vec3 wrinkle) {
  if (mode == WR_BLEND_RNM) return wr_blend_rnm(base, wrinkle);
  if (mode == WR_BLEND_UDN) return wr_blend_udn(base, wrinkle);
  if (mode == WR_BLEND_PARTIAL_DERIVATIVE) return wr_blend_partial_derivative(base, wrinkle);
  if (mode == WR_BLEND_LINEAR) return wr_blend_linear(base, wrinkle);
  return wr_blend_whiteout(base, wrinkle);
}

// The talk's signed slider as unsigned weights of the two maps: x = stretch, y = compress.
vec2 wr_signed_weight_to_map_weights(float s) { return vec2(max(-s, 0.0), max(s, 0.0)); }

// One map's influence from four packed regions: saturate(dot(masks, weights)), the talk's dot product.
float wr_influence(vec4 masks, vec4 weights) { return clamp(dot(masks, weights), 0.0, 1.0); }

// The talk's two-map rig per texel: influences of stretch and compress from up to 8 regions packed
// in two RGBA masks, with signed weights s[0..7] in two vec4s.
vec2 wr_influences_signed(vec4 masks0, vec4 masks1, vec4 signed0, vec4 signed1) {
  vec4 zero = vec4(0.0);
  float stretch = dot(masks0, max(-signed0, zero)) + dot(masks1, max(-signed1, zero));
  float compress = dot(masks0, max(signed0, zero)) + dot(masks1, max(signed1, zero));
  return clamp(vec2(stretch, compress), 0.0, 1.0);
}

// w = normalize((0,0,1) + sum_k i_k (W_k - (0,0,1))) for the two-map rig; zero influences give +Z.
vec3 wr_wrinkle_normal2(vec2 influence, vec3 stretch_map, vec3 compress_map) {
  vec3 w = vec3(0.0, 0.0, 1.0);
  w += influence.x * (stretch_map - vec3(0.0, 0.0, 1.0));
  w += influence.y * (compress_map - vec3(0.0, 0.0, 1.0));
  return wr_normalize_or_up(w);
}

// K maps: w = (0,0,1) + sum_k i_k (W_k - (0,0,1)) one map at a time (masks.h's wrinkle_normal). Start
// from vec3(0, 0, 1), add each map's term, then wr_normalize_or_up the sum.
vec3 wr_add_wrinkle(vec3 w, float influence, vec3 map_normal) {
  return w + influence * (map_normal - vec3(0.0, 0.0, 1.0));
}

// Colour and occlusion layers (composite.h's composite_layer): value = base + sum_k i_k (V_k - base)
// in the stored values, one map at a time; start from base, add each map's term, clamp(0, 1) the sum.
vec4 wr_add_layer(vec4 value, float influence, vec4 base, vec4 variant) { return value + influence * (variant - base); }

// Animated and dynamic influences on one material: i_k = saturate(i_animated + i_dynamic), with the
// dynamic weight s (per vertex, interpolated) giving stretch max(-s, 0) and compress max(s, 0).
vec2 wr_combine_influences(vec2 animated, float dynamic_weight) {
  return clamp(animated + wr_signed_weight_to_map_weights(dynamic_weight), 0.0, 1.0);
}

#endif
