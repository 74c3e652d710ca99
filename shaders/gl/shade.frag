#version 450
// Shading pass: base normal map + animated (masked) and dynamic wrinkles through wrinkles.glsl, on a
// skin-like material: GGX specular + wrapped Lambert diffuse, one key light, a hemisphere term,
// filmic tone mapping (Narkowicz's ACES fit), sRGB output. Debug views replace the colour.
#include "common.glsl"
#include "frame.glsl"
#include "deform.glsl"
#include "vertex_weight.glsl"
layout(std430, WR_SET_SSBO binding = WR_SSBO_FACE_WEIGHTS) readonly buffer FaceWeights { vec2 face_weights[]; };
layout(WR_SET_TEX binding = WR_TEX_BASE) uniform sampler2D base_map;
layout(WR_SET_TEX binding = WR_TEX_MAPS) uniform sampler2DArray wrinkle_maps;
layout(WR_SET_TEX binding = WR_TEX_MASKS) uniform sampler2DArray masks;
layout(WR_SET_TEX binding = WR_TEX_COLOR_LAYERS) uniform sampler2DArray color_layers;
layout(WR_SET_TEX binding = WR_TEX_OCCLUSION_LAYERS) uniform sampler2DArray occlusion_layers;
layout(WR_SET_TEX binding = WR_TEX_ALBEDO) uniform sampler2D albedo_map;
layout(WR_SET_TEX binding = WR_TEX_OCCLUSION) uniform sampler2D occlusion_map;

layout(location = 0) in ShadeData {
  vec3 world_position;
  vec3 world_normal;
  vec4 world_tangent;
  vec2 uv;
  vec2 color_uv;
  vec4 vertex_color;
  float weight;
  float weight_v;
  float bias;
  float seam;
} fs_in;
layout(location = 0) out vec4 color;

const float PI = 3.14159265;

// A texture transform: uv' = (dot(row0.xyz, (u, v, 1)), dot(row1.xyz, (u, v, 1))).
vec2 transformed(vec4 rows[2], vec2 uv) { return vec2(dot(rows[0].xyz, vec3(uv, 1.0)), dot(rows[1].xyz, vec3(uv, 1.0))); }

// Where this fragment reads the wrinkle maps, masks and layers (set first thing in main).
vec2 map_uv;

vec3 decode(vec4 c, bool xy) {
  bool directx = (frame.flags & WR_FLAG_DIRECTX) != 0u;
  return xy ? wr_decode_normal_xy(c.rg, directx) : wr_decode_normal(c.rgb, directx);
}

float dynamic_weight() {
  if ((frame.flags & WR_FLAG_DYNAMIC) == 0u) return 0.0;
  if (mesh.weight_path == WR_PATH_TEXTURE) return wr_finish_weight(wr_smoothed_weight(fs_in.uv), fs_in.bias);
  if (mesh.smoothing == WR_SMOOTH_NONE) return wr_finish_weight(face_weights[gl_PrimitiveID].x, fs_in.bias);
  return fs_in.weight;
}

// One-hot over maps first .. first + 3: 1 where the map is k.
vec4 role(uint k, uint first) { return vec4(equal(uvec4(first, first + 1u, first + 2u, first + 3u), uvec4(k))); }

// Map k's influence: maps 0-3 in i0, 4-7 in i1.
float map_influence(vec4 i0, vec4 i1, int k) { return k < 4 ? i0[k] : i1[k - 4]; }

// i_k = saturate(sum_r m_r a_{r,k}) over the mask layers (docs/definition.md), maps 0-3 in i0 and 4-7 in i1 (one
// vec4 times mat4 per mask and half), then the dynamic weight on its two maps: i = saturate(i_animated
// + (max(-s, 0) on stretch, max(s, 0) on compress)).
// The optional fetches (masks, maps, layers) run in loops over what the rig has, 0 times where nothing
// needs them.
void influences(out vec4 i0, out vec4 i1) {
  i0 = vec4(0.0), i1 = vec4(0.0);
  int masks_used = (frame.flags & WR_FLAG_ANIMATED) != 0u ? int(frame.mask_count) : 0;
  for (int m = 0; m < masks_used; ++m) {
    vec4 mv = texture(masks, vec3(map_uv, float(m)));
    i0 += mv * frame.map_weights[m];
    if (frame.map_count > 4u) i1 += mv * frame.map_weights[WR_MAX_MASKS + m];
  }
  i0 = clamp(i0, 0.0, 1.0), i1 = clamp(i1, 0.0, 1.0);
  if ((frame.flags & WR_FLAG_DYNAMIC) != 0u && mesh.channels == 2u && mesh.weight_path == WR_PATH_COMPUTE) {
    // The beyond-the-talk directional measure: compress_u max(s_u, 0), compress_v max(s_v, 0), stretch_u
    // max(-s_u, 0), stretch_v max(-s_v, 0), each on its role's map (or the compress / stretch map).
    vec2 du = wr_signed_weight_to_map_weights(fs_in.weight), dv = wr_signed_weight_to_map_weights(fs_in.weight_v);
    i0 = clamp(i0 + du.y * role(frame.compress_u_map, 0u) + dv.y * role(frame.compress_v_map, 0u) + du.x * role(frame.stretch_u_map, 0u) +
                   dv.x * role(frame.stretch_v_map, 0u), 0.0, 1.0);
    i1 = clamp(i1 + du.y * role(frame.compress_u_map, 4u) + dv.y * role(frame.compress_v_map, 4u) + du.x * role(frame.stretch_u_map, 4u) +
                   dv.x * role(frame.stretch_v_map, 4u), 0.0, 1.0);
  } else if ((frame.flags & WR_FLAG_DYNAMIC) != 0u) {
    vec2 d = wr_signed_weight_to_map_weights(dynamic_weight());
    i0 = clamp(i0 + d.x * role(frame.stretch_map, 0u) + d.y * role(frame.compress_map, 0u), 0.0, 1.0);
    i1 = clamp(i1 + d.x * role(frame.stretch_map, 4u) + d.y * role(frame.compress_map, 4u), 0.0, 1.0);
  }
}

// w = normalize((0,0,1) + sum_k i_k (W_k - (0,0,1))) over the first `count` maps, sampling only those
// with influence; maps past the bound layers are flat and add nothing.
vec3 wrinkle_normal(vec4 i0, vec4 i1, int count) {
  vec3 w = vec3(0.0, 0.0, 1.0);
  for (int k = 0; k < count; ++k) {
    float ik = map_influence(i0, i1, k);
    if (ik > 0.0) w = wr_add_wrinkle(w, ik, decode(texture(wrinkle_maps, vec3(map_uv, float(k))), (frame.map_xy & (1u << uint(k))) != 0u));
  }
  return wr_normalize_or_up(w);
}

// A colour or occlusion layer: base + sum_k i_k (V_k - base), clamped, in the stored values (the bake's
// composite_layer); layer 0 is the base, 1 + k map k's variant where `variants` has bit k. Off: 1.
vec4 layer_value(sampler2DArray layers, bool on, uint variants, vec4 i0, vec4 i1) {
  int count = on ? 2 + findMSB(variants) : 0;  // the base and every layer up to the last variant
  vec4 base = vec4(1.0), v = vec4(1.0);
  for (int l = 0; l < count; ++l) {
    vec4 t = texture(layers, vec3(map_uv, float(l)));
    if (l == 0) base = v = t;
    else if ((variants & (1u << uint(l - 1))) != 0u) v = wr_add_layer(v, map_influence(i0, i1, l - 1), base, t);
  }
  return clamp(v, 0.0, 1.0);
}

// The diverging heat map of wrinkles_shared.h (sRGB-encoded: written as is, not through srgb()).
const vec3 kDiverging[WR_DIVERGING_COUNT] = vec3[WR_DIVERGING_COUNT](
    vec3(WR_DIVERGING_0), vec3(WR_DIVERGING_1), vec3(WR_DIVERGING_2), vec3(WR_DIVERGING_3), vec3(WR_DIVERGING_4),
    vec3(WR_DIVERGING_5), vec3(WR_DIVERGING_6), vec3(WR_DIVERGING_7), vec3(WR_DIVERGING_8), vec3(WR_DIVERGING_9),
    vec3(WR_DIVERGING_10));
vec3 heat_srgb(float s) {
  float x = (clamp(s, -1.0, 1.0) + 1.0) * 5.0;
  int k = min(int(floor(x)), WR_DIVERGING_COUNT - 2);
  return mix(kDiverging[k], kDiverging[k + 1], x - float(k));
}

vec3 aces(vec3 x) { return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0); }

vec3 srgb(vec3 c) {
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

vec3 linear_from_srgb(vec3 c) { return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c)); }

void main() {
  map_uv = transformed(frame.map_uv, fs_in.uv);
  vec3 base = decode(texture(base_map, transformed(frame.base_uv, fs_in.uv)), (frame.flags & WR_FLAG_BASE_XY) != 0u);
  base = wr_normalize_or_up(vec3(base.xy * frame.normal_scale, base.z));
  vec4 i0, i1;
  influences(i0, i1);
  vec4 top = max(i0, i1);
  bool influenced = max(max(top.x, top.y), max(top.z, top.w)) > 0.0;
  // Only texels with some influence fetch the wrinkle maps: where all are 0 the wrinkle normal is +Z,
  // and every blend but linear returns the base (docs/definition.md); linear's normalize(N + (0, 0, 1)) is
  // computed like any other texel.
  vec3 w = wrinkle_normal(i0, i1, influenced ? int(frame.map_layers) : 0);
  vec3 tangent_normal = influenced || frame.blend_mode == uint(WR_BLEND_LINEAR) ? wr_blend(int(frame.blend_mode), base, w) : base;
  // The dynamic roles' influences (the weights and influence views).
  vec2 influence = vec2(dot(i0, role(frame.stretch_map, 0u)) + dot(i1, role(frame.stretch_map, 4u)),
                        dot(i0, role(frame.compress_map, 0u)) + dot(i1, role(frame.compress_map, 4u)));
  vec4 color_layer = layer_value(color_layers, (frame.flags & WR_FLAG_COLOR_LAYERS) != 0u, frame.color_variants, i0, i1);
  float occlusion = layer_value(occlusion_layers, (frame.flags & WR_FLAG_OCCLUSION_LAYERS) != 0u, frame.occlusion_variants, i0, i1).r;
  // The material's occlusion texture (glTF: 1 + strength * (red - 1)), where no occlusion layers are.
  if ((frame.flags & (WR_FLAG_OCCLUSION_MAP | WR_FLAG_OCCLUSION_LAYERS)) == WR_FLAG_OCCLUSION_MAP) {
    vec2 set = (frame.flags & WR_FLAG_OCCLUSION_COLOR_UV) != 0u ? fs_in.color_uv : fs_in.uv;
    occlusion = 1.0 + frame.occlusion_strength * (texture(occlusion_map, transformed(frame.occlusion_uv, set)).r - 1.0);
  }
  // The base colour: the colour layers (stored values, sRGB-encoded), else the texture (linear).
  // COLOR_0 multiplies either (white where the mesh has none).
  vec3 tint = frame.albedo.rgb * fs_in.vertex_color.rgb;
  vec3 plain = tint * ((frame.flags & WR_FLAG_ALBEDO_MAP) != 0u ? texture(albedo_map, transformed(frame.albedo_uv, fs_in.color_uv)).rgb : vec3(1.0));
  vec3 albedo = (frame.flags & WR_FLAG_COLOR_LAYERS) != 0u ? tint * linear_from_srgb(color_layer.rgb) : plain;
  vec3 N = wr_normalize_or_up(fs_in.world_normal);
  if (!gl_FrontFacing) N = -N;
  vec3 T = fs_in.world_tangent.xyz - N * dot(N, fs_in.world_tangent.xyz);
  T = dot(T, T) > 1e-12 ? normalize(T) : normalize(abs(N.x) < 0.9 ? cross(N, vec3(1, 0, 0)) : cross(N, vec3(0, 1, 0)));
  vec3 B = cross(N, T) * (fs_in.world_tangent.w < 0.0 ? -1.0 : 1.0);
  vec3 n = normalize(mat3(T, B, N) * tangent_normal);

  if (frame.view == WR_VIEW_WEIGHTS) {
    color = vec4(heat_srgb(influence.y - influence.x), 1.0);
    return;
  }
  if (frame.view == WR_VIEW_INFLUENCE) {
    // Linear, for tests: r = stretch, g = compress, b = every other map's influence summed (a squint,
    // a K-map rig's maps), clamped.
    float others = dot(i0, vec4(1.0)) + dot(i1, vec4(1.0)) - influence.x - influence.y;
    color = vec4(influence, clamp(others, 0.0, 1.0), 1.0);
    return;
  }
  if (frame.view == WR_VIEW_COLOR) {
    // The colour layer's stored values (sRGB-encoded), as the bake writes them; without layers the
    // base colour (factor times texture), encoded the same way.
    color = vec4((frame.flags & WR_FLAG_COLOR_LAYERS) != 0u ? color_layer.rgb : srgb(plain), 1.0);
    return;
  }
  if (frame.view == WR_VIEW_OCCLUSION) {
    color = vec4(vec3(occlusion), 1.0);
    return;
  }
  if (frame.view == WR_VIEW_NORMALS) {
    color = vec4(n * 0.5 + 0.5, 1.0);
    return;
  }
  if (frame.view == WR_VIEW_MASKS) {
    vec3 c = vec3(0.08);
    vec3 palette[4] = vec3[4](vec3(1, 0.25, 0.2), vec3(0.2, 0.8, 0.3), vec3(0.25, 0.45, 1), vec3(1, 0.85, 0.2));
    int shown = frame.view == WR_VIEW_MASKS ? int(frame.mask_count) : 0;  // a loop, not an if: see influences()
    for (int m = 0; m < shown; ++m) {
      vec4 mv = texture(masks, vec3(map_uv, float(m)));
      for (int k = 0; k < 4; ++k) c += mv[k] * palette[k] * (m == 0 ? 1.0 : 0.6);
    }
    color = vec4(srgb(clamp(c, 0.0, 1.0)), 1.0);
    return;
  }
  if (frame.view == WR_VIEW_SEAMS) {
    float lit = 0.35 + 0.65 * max(dot(N, normalize(frame.light_direction.xyz)), 0.0);
    color = vec4(srgb(mix(vec3(0.6) * lit, vec3(1.0, 0.1, 0.6), clamp(fs_in.seam, 0.0, 1.0))), 1.0);
    return;
  }

  // Skin-like material.
  vec3 V = normalize(frame.camera_position.xyz - fs_in.world_position);
  vec3 L = normalize(frame.light_direction.xyz);
  vec3 H = normalize(V + L);
  float roughness = frame.albedo.a;
  float a = roughness * roughness, a2 = a * a;
  float NdotL = dot(n, L), NdotV = max(dot(n, V), 1e-4), NdotH = max(dot(n, H), 0.0), VdotH = max(dot(V, H), 0.0);
  float d = NdotH * NdotH * (a2 - 1.0) + 1.0;
  float D = a2 / (PI * d * d);
  float k = (roughness + 1.0) * (roughness + 1.0) / 8.0;
  float G = (NdotV / (NdotV * (1.0 - k) + k)) * (max(NdotL, 0.0) / (max(NdotL, 0.0) * (1.0 - k) + k));
  float F = 0.028 + (1.0 - 0.028) * pow(1.0 - VdotH, 5.0);
  float specular = D * G * F / max(4.0 * NdotV * max(NdotL, 1e-4), 1e-4);
  float wrap = 0.25;  // a little light wraps past the terminator, as in skin
  float diffuse = max((NdotL + wrap) / (1.0 + wrap), 0.0) / PI;
  vec3 radiance = frame.light_color.rgb * frame.light_direction.w;
  vec3 direct = (albedo * diffuse * (1.0 - F)) * radiance + vec3(specular) * radiance * max(NdotL, 0.0);
  vec3 hemisphere = mix(frame.ground_color.rgb, frame.sky_color.rgb, n.y * 0.5 + 0.5);
  vec3 ambient = (albedo * hemisphere + 0.04 * hemisphere * (1.0 - roughness)) * occlusion;  // occlusion: indirect light only (glTF)
  vec3 hdr = (direct + ambient) * frame.exposure;
  color = vec4(srgb(aces(hdr)), 1.0);
}
