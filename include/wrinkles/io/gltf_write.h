// Writing a small glTF 2.0 binary (.glb) with Debian's tinygltf: one mesh, optionally skinned by a
// joint chain animated by rotation keys. Used by `wrinkles demo` to export its built-in scenes so
// they can be opened in Blender and rendered again with `wrinkles render`.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "wrinkles/io/gltf.h"

namespace wr::io {

struct ExportJoint {
  std::string name;
  int parent = -1;                     // index into the joints, -1 = a root
  std::array<float, 3> translation{};  // local, relative to the parent
  Mat4 inverse_bind = identity4();
};

struct ExportRotation {  // a LINEAR rotation channel on one joint
  int joint = 0;
  std::vector<float> times;
  std::vector<float> rotations;  // quaternions (x, y, z, w), one per time
};

struct ExportAnimation {  // a further clip of rotation channels
  std::string name;
  std::vector<ExportRotation> rotations;
};

struct ExportScene {
  std::string mesh_name = "mesh";
  std::vector<float> positions, normals, uvs;  // 3, 3, 2 per vertex
  std::vector<uint32_t> indices;
  std::vector<uint16_t> joints;  // 4 per vertex, or empty (no skin)
  std::vector<float> weights;    // 4 per vertex
  std::vector<ExportJoint> skeleton;
  std::string animation_name = "animation";
  std::vector<ExportRotation> rotations;
  std::vector<ExportAnimation> more_animations;  // written after the first, in order
};

// Writes `scene` to `path` (a .glb) atomically. Returns ok or Result::io_error and "PATH: cause".
Status write_glb(const std::string& path, const ExportScene& scene);

}  // namespace wr::io
