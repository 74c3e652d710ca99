// Procedural normal maps and masks for the built-in demo scenes (`wrinkles demo`): height fields
// turned into tangent-space normal maps. Deterministic: the same bytes on every machine.
//
// Conventions (docs/definition.md, "Normal maps"): RGB = n * 0.5 + 0.5, OpenGL green (+Y is up the image),
// u to the right, v down the image (row 0 is v = 0).
#pragma once

#include <cstdint>

namespace wr {

enum class MapPattern : uint8_t {
  sleeve_base,      // a fine cloth weave
  sleeve_stretch,   // fine lines along the sleeve (u varies), strongest at the elbow (v = 0.5)
  sleeve_compress,  // folds across the sleeve (around it), bunched at the elbow: also its compress_v
  sleeve_compress_u,  // the beyond-the-talk compress_u: folds along the sleeve (compression around it), at the elbow
  face_base,          // skin: pores and a soft grain
  face_stretch,   // "surprise": horizontal lines across the forehead
  face_compress,  // "lemon face": vertical frown lines between the brows, bunched brows, a dimpled chin
  face_squint,    // "scrunch": lines across the bridge of the nose and under the eyes
  // Generic wrinkle maps for a character without a rig, tiling (every frequency whole per tile):
  generic_stretch,   // fine crossing lines and pores, as stretched skin or cloth shows
  generic_compress,  // soft folds that meander across the tile, as compressed skin or cloth bunches
};

// rgb: size * size * 3 bytes, rows top to bottom. size >= 4.
void procedural_normal_map(uint8_t* rgb, uint32_t size, MapPattern pattern);

// The face's five region masks as two RGBA8 images (size * size * 4 bytes each): the first r =
// brow_left (u < 0.5), g = brow_right, b = between the brows, a = chin; the second r = the nose
// (its g, b, a are 0); soft-edged, each in [0, 1]. `second` may be null.
void face_region_masks(uint8_t* rgba, uint32_t size, uint8_t* second = nullptr);

// The face's colour (albedo) and occlusion layers, stored values: colours sRGB RGB8
// (size * size * 3 bytes), occlusion gray8 (size * size bytes).
enum class FaceLayer : uint8_t {
  color,               // the skin's base colour: a warm tone with a soft mottle
  compress_color,      // the compress pose's: redness where the brows bunch, between them and on the chin
  occlusion,           // the base occlusion: 1 but for a faint grain
  compress_occlusion,  // the compress pose's: darker in the folds of the compress map
};
void procedural_face_layer(uint8_t* out, uint32_t size, FaceLayer layer);

}  // namespace wr
