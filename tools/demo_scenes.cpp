#include "demo_scenes.h"

#include <cmath>
#include <numbers>

#include "../src/embedded_files.h"
#include "wrinkles/io/atomic_file.h"
#include "wrinkles/io/gltf_write.h"
#include "wrinkles/io/png.h"
#include "wrinkles/procedural.h"
#include "wrinkles/procedural_maps.h"

namespace wr::tools {
namespace {

std::string write_map(const std::string& path, uint32_t size, MapPattern pattern,
                      std::vector<std::string>& written) {
  std::vector<uint8_t> rgb(size_t(size) * size * 3);
  procedural_normal_map(rgb.data(), size, pattern);
  if (Status e = io::write_png(path, {rgb.data(), size, size, 3, 8, 0}); !e) return e.message;
  written.push_back(path);
  return "";
}

std::string write_bytes(const std::string& path, const void* bytes, size_t size,
                        std::vector<std::string>& written) {
  io::AtomicFile out(path);
  if (!out.ok()) return out.error().message;
  if (std::fwrite(bytes, 1, size, out.file()) != size) return path + ": write failed";
  if (Status e = out.commit(); !e) return e.message;
  written.push_back(path);
  return "";
}

std::string write_text(const std::string& path, const std::string& text, std::vector<std::string>& written) {
  return write_bytes(path, text.data(), text.size(), written);
}

// NAME.glb and its three maps NAME_base.png, NAME_stretch.png, NAME_compress.png.
std::string write_mesh_and_maps(const std::string& dir, const std::string& name, const io::ExportScene& scene,
                                const MapPattern (&maps)[3], std::vector<std::string>& written) {
  if (Status e = io::write_glb(dir + "/" + name + ".glb", scene); !e) return e.message;
  written.push_back(dir + "/" + name + ".glb");
  const char* roles[3] = {"_base.png", "_stretch.png", "_compress.png"};
  for (int k = 0; k < 3; ++k)
    if (std::string e = write_map(dir + "/" + name + roles[k], 512, maps[k], written); !e.empty()) return e;
  return "";
}

std::string write_sleeve(const std::string& dir, DemoAssets& a, std::vector<std::string>& written) {
  const TubeMesh tube = make_tube({.rings = 72, .segments = 48, .radius = 0.1f, .length = 1.0f});
  io::ExportScene s;
  s.mesh_name = "Sleeve";
  s.positions = tube.positions;
  s.normals = tube_normals(tube);
  s.uvs = tube.uvs;
  s.indices = tube.indices;
  for (size_t v = 0; v < tube.vertex_count(); ++v) {
    s.joints.insert(s.joints.end(), {0, 1, 0, 0});
    const float w = tube.forearm_weight[v];
    s.weights.insert(s.weights.end(), {1.0f - w, w, 0.0f, 0.0f});
  }
  io::ExportJoint upper{
      .name = "upper_arm", .parent = -1, .translation = {0, 0, 0}, .inverse_bind = io::identity4()};
  io::ExportJoint fore{.name = "forearm",
                       .parent = 0,
                       .translation = {0, 0.5f * tube.length, 0},
                       .inverse_bind = io::identity4()};
  fore.inverse_bind[13] = -0.5f * tube.length;  // bind pose: translated up the sleeve
  s.skeleton = {upper, fore};
  // The elbow bends 0 -> 110 degrees -> 0 over 2 s (the forearm towards -Z), keyed 24 times a second.
  s.animation_name = "bend";
  io::ExportRotation r;
  r.joint = 1;
  for (int k = 0; k <= 48; ++k) {
    const double t = k / 24.0, s2 = std::sin(std::numbers::pi * t / 2.0);
    const double angle = -110.0 * std::numbers::pi / 180.0 * s2 * s2;
    r.times.push_back(float(t));
    r.rotations.insert(r.rotations.end(),
                       {float(std::sin(angle / 2)), 0.0f, 0.0f, float(std::cos(angle / 2))});
  }
  s.rotations.push_back(r);
  // A second clip, "twist": the forearm turns 0 -> 100 degrees -> 0 about the sleeve's axis (+Y) over
  // 2 s: linear blend skinning pinches the elbow around (the directional measure's u), where the bend
  // compresses along (v).
  io::ExportRotation twist;
  twist.joint = 1;
  for (int k = 0; k <= 48; ++k) {
    const double t = k / 24.0, s2 = std::sin(std::numbers::pi * t / 2.0);
    const double angle = 100.0 * std::numbers::pi / 180.0 * s2 * s2;
    twist.times.push_back(float(t));
    twist.rotations.insert(twist.rotations.end(),
                           {0.0f, float(std::sin(angle / 2)), 0.0f, float(std::cos(angle / 2))});
  }
  s.more_animations.push_back({"twist", {twist}});
  a.sleeve_duration = 2.0f;
  a.sleeve_full_bend = 1.0f;
  if (std::string e = write_mesh_and_maps(
          dir, "sleeve", s,
          {MapPattern::sleeve_base, MapPattern::sleeve_stretch, MapPattern::sleeve_compress}, written);
      !e.empty())
    return e;
  if (std::string e = write_map(dir + "/sleeve_compress_u.png", 512, MapPattern::sleeve_compress_u, written);
      !e.empty())
    return e;
  a.sleeve_rig = dir + "/sleeve.rig.json";
  return write_text(a.sleeve_rig, R"({
  "version": 1,
  "mesh": {"file": "sleeve.glb", "node": "Sleeve"},
  "base_normal_map": "sleeve_base.png",
  "wrinkle_maps": {"stretch": "sleeve_stretch.png", "compress": "sleeve_compress.png",
                   "compress_u": "sleeve_compress_u.png", "compress_v": "sleeve_compress.png"},
  "regions": [{"name": "sleeve", "weight": 0}],
  "dynamic": {"enabled": true, "smoothing": "angle", "gain_stretch": 2.5, "gain_compress": 2.5}
}
)",
                    written);
}

}  // namespace

namespace built {
extern const detail::EmbeddedFile kDemoFace[];
extern const size_t kDemoFace_count;
}  // namespace built

namespace {

// The face: made and baked in Blender (assets/blender/make_face.py), embedded in the tool at build time
// and written out as it is.
std::string write_face(const std::string& dir, DemoAssets& a, std::vector<std::string>& written) {
  for (size_t i = 0; i < built::kDemoFace_count; ++i) {
    const detail::EmbeddedFile& f = built::kDemoFace[i];
    if (std::string e = write_bytes(dir + "/" + f.name, f.bytes, f.size, written); !e.empty()) return e;
  }
  a.face_duration = 4.0f;
  a.face_surprise = 1.0f;
  a.face_smile = 2.0f;
  a.face_lemon = 3.0f;
  a.face_rig = dir + "/face.rig.json";
  // Three maps, as a MetaHuman face has (the general form: each region weighs each map), and colour
  // and occlusion layers: the compress pose flushes and darkens its folds. The keys follow the glTF's
  // own shape key animation "expressions":
  // neutral (0 s) -> surprise (1 s: the brows raised, the forehead's lines) -> smile (2 s: the
  // nasolabial folds, half a squint) -> lemon face (3 s: the frown's lines between the brows, the
  // squint's crow's feet, the cheeks raised a little) -> neutral (4 s).
  return write_text(a.face_rig, R"({
  "version": 1,
  "mesh": {"file": "face.glb", "node": "Face"},
  "base_normal_map": "face_base.png",
  "base_color": "face_color.png",
  "base_occlusion": "face_occlusion.png",
  "maps": [
    {"name": "stretch", "file": "face_stretch.png"},
    {"name": "compress", "file": "face_compress.png", "color": "face_compress_color.png", "occlusion": "face_compress_occlusion.png"},
    {"name": "squint", "file": "face_squint.png"}
  ],
  "masks": ["face_regions.png", "face_regions_1.png"],
  "regions": [
    {"name": "brow_left", "channel": "r", "weights": {
      "stretch": {"keys": [[0, 0], [1, 1], [2, 0], [3, 0], [4, 0]], "interpolation": "cubic"},
      "compress": {"keys": [[0, 0], [1, 0], [2, 0], [3, 0.6], [4, 0]], "interpolation": "cubic"}}},
    {"name": "brow_right", "channel": "g", "weights": {
      "stretch": {"keys": [[0, 0], [1, 1], [2, 0], [3, 0], [4, 0]], "interpolation": "cubic"},
      "compress": {"keys": [[0, 0], [1, 0], [2, 0], [3, 0.6], [4, 0]], "interpolation": "cubic"}}},
    {"name": "between_brows", "channel": "b", "weights": {
      "stretch": {"keys": [[0, 0], [1, 0.5], [2, 0], [3, 0], [4, 0]], "interpolation": "cubic"},
      "compress": {"keys": [[0, 0], [1, 0], [2, 0], [3, 1], [4, 0]], "interpolation": "cubic"}}},
    {"name": "cheeks", "channel": "a", "weights": {
      "compress": {"keys": [[0, 0], [1, 0], [2, 1], [3, 0.4], [4, 0]], "interpolation": "cubic"}}},
    {"name": "eyes", "mask": 1, "channel": "r", "weights": {
      "squint": {"keys": [[0, 0], [1, 0], [2, 0.5], [3, 1], [4, 0]], "interpolation": "cubic"}}}
  ],
  "blend": "whiteout",
  "dynamic": {"enabled": false}
}
)",
                    written);
}

}  // namespace

std::string write_demo_assets(const std::string& folder, DemoAssets& a, std::vector<std::string>& written) {
  if (std::string e = write_sleeve(folder, a, written); !e.empty()) return e;
  return write_face(folder, a, written);
}

}  // namespace wr::tools
