// Everything needed to show a character with wrinkles, from a glTF file alone or from a rig file
// (docs/rig-format.md): the scene, the mesh instance, the decoded maps and masks, and the settings.
// Shared by `wrinkles render`, `wrinkles weights --device gl-*` and the viewer.
#pragma once

#include <string>
#include <vector>

#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/io/png.h"
#include "wrinkles/io/rig.h"

namespace wr::io {

struct Character {
  std::string path;          // what was loaded (.glb / .gltf / rig .json)
  bool has_rig = false;
  Rig rig;                   // valid when has_rig
  Scene scene;
  int node = -1;             // the mesh instance shown (a deformed one when there is any)
  InstanceMesh mesh;
  Image base;                // the base normal map, or empty (flat)
  Image stretch, compress;   // the two wrinkle maps, or empty (flat: no visible wrinkles)
  std::vector<Image> masks;  // region masks, four regions each
  // Settings (from the rig, else the defaults of SPEC.md).
  Smoothing smoothing = Smoothing::angle;
  float gain_stretch = 1, gain_compress = 1, weld_epsilon = 0;
  bool dynamic = true;
  Blend blend = Blend::whiteout;
  Green green = Green::opengl;
  float normal_scale = 1;
};

// Loads FILE.glb / FILE.gltf (base normal map from the instance's material when it is a PNG) or a
// rig file (a path ending in .json). Returns "" or one line "FILE: cause". Repairs and things left
// out (a JPEG normal texture, a rig with more than two maps on the GPU) are added to `warnings`.
std::string load_character(const std::string& path, Character& out, std::vector<std::string>& warnings);

// The node named or numbered `name` among the scene's mesh nodes ("" = the first deformed instance,
// else the first mesh node); -1 if none.
int find_mesh_node(const Scene& scene, const std::string& name);

// Per-region weights at `time`, for the two maps: stretch[r] and compress[r] (the signed form's
// max(-s, 0) and max(s, 0); the general form's weights of the maps named "stretch" and "compress",
// or of maps 0 and 1). Region r is masks[r / 4], channel r % 4 (the rig's regions are laid out so).
// Morph-driven weights read the pose's morph weights of the character's node.
void region_weights(const Character& character, const Pose& pose, float time, std::vector<float>& stretch,
                    std::vector<float>& compress);

}  // namespace wr::io
