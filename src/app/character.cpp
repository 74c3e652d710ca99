#include "character.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include "wrinkles/composite.h"
#include "wrinkles/io/image.h"
#include "wrinkles/procedural_maps.h"
#include "text.h"

namespace wr::io {

int find_mesh_node(const Scene& scene, const std::string& name) {
  if (name.empty()) {
    const std::vector<int> deformed = deformed_instances(scene);
    if (!deformed.empty()) return deformed[0];
    for (size_t i = 0; i < scene.nodes.size(); ++i)
      if (scene.nodes[i].mesh >= 0) return int(i);
    return -1;
  }
  for (size_t i = 0; i < scene.nodes.size(); ++i)
    if (scene.nodes[i].mesh >= 0 && scene.nodes[i].name == name) return int(i);
  if (name.find_first_not_of("0123456789") == std::string::npos && name.size() < 9) {
    const size_t i = std::stoul(name);
    if (i < scene.nodes.size() && scene.nodes[i].mesh >= 0) return int(i);
  }
  return -1;
}

std::string mesh_node_names(const Scene& scene) {
  std::string names;
  for (size_t i = 0; i < scene.nodes.size(); ++i)
    if (scene.nodes[i].mesh >= 0)
      names += (names.empty() ? "" : ", ") +
               (scene.nodes[i].name.empty() ? std::to_string(i) : "\"" + scene.nodes[i].name + "\"");
  return names.empty() ? "none" : names;
}

namespace {

// Nodes of the default scene (its roots and everything below them).
std::vector<unsigned char> in_scene(const Scene& scene) {
  std::vector<unsigned char> mark(scene.nodes.size(), 0);
  std::vector<int> stack(scene.roots.begin(), scene.roots.end());
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (mark[size_t(n)]) continue;  // the hierarchy is a forest (checked at load); roots may repeat
    mark[size_t(n)] = 1;
    for (int child : scene.nodes[size_t(n)].children) stack.push_back(child);
  }
  return mark;
}

// Image `image` of the scene decoded once into `into` (slots[image]: -2 not tried yet, -1 failed,
// else its index there); a failure is a warning ending in `fallback`, and gives -1.
int decode_once(Character& c, int image, std::vector<int>& slots, std::vector<Image>& into, const char* what,
                const char* fallback, std::vector<std::string>& warnings) {
  int& slot = slots[size_t(image)];
  if (slot != -2) return slot;
  slot = -1;
  const ImageRef& ref = c.scene.images[size_t(image)];
  const std::string name = c.path + ": images[" + std::to_string(image) + "]";
  Image decoded;
  if (ref.bytes.empty())
    warnings.push_back(name + ": the " + what + " \"" + ref.uri + "\" could not be read; " + fallback);
  else if (Status error = read_image_memory(ref.bytes, name, decoded); !error)
    warnings.push_back(error.message + "; " + fallback);
  else {
    into.push_back(std::move(decoded));
    slot = int(into.size() - 1);
  }
  return slot;
}

// The part's material maps: the base colour factor, texture and transform and the occlusion texture
// of its first primitive's material (and the transform the rig's maps are read through:
// Material::map_uv), and (when `normal_map`) the normal texture, scale and transform of the first
// primitive's material that has one (a one-channel image is no normal map: a warning and a flat
// base). A part without a material keeps the renderer's skin-like colour and a flat base.
void material_maps(Character& c, CharacterPart& part, bool normal_map, std::vector<int>& normal_slots,
                   std::vector<int>& color_slots, std::vector<int>& occlusion_slots,
                   std::vector<std::string>& warnings) {
  const Mesh& mesh = c.scene.meshes[size_t(c.scene.nodes[size_t(part.node)].mesh)];
  for (const Primitive& p : mesh.primitives) {
    if (p.material < 0) continue;
    const Material& m = c.scene.materials[size_t(p.material)];
    if (!part.has_material) {
      part.has_material = true;
      std::copy(m.base_color, m.base_color + 3, part.base_color);
      std::copy(&m.base_color_uv[0][0], &m.base_color_uv[0][0] + 6, &part.color_uv[0][0]);
      std::copy(&m.map_uv()[0][0], &m.map_uv()[0][0] + 6, &part.map_uv[0][0]);
      if (m.base_color_image >= 0)
        part.color = decode_once(c, m.base_color_image, color_slots, c.colors, "base colour texture",
                                 "its factor alone is used", warnings);
      if (m.occlusion_image >= 0) {
        // A vertex carries two UV sets, the base colour texture's and the maps' (make_mesh_data).
        const bool colour_set = m.occlusion_texcoord == m.base_color_texcoord;
        if (colour_set || m.occlusion_texcoord == m.map_texcoord()) {
          part.occlusion = decode_once(c, m.occlusion_image, occlusion_slots, c.occlusions,
                                       "occlusion texture", "shading without it", warnings);
          part.occlusion_strength = m.occlusion_strength;
          part.occlusion_on_color_uv = colour_set;
          std::copy(&m.occlusion_uv[0][0], &m.occlusion_uv[0][0] + 6, &part.occlusion_uv[0][0]);
        } else {
          warnings.push_back(
              c.path + ": materials[" + std::to_string(p.material) + "].occlusionTexture reads TEXCOORD_" +
              std::to_string(m.occlusion_texcoord) +
              ", which neither its base colour nor its normal texture reads; shading without it");
        }
      }
    }
    if (normal_map && m.normal_image >= 0) {
      part.normal_scale = m.normal_scale;
      std::copy(&m.normal_uv[0][0], &m.normal_uv[0][0] + 6, &part.base_uv[0][0]);
      part.base = decode_once(c, m.normal_image, normal_slots, c.bases, "normal texture",
                              "shading with a flat base", warnings);
      if (part.base >= 0 && c.bases[size_t(part.base)].channels < 2) {
        warnings.push_back(c.path + ": images[" + std::to_string(m.normal_image) +
                           "]: a normal texture needs 2, 3 or 4 channels, this one has 1; shading " +
                           "with a flat base");
        part.base = -1;
      }
      return;  // the colour came from this or an earlier primitive
    }
  }
}

// The part's welded mesh with the character's bias source.
InstanceMesh instance_of(const Character& c, int node, std::vector<std::string>& warnings) {
  return make_instance_mesh(c.scene, node, c.bias, warnings);
}

}  // namespace

void add_generic_maps(Character& c, uint32_t size) {
  if (c.has_rig) return;
  // Tiles per unit of map UV for each deformed part: d = sqrt(UV area / rest area) is UV units per
  // unit of the mesh's length, and a tile of T = diagonal / 8 mesh units spans T d UV units.
  bool any = false;
  for (CharacterPart& part : c.parts) {
    if (!part.deformed) continue;
    const std::vector<float> uv = instance_uvs(c.scene, part.mesh);
    if (uv.empty()) continue;
    double uv_area = 0, area = 0, lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    const std::vector<float>& p = part.mesh.rest;
    for (size_t v = 0; 3 * v + 2 < p.size(); ++v)
      for (size_t k = 0; k < 3; ++k)
        lo[k] = std::min(lo[k], double(p[3 * v + k])), hi[k] = std::max(hi[k], double(p[3 * v + k]));
    const std::vector<uint32_t>& idx = part.mesh.indices;
    for (size_t f = 0; f + 2 < idx.size(); f += 3) {
      const uint32_t a = idx[f], b = idx[f + 1], e = idx[f + 2];
      const double u1 = uv[2 * b] - uv[2 * a], v1 = uv[2 * b + 1] - uv[2 * a + 1];
      const double u2 = uv[2 * e] - uv[2 * a], v2 = uv[2 * e + 1] - uv[2 * a + 1];
      uv_area += 0.5 * std::fabs(u1 * v2 - u2 * v1);
      double e1[3], e2[3];
      for (size_t k = 0; k < 3; ++k)
        e1[k] = double(p[3 * b + k]) - p[3 * a + k], e2[k] = double(p[3 * e + k]) - p[3 * a + k];
      const double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                   cz = e1[0] * e2[1] - e1[1] * e2[0];
      area += 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    }
    const double diagonal = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                      (hi[2] - lo[2]) * (hi[2] - lo[2]));
    if (!(uv_area > 0) || !(area > 0) || !(diagonal > 0) || !std::isfinite(uv_area + area + diagonal))
      continue;
    const double tiles = 1.0 / (diagonal / 8.0 * std::sqrt(uv_area / area));
    const float s = float(std::clamp(tiles, 1.0, 4096.0));
    for (auto& row : part.map_uv)
      for (float& x : row) x *= s;
    any = true;
  }
  if (!any) return;
  c.maps.clear();
  for (const MapPattern pattern : {MapPattern::generic_stretch, MapPattern::generic_compress}) {
    Image map;
    map.width = map.height = size;
    map.channels = 3;
    map.pixels.resize(size_t(size) * size * 3);
    procedural_normal_map(map.pixels.data(), size, pattern);
    c.maps.push_back(std::move(map));
  }
  c.stretch_map = 0;
  c.compress_map = 1;
  c.generic_maps = true;
}

void rebuild_parts(Character& c, BiasSource bias, std::vector<std::string>& warnings) {
  c.bias = bias;
  for (CharacterPart& part : c.parts) part.mesh = instance_of(c, part.node, warnings);
}

namespace {

// The parts: the nodes asked for, else every mesh node of the scene with triangles, and which of
// them the rig applies to; then the primary node.
Status choose_parts(Character& c, const std::string& path, const std::string& mesh_path,
                    const std::vector<std::string>& nodes, std::vector<std::string>& warnings) {
  std::vector<int> chosen;
  for (const std::string& name : nodes) {
    const int n = find_mesh_node(c.scene, name);
    if (n < 0)
      return Status::failure(
          Result::invalid_argument,
          mesh_path + ": --node " + name +
              ": no mesh node named or numbered so (mesh nodes: " + mesh_node_names(c.scene) + ")");
    if (std::find(chosen.begin(), chosen.end(), n) == chosen.end()) chosen.push_back(n);
  }
  if (nodes.empty()) {
    const std::vector<unsigned char> visible = in_scene(c.scene);
    for (size_t i = 0; i < c.scene.nodes.size(); ++i)
      if (c.scene.nodes[i].mesh >= 0 && visible[i]) chosen.push_back(int(i));
  }
  std::vector<int> rigged;
  if (c.has_rig)
    for (const std::string& name : c.rig.nodes) {
      const int n = find_mesh_node(c.scene, name);
      if (n < 0)
        return Status::failure(Result::invalid_data, path + ": mesh.node: no mesh node named or numbered \"" +
                                                         name + "\" in " + mesh_path);
      rigged.push_back(n);
    }
  const std::vector<int> deformed = deformed_instances(c.scene);
  for (int n : chosen) {
    CharacterPart part;
    part.node = n;
    part.deformed = std::find(deformed.begin(), deformed.end(), n) != deformed.end();
    part.rigged =
        c.has_rig &&
        (c.rig.nodes.empty() ? part.deformed : std::find(rigged.begin(), rigged.end(), n) != rigged.end());
    part.mesh = instance_of(c, n, warnings);
    if (part.mesh.indices.empty()) {
      if (!nodes.empty())
        return Status::failure(Result::invalid_data,
                               mesh_path + ": nodes[" + std::to_string(n) + "] has no triangles");
      continue;
    }
    c.parts.push_back(std::move(part));
  }
  if (c.parts.empty()) return Status::failure(Result::invalid_data, path + ": no mesh to show");
  if (c.has_rig &&
      std::none_of(c.parts.begin(), c.parts.end(), [](const CharacterPart& p) { return p.rigged; }))
    warnings.push_back(path + ": the rig's maps apply to no node that is drawn");
  // The primary node: the first rigged part, else the first deformed one, else the first.
  auto first = std::find_if(c.parts.begin(), c.parts.end(), [](const CharacterPart& p) { return p.rigged; });
  if (first == c.parts.end())
    first = std::find_if(c.parts.begin(), c.parts.end(), [](const CharacterPart& p) { return p.deformed; });
  c.node = (first == c.parts.end() ? c.parts.front() : *first).node;
  return {};
}

// The rig's image files, each decoded once per load (a rig may name one file many times: every copy
// after the first is a copy of the decoded pixels), and all they decode to within kMaxRigImageBytes.
class RigImages {
 public:
  // Decodes each distinct file of `paths` (every use the rig makes of an image) once and checks what
  // all the uses come to, before any copy is made.
  Status plan(const std::vector<std::string>& paths) {
    uint64_t total = 0;
    for (const std::string& path : paths) {
      const Image* image = nullptr;
      if (Status error = decode(path, image); !error) return error;
      total += image->pixels.size();
      if (total > kMaxRigImageBytes)
        return Status::failure(Result::too_large, path + ": the rig's images decode to more than " +
                                                      std::to_string(kMaxRigImageBytes >> 30) +
                                                      " GiB in all (each use of a file counts)");
    }
    return {};
  }
  Status read(const std::string& path, Image& out) {
    const Image* image = nullptr;
    if (Status error = decode(path, image); !error) return error;
    out = *image;
    return {};
  }

 private:
  Status decode(const std::string& path, const Image*& image) {
    std::error_code ec;
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
    const std::string key = ec ? path : canonical.string();
    auto it = decoded_.find(key);
    if (it == decoded_.end()) {
      Image decoded;
      if (Status error = read_image(path, decoded); !error) return error;
      it = decoded_.emplace(key, std::move(decoded)).first;
    }
    image = &it->second;
    return {};
  }
  std::map<std::string, Image> decoded_;
};

// Every use the rig makes of an image file, in the order they are read.
std::vector<std::string> rig_image_uses(const Rig& rig) {
  std::vector<std::string> uses;
  if (!rig.base_normal_map_path.empty()) uses.push_back(rig.base_normal_map_path);
  for (const WrinkleMap& m : rig.maps) uses.push_back(m.path);
  uses.insert(uses.end(), rig.mask_paths.begin(), rig.mask_paths.end());
  for (const std::string* base : {&rig.base_color_path, &rig.base_occlusion_path})
    if (!base->empty()) uses.push_back(*base);
  for (const WrinkleMap& m : rig.maps) {  // variants are read only beside their base layer
    if (!m.color_path.empty() && !rig.base_color_path.empty()) uses.push_back(m.color_path);
    if (!m.occlusion_path.empty() && !rig.base_occlusion_path.empty()) uses.push_back(m.occlusion_path);
  }
  return uses;
}

// A morph-driven weight naming a target the primary node's mesh does not have (by name, or by a
// decimal index in range) reads 0: said once per name.
void warn_unknown_morphs(const Character& c, const std::string& path, std::vector<std::string>& warnings) {
  if (c.node < 0) return;
  const Mesh& mesh = c.scene.meshes[size_t(c.scene.nodes[size_t(c.node)].mesh)];
  std::set<std::string> said;
  auto check = [&](const WeightSource& s, const std::string& where) {
    if (s.kind != WeightSource::Kind::morph) return;
    for (const std::string& name : s.morph_names) {
      const bool named =
          std::find(mesh.target_names.begin(), mesh.target_names.end(), name) != mesh.target_names.end();
      const bool index = !name.empty() && name.size() <= 9 &&
                         name.find_first_not_of("0123456789") == std::string::npos &&
                         std::stoul(name) < mesh.default_weights.size();
      if (!named && !index && said.insert(name).second)
        warnings.push_back(path + ": " + where + ": the mesh has no morph target \"" +
                           detail::shortened(detail::printable(name), 80) + "\" (its targets: " +
                           std::to_string(mesh.default_weights.size()) + "); it reads 0");
    }
  };
  for (size_t r = 0; r < c.rig.regions.size(); ++r) {
    const Region& region = c.rig.regions[r];
    check(region.weight, "regions[" + std::to_string(r) + "].weight");
    for (size_t k = 0; k < region.map_weights.size(); ++k)
      check(region.map_weights[k], "regions[" + std::to_string(r) + "].weights");
  }
}

// Base normal maps, colours and occlusion textures, each image decoded once.
Status decode_part_maps(Character& c, RigImages& images, std::vector<std::string>& warnings) {
  std::vector<int> decoded(c.scene.images.size(), -2);  // -2: not yet tried
  if (c.has_rig && !c.rig.base_normal_map_path.empty()) {
    c.bases.emplace_back();
    if (Status error = images.read(c.rig.base_normal_map_path, c.bases[0]); !error) return error;
  }
  std::vector<int> decoded_colors(c.scene.images.size(), -2), decoded_occlusions(c.scene.images.size(), -2);
  for (CharacterPart& part : c.parts) {
    const bool rig_base = part.rigged && c.has_rig && !c.rig.base_normal_map_path.empty();
    material_maps(c, part, !rig_base, decoded, decoded_colors, decoded_occlusions, warnings);
    if (rig_base) {
      part.base = 0;
      std::copy(&part.map_uv[0][0], &part.map_uv[0][0] + 6, &part.base_uv[0][0]);
    }
  }
  return {};
}

// A colour or occlusion layer of the rig: its base and each map's variant, with the same channels.
Status load_layer(const Rig& rig, bool color, Image& base, std::vector<Image>& variants,
                  const std::string& path, RigImages& images, std::vector<std::string>& warnings) {
  const std::string& base_path = color ? rig.base_color_path : rig.base_occlusion_path;
  const char* what = color ? "colour" : "occlusion";
  const bool any = std::any_of(rig.maps.begin(), rig.maps.end(), [&](const WrinkleMap& m) {
    return !(color ? m.color_path : m.occlusion_path).empty();
  });
  if (base_path.empty()) {
    if (any)
      warnings.push_back(path + ": the maps' " + what + " variants need " +
                         (color ? "base_color" : "base_occlusion") + "; not shown");
    return {};
  }
  if (Status error = images.read(base_path, base); !error) return error;
  variants.assign(rig.maps.size(), Image{});
  for (size_t k = 0; k < rig.maps.size(); ++k) {
    const std::string& variant = color ? rig.maps[k].color_path : rig.maps[k].occlusion_path;
    if (variant.empty()) continue;
    if (Status error = images.read(variant, variants[k]); !error) return error;
    if (variants[k].channels != base.channels)
      return Status::failure(Result::invalid_data, variant + ": has " + std::to_string(variants[k].channels) +
                                                       " channel(s), its base layer " +
                                                       std::to_string(base.channels));
  }
  return {};
}

// The rig's settings, its maps, masks and layers.
Status load_rig_maps(Character& c, const std::string& path, RigImages& images,
                     std::vector<std::string>& warnings) {
  const Rig& rig = c.rig;
  c.smoothing = rig.dynamic.smoothing;
  c.gain_stretch = rig.dynamic.gain_stretch;
  c.gain_compress = rig.dynamic.gain_compress;
  c.weld_epsilon = rig.dynamic.weld_epsilon;
  c.dynamic = rig.dynamic.enabled;
  c.strain = rig.dynamic.strain;
  c.blend = rig.blend;
  c.green = rig.green;
  two_maps(rig, c.stretch_map, c.compress_map);
  static constexpr std::array<const char*, 4> kDirectionalRoles = {"compress_u", "compress_v", "stretch_u",
                                                                   "stretch_v"};
  for (size_t k = 0; k < rig.maps.size(); ++k)
    for (size_t role = 0; role < kDirectionalRoles.size(); ++role)
      if (rig.maps[k].name == kDirectionalRoles[role]) c.directional_maps[role] = int(k);
  if (rig.maps.size() > kShadedMaps)
    warnings.push_back(path + ": " + std::to_string(rig.maps.size()) +
                       " wrinkle maps; the renderer shades the first " + std::to_string(kShadedMaps) +
                       ", composite --rig bakes them all");
  c.maps.resize(rig.maps.size());
  for (size_t k = 0; k < rig.maps.size(); ++k) {
    if (Status error = images.read(rig.maps[k].path, c.maps[k]); !error) return error;
    if (c.maps[k].channels < 2)
      return Status::failure(Result::invalid_data,
                             rig.maps[k].path + ": a normal map needs 2, 3 or 4 channels, this one has 1");
  }
  if (rig.mask_paths.size() * 4 > kShadedRegions)
    warnings.push_back(path + ": " + std::to_string(rig.mask_paths.size()) +
                       " masks; the renderer shades the first " + std::to_string(kShadedRegions / 4) + " (" +
                       std::to_string(kShadedRegions) + " regions), composite --rig bakes them all");
  c.masks.resize(rig.mask_paths.size());
  for (size_t m = 0; m < rig.mask_paths.size(); ++m)
    if (Status error = images.read(rig.mask_paths[m], c.masks[m]); !error) return error;
  for (const Region& r : rig.regions) {
    if (r.mask >= c.masks.size() && !(c.masks.empty() && rig.regions.size() == 1))
      return Status::failure(Result::invalid_data, path + ": region \"" + r.name + "\" uses mask " +
                                                       std::to_string(r.mask) + " of " +
                                                       std::to_string(c.masks.size()));
    if (!c.masks.empty() && c.masks[r.mask].channels <= r.channel)
      return Status::failure(Result::invalid_data,
                             rig.mask_paths[r.mask] + ": region \"" + r.name + "\" needs channel " +
                                 "rgba"[r.channel] + ", but the mask has " +
                                 std::to_string(c.masks[r.mask].channels) + " channel(s)");
  }
  if (Status error = load_layer(rig, true, c.base_color, c.color_variants, path, images, warnings); !error)
    return error;
  return load_layer(rig, false, c.base_occlusion, c.occlusion_variants, path, images, warnings);
}

}  // namespace

Status load_character(const std::string& path, Character& c, std::vector<std::string>& warnings,
                      const std::vector<std::string>& nodes) {
  c = Character{};
  c.path = path;
  const bool rig_file = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  std::string mesh_path = path;
  if (rig_file) {
    if (Status error = load_rig(path, c.rig); !error) return error;
    c.has_rig = true;
    mesh_path = c.rig.mesh_path;
    c.bias = c.rig.dynamic.bias;
    if (!c.rig.capture.path.empty())
      if (Status error = load_capture(c.rig.capture.path, c.rig.capture.fps, c.take); !error) return error;
  }
  if (Status error = load_gltf(mesh_path, c.scene); !error) return error;
  warnings.insert(warnings.end(), c.scene.warnings.begin(), c.scene.warnings.end());
  if (Status error = choose_parts(c, path, mesh_path, nodes, warnings); !error) return error;
  RigImages images;
  if (c.has_rig)
    if (Status error = images.plan(rig_image_uses(c.rig)); !error) return error;
  if (Status error = decode_part_maps(c, images, warnings); !error) return error;
  if (!c.has_rig) return {};
  warn_unknown_morphs(c, path, warnings);
  return load_rig_maps(c, path, images, warnings);
}

void character_pose(const Character& c, int animation, float time, Pose& pose) {
  evaluate_pose(c.scene, animation, time, pose);
  if (c.take.times.empty()) return;
  for (const CharacterPart& part : c.parts) {
    const Mesh& mesh = c.scene.meshes[size_t(c.scene.nodes[size_t(part.node)].mesh)];
    std::vector<float>& weights = pose.morph[size_t(part.node)];
    for (size_t t = 0; t < mesh.target_names.size() && t < weights.size(); ++t)
      if (const int k = arkit_index(mesh.target_names[t]); k >= 0 && c.take.column_of[size_t(k)] >= 0)
        weights[t] = c.take.sample(k, time);
  }
}

SourceInputs source_inputs(const Character& c, const Pose& pose) {
  SourceInputs in;
  if (c.node >= 0 && size_t(c.node) < pose.morph.size()) {
    in.morph_names = &c.scene.meshes[size_t(c.scene.nodes[size_t(c.node)].mesh)].target_names;
    in.morph_weights = &pose.morph[size_t(c.node)];
  }
  in.take = c.take.times.empty() ? nullptr : &c.take;
  return in;
}

void two_maps(const Rig& rig, int& stretch, int& compress) {
  stretch = compress = -1;
  for (size_t k = 0; k < rig.maps.size(); ++k) {
    if (rig.maps[k].name == "stretch") stretch = int(k);
    if (rig.maps[k].name == "compress") compress = int(k);
  }
  if (stretch < 0 && compress < 0 && !rig.maps.empty()) {
    stretch = 0;
    compress = rig.maps.size() > 1 ? 1 : -1;
  }
}

std::vector<float> slot_weights(const Character& c, const Pose& pose, float time, int top_k) {
  if (!c.has_rig) return {};
  const Rig& rig = c.rig;
  const std::vector<float> a =
      map_weights_at(rig, time, source_inputs(c, pose), top_k >= 0 ? uint32_t(top_k) : rig.top_k);
  const size_t K = rig.maps.size(), slots = c.masks.empty() ? 1 : 4 * c.masks.size();
  std::vector<float> out(slots * K, 0.0f);
  for (size_t r = 0; r < rig.regions.size(); ++r) {
    const size_t slot = c.masks.empty() ? 0 : 4 * size_t(rig.regions[r].mask) + rig.regions[r].channel;
    for (size_t k = 0; k < K; ++k) out[slot * K + k] = std::min(1.0f, out[slot * K + k] + a[r * K + k]);
  }
  return out;
}

namespace {

// `m` with four channels: its own, then zeros.
Image rgba_mask(const Image& m) {
  if (m.channels == 4) return m;
  Image out;
  out.width = m.width;
  out.height = m.height;
  out.channels = 4;
  out.bits = m.bits;
  const size_t bytes = m.bits / 8, texels = size_t(m.width) * m.height;
  out.pixels.assign(texels * 4 * bytes, 0);
  for (size_t t = 0; t < texels; ++t)
    for (size_t c = 0; c < m.channels; ++c)
      std::memcpy(&out.pixels[(t * 4 + c) * bytes], &m.pixels[(t * m.channels + c) * bytes], bytes);
  return out;
}

}  // namespace

Status prepare_bake(const Character& c, RigBake& out) {
  out = {};
  if (!c.has_rig)
    return Status::failure(Result::invalid_argument, c.path + ": a rig bake takes a rig file (.json)");
  for (const CharacterPart& part : c.parts)
    if (part.node == c.node && part.base >= 0) out.base = &c.bases[size_t(part.base)];
  if (!out.base)
    return Status::failure(
        Result::invalid_data,
        c.path + ": no base normal map (give base_normal_map, or a normal texture on the mesh's material)");
  if (out.base->channels < 2)
    return Status::failure(Result::invalid_data,
                           c.path + ": the base normal map needs 2, 3 or 4 channels, this one has 1");
  for (const Image& m : c.masks) out.masks.push_back(rgba_mask(m));
  return {};
}

Status bake_rig(const Character& c, const RigBake& bake, float time, Image& out, int top_k, unsigned bits,
                ThreadPool* pool, std::vector<float>* map_weights) {
  if (!bake.base)
    return Status::failure(Result::invalid_argument, c.path + ": the bake was not prepared (prepare_bake)");
  if (bits != 0 && bits != 8 && bits != 16)
    return Status::failure(Result::invalid_argument, "bits must be 8 or 16, got " + std::to_string(bits));
  Pose pose;
  character_pose(c, c.scene.animations.empty() ? -1 : 0, time, pose);
  // Slot-major weights (region i of the composite = mask i/4, channel i%4), one slot without masks.
  std::vector<float> weights = slot_weights(c, pose, time, top_k);
  std::vector<ImageView> maps, masks;
  for (const Image& m : c.maps) maps.push_back(m.view());
  for (const Image& m : bake.masks) masks.push_back(m.view());
  const CompositeDesc desc{bake.base->view(), maps, masks, weights, c.rig.blend, c.rig.green, c.rig.green};
  Image result;
  result.width = bake.base->width;
  result.height = bake.base->height;
  result.channels = bake.base->channels == 4 ? 4 : 3;
  result.bits = bits ? bits : bake.base->bits;
  result.pixels.resize(size_t(result.width) * result.height * result.channels * result.bits / 8);
  const OutputImage target{result.pixels.data(), result.width, result.height,
                           result.channels,      result.bits,  0};
  if (Status s = validate(desc, target); !s) return std::move(s).within(c.path);
  composite(target, desc, pool);
  out = std::move(result);
  if (map_weights) *map_weights = std::move(weights);
  return {};
}

std::vector<float> simulation_times(float time, float step, bool temporal) {
  if (!temporal) return {time};
  return simulation_steps(-1.0f, time, step);
}

std::vector<float> simulation_steps(float after, float time, float step) {
  // The grid's times as floats, g_k = float(k * step) in double: those with after < g_k < time. The
  // first k from an estimate, moved until it is the first above `after` (the estimate's rounding).
  auto grid = [&](size_t k) { return float(double(k) * double(step)); };
  std::vector<float> times;
  size_t k = 0;
  if (after >= 0) {
    k = size_t(std::max(0.0, std::floor(double(after) / double(step)) - 1.0));
    while (grid(k) <= after) ++k;
  }
  for (; grid(k) < time; ++k) times.push_back(grid(k));
  times.push_back(time);
  return times;
}

}  // namespace wr::io
