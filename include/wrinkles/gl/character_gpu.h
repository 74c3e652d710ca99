// An io::Character on the GPU: its mesh with topology, its maps and masks as textures, and the
// per-frame steps (pose, material with the region weights at a time, display transform).
#pragma once

#include <string>
#include <vector>

#include "wrinkles/gl/mesh.h"
#include "wrinkles/gl/renderer.h"
#include "wrinkles/io/character.h"

namespace wr::gl {

struct CharacterGpu {
  Topology topology;
  MeshData data;
  GpuMesh mesh;
  Texture base, stretch, compress;
  std::vector<Texture> masks;

  // Builds the topology with `smoothing` (the character's own unless overridden) and uploads.
  // Returns "" or "FILE: cause".
  std::string upload(const io::Character& character, Smoothing smoothing);
  // The pose of this frame (joint matrices, root scale, morph weights of the character's node).
  void set_pose(const io::Character& character, const io::Pose& pose);
  // The material at `time`: the textures above and the rig's region weights.
  Material material(const io::Character& character, const io::Pose& pose, float time) const;
};

// Where the deformed mesh is shown: a skinned mesh's positions are relative to its skeleton root and
// scale-normalised (io::skinning_pose), so the pose's `display` puts them back; a morph-only mesh gets
// its node's world.
io::Mat4 display_transform(const io::Character& character, const io::Pose& pose);

// Grows [lo, hi] by the character's deformed mesh at `pose`, where display_transform puts it (start
// from lo = +huge, hi = -huge).
void expand_bounds(const io::Character& character, const io::Pose& pose, float lo[3], float hi[3]);

// A camera that frames the axis-aligned box [lo, hi] from (yaw, pitch) degrees around +Y (yaw 0 looks
// along -Z, at the glTF front), with the given vertical field of view.
Camera frame_box(const float lo[3], const float hi[3], float yaw_degrees, float pitch_degrees, float fov_y_degrees = 30);

}  // namespace wr::gl
