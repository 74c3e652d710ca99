// Procedural normal maps and masks for the built-in demo scenes (`wrinkles demo`): height fields
// turned into tangent-space normal maps. Deterministic: the same bytes on every machine.
//
// Conventions (SPEC.md section 1, glTF): RGB = n * 0.5 + 0.5, OpenGL green (+Y is up the image),
// u to the right, v down the image (row 0 is v = 0).
#pragma once

#include <cstdint>

namespace wr {

enum class MapPattern : uint8_t {
  sleeve_base,      // a fine cloth weave
  sleeve_stretch,   // fine lines along the sleeve (u varies), strongest at the elbow (v = 0.5)
  sleeve_compress,  // folds across the sleeve (around it), bunched at the elbow
  face_base,        // skin: pores and a soft grain
  face_stretch,     // "surprise": horizontal lines across the forehead
  face_compress,    // "lemon face": vertical frown lines between the brows, bunched brows, a dimpled chin
};

// rgb: size * size * 3 bytes, rows top to bottom. size >= 4.
void procedural_normal_map(uint8_t* rgb, uint32_t size, MapPattern pattern);

// The face's four region masks as one RGBA8 image (size * size * 4 bytes): r = brow_left (u < 0.5),
// g = brow_right, b = between the brows, a = chin; soft-edged, each in [0, 1].
void face_region_masks(uint8_t* rgba, uint32_t size);

}  // namespace wr
