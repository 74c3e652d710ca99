// The shading pass's per-frame block (C++: include/wrinkles/gl/gpu_types.h FrameParams).
#ifndef WR_FRAME_GLSL
#define WR_FRAME_GLSL

// The flags (WR_FLAG_*) are in wrinkles_gpu.h, shared with C++.

layout(std140, WR_SET_UBO binding = WR_UBO_FRAME) uniform FrameParams {
  mat4 view_projection;
  mat4 model;                  // the instance's world transform for display
  vec4 camera_position;        // world space
  vec4 light_direction;        // towards the key light, w = intensity
  vec4 light_color;
  vec4 sky_color;              // hemisphere term
  vec4 ground_color;
  vec4 albedo;                 // rgb, a = roughness
  mat4 map_weights[2 * WR_MAX_MASKS];  // a_{r, k} of region r = 4 m + c, map k = 4 h + j at [h * WR_MAX_MASKS + m][j][c]
  uint view;                   // WR_VIEW_*
  uint mask_count;             // 0..WR_MAX_MASKS mask layers (0: no animated regions)
  uint blend_mode;             // WR_BLEND_*
  uint flags;                  // WR_FLAG_*
  float exposure;
  float normal_scale;          // the material's normalTexture.scale (xy of the base normal)
  float occlusion_strength;    // the material's occlusionTexture.strength
  float pad1;
  vec4 base_uv[2];             // KHR_texture_transform of the base map: uv' = (dot(row0.xyz, (u, v, 1)), ...)
  uint map_count;              // influences computed: 0..WR_MAX_MAPS
  uint map_layers;             // wrinkle map layers bound; maps k >= map_layers are flat
  uint stretch_map;            // the maps the dynamic weight drives (WR_MAX_MAPS: none)
  uint compress_map;
  uint map_xy;                 // bit k: map k is two-channel (z rebuilt)
  uint color_variants;         // bit k: map k has a colour variant (layer 1 + k)
  uint occlusion_variants;     // bit k: map k has an occlusion variant
  uint pad2;
  uint compress_u_map;         // the beyond-the-talk directional roles, resolved (fallbacks applied)
  uint compress_v_map;
  uint stretch_u_map;
  uint stretch_v_map;
  vec4 albedo_uv[2];           // the base colour texture's transform, applied to the vertex's color_uv
  vec4 map_uv[2];              // the wrinkle maps', masks' and layers' transform, applied to its uv
  vec4 occlusion_uv[2];        // the occlusion texture's transform, applied to the set its flag names
} frame;

#endif
