// Procedural normal maps for the built-in sleeve (`wrinkles demo`) and generic maps: height fields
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
  // Generic wrinkle maps for a character without a rig, tiling (every frequency whole per tile):
  generic_stretch,   // fine crossing lines and pores, as stretched skin or cloth shows
  generic_compress,  // soft folds that meander across the tile, as compressed skin or cloth bunches
};

// rgb: size * size * 3 bytes, rows top to bottom. size >= 4.
void procedural_normal_map(uint8_t* rgb, uint32_t size, MapPattern pattern);

}  // namespace wr
