// The C++ side of the GPU blocks of shaders/gl/common.glsl and frame.glsl (std430 / std140). Sizes are
// pinned here; tests/gl/program_test.cpp (Programs.BlockLayoutsMatchTheCppStructs) asks the GL for
// the members' offsets and checks them against offsetof, so the two sides cannot drift apart silently.
#pragma once

#include <cstddef>
#include <cstdint>

#include "wrinkles/gl/wrinkles_gpu.h"  // binding points, shared with GLSL

namespace wr::gl {

struct alignas(16) VertexIn {  // std430, WR_SSBO_VERTICES
  float rest[4];               // xyz, w = bias
  float normal[4];             // xyz, w = 1 on a seam (shares its point)
  float tangent[4];            // xyz, w = handedness
  float uv[2];
  uint32_t group, point;
  uint32_t joints0[4], joints1[4];
  float weights0[4], weights1[4];
  uint32_t influences;  // 0 = not skinned (its primitive has no skin weights)
  uint32_t color_rg,
      color_ba;  // COLOR_0 as two packHalf2x16: (r, g), (b, a); multiplies the base colour (white: none)
  uint32_t pad0;
  float color_uv[2];  // the UV set the base colour texture reads
  uint32_t pad1[2];
};
static_assert(sizeof(VertexIn) == 160);

struct DeformedVertex {  // std430, WR_SSBO_DEFORMED
  float position[4], normal[4], tangent[4];
};
static_assert(sizeof(DeformedVertex) == 48);

struct MeshParams {  // std140, WR_UBO_MESH
  uint32_t vertex_count, face_count, morph_count, influences;
  uint32_t joint_count, skinned, smoothing, accumulation_width;
  float inv_scale, gain_stretch, gain_compress;
  uint32_t weight_path;
  uint32_t strain;  // 1: the gather writes point weights for the beyond-the-talk passes, 0: finished weights
  uint32_t temporal_started;  // 1: temporal smoothing has a previous frame
  float power, dt;            // the response power; seconds since the previous frame
  float attack, release;      // temporal time constants (0 = that direction unsmoothed)
  uint32_t channels;          // weights per vertex: 1, or 2 for the directional measure (s_u, s_v)
  float three;           // 3: the faces' mean divides by it (a divisor HLSL compilers cannot turn into * 1/3)
  float rest_origin[4];  // xyz: subtracted from rest positions before morphs and skinning
};
static_assert(sizeof(MeshParams) == 96);

struct FrameParams {  // std140, WR_UBO_FRAME
  float view_projection[16];
  float model[16];
  float camera_position[4];
  float light_direction[4];
  float light_color[4];
  float sky_color[4];
  float ground_color[4];
  float albedo[4];
  float map_weights[2 * WR_MAX_MASKS][4]
                   [4];  // a_{r, k} of region r = 4 m + c, map k = 4 h + j at [h * WR_MAX_MASKS + m][j][c]
  uint32_t view, mask_count, blend_mode, flags;            // flags: WR_FLAG_* (wrinkles_gpu.h)
  float exposure, normal_scale, occlusion_strength, pad1;  // occlusionTexture.strength
  float
      base_uv[2]
             [4];  // KHR_texture_transform of the base normal map: uv' = (row0 . (u, v, 1), row1 . (u, v, 1))
  uint32_t map_count, map_layers, stretch_map, compress_map;  // influences, bound layers, dynamic roles
  uint32_t map_xy, color_variants, occlusion_variants, pad2;  // bit k: map k two-channel / has a variant
  uint32_t compress_u_map, compress_v_map, stretch_u_map, stretch_v_map;  // directional roles (resolved)
  float albedo_uv[2][4];     // the base colour texture's transform (applied to the vertex's color_uv)
  float map_uv[2][4];        // the wrinkle maps', masks' and layers' transform (applied to its uv)
  float occlusion_uv[2][4];  // the occlusion texture's transform (applied to the UV set its flag names)
};
static_assert(sizeof(FrameParams) == 1712);
static_assert(WR_MAX_MAPS == 8);  // two mat4 columns' worth of maps per mask
static_assert(offsetof(FrameParams, view) == 1504);

struct BlurParams {   // std140, WR_UBO_BLUR
  float taps[13][4];  // .xy: Poisson-disc offsets in texels (std140 arrays are 16 bytes a step)
  float radius;       // texels
  float pad[3];
};
static_assert(sizeof(BlurParams) == 224);

}  // namespace wr::gl
