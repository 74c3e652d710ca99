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
  vec4 stretch_weights[WR_MAX_MASKS];   // a_{r, stretch} of region r = 4 m + c at [m][c]
  vec4 compress_weights[WR_MAX_MASKS];  // a_{r, compress}
  uint view;                   // WR_VIEW_*
  uint mask_count;             // 0..4 mask textures (0: no animated regions)
  uint blend_mode;             // WR_BLEND_*
  uint flags;                  // WR_FLAG_*
  float exposure;
  float normal_scale;          // the material's normalTexture.scale (xy of the base normal)
  float pad0, pad1;
  vec4 base_uv[2];             // KHR_texture_transform of the base map: uv' = (dot(row0.xyz, (u, v, 1)), ...)
} frame;

#endif
