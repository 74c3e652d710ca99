#include "wrinkles/io/character.h"

#include <algorithm>

#include "wrinkles/io/image.h"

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

namespace {

BiasSource bias_source(const std::string& bias) {
  if (bias == "color.r") return BiasSource::color_r;
  if (bias == "color.g") return BiasSource::color_g;
  if (bias == "color.b") return BiasSource::color_b;
  if (bias == "color.a") return BiasSource::color_a;
  return BiasSource::automatic;
}

// The two maps the renderer shows, by role: the maps named stretch / compress (always so in the signed
// form), else a general-form rig's first two; -1 where there is none.
void two_maps(const Rig& rig, int& stretch, int& compress) {
  stretch = compress = -1;
  for (size_t k = 0; k < rig.maps.size(); ++k) {
    if (rig.maps[k].name == "stretch") stretch = int(k);
    if (rig.maps[k].name == "compress") compress = int(k);
  }
  if (stretch < 0 && compress < 0) stretch = 0, compress = rig.maps.size() > 1 ? 1 : -1;
}

// The normal texture of the first primitive of the instance that has one, if it is a PNG.
void material_normal_map(Character& c, std::vector<std::string>& warnings) {
  const Mesh& mesh = c.scene.meshes[size_t(c.scene.nodes[size_t(c.node)].mesh)];
  for (const Primitive& p : mesh.primitives) {
    if (p.material < 0) continue;
    const Material& m = c.scene.materials[size_t(p.material)];
    if (m.normal_image < 0) continue;
    const ImageRef& image = c.scene.images[size_t(m.normal_image)];
    if (image.bytes.empty()) {
      warnings.push_back(c.path + ": the normal texture \"" + image.uri + "\" could not be read; shading with a flat base");
      return;
    }
    const std::string name = c.path + ": images[" + std::to_string(m.normal_image) + "]";
    if (std::string error = read_image_memory(image.bytes, name, c.base); !error.empty()) {
      warnings.push_back(error + "; shading with a flat base");
      c.base = {};
    }
    c.normal_scale = m.normal_scale;
    return;
  }
}

}  // namespace

std::string load_character(const std::string& path, Character& c, std::vector<std::string>& warnings) {
  c = Character{};
  c.path = path;
  const bool rig_file = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  std::string mesh_path = path, node_name;
  if (rig_file) {
    if (std::string error = load_rig(path, c.rig); !error.empty()) return error;
    c.has_rig = true;
    mesh_path = c.rig.mesh_path;
    node_name = c.rig.node;
  }
  if (std::string error = load_gltf(mesh_path, c.scene); !error.empty()) return error;
  warnings.insert(warnings.end(), c.scene.warnings.begin(), c.scene.warnings.end());
  c.node = find_mesh_node(c.scene, node_name);
  if (c.node < 0)
    return (rig_file ? path + ": mesh.node: no mesh node named or numbered \"" + node_name + "\" in " + mesh_path
                     : path + ": no mesh to show");
  c.mesh = make_instance_mesh(c.scene, c.node, c.has_rig ? bias_source(c.rig.dynamic.bias) : BiasSource::automatic, warnings);
  if (c.has_rig && c.rig.dynamic.bias == "none") c.mesh.bias.clear();
  if (c.mesh.indices.empty()) return mesh_path + ": nodes[" + std::to_string(c.node) + "] has no triangles";
  if (!c.has_rig) {
    material_normal_map(c, warnings);
    return "";
  }
  const Rig& rig = c.rig;
  c.smoothing = rig.dynamic.smoothing;
  c.gain_stretch = rig.dynamic.gain_stretch;
  c.gain_compress = rig.dynamic.gain_compress;
  c.weld_epsilon = rig.dynamic.weld_epsilon;
  c.dynamic = rig.dynamic.enabled;
  c.blend = rig.blend;
  c.green = rig.green;
  if (!rig.base_normal_map_path.empty()) {
    if (std::string error = read_image(rig.base_normal_map_path, c.base); !error.empty()) return error;
  } else {
    material_normal_map(c, warnings);
  }
  int stretch = -1, compress = -1;
  two_maps(rig, stretch, compress);
  if (rig.maps.size() > 2)
    warnings.push_back(path + ": " + std::to_string(rig.maps.size()) + " wrinkle maps; the renderer shows two (\"" +
                       rig.maps[size_t(std::max(stretch, 0))].name + "\" as stretch" +
                       (compress >= 0 ? ", \"" + rig.maps[size_t(compress)].name + "\" as compress" : std::string()) + ")");
  if (stretch >= 0)
    if (std::string error = read_image(rig.maps[size_t(stretch)].path, c.stretch); !error.empty()) return error;
  if (compress >= 0)
    if (std::string error = read_image(rig.maps[size_t(compress)].path, c.compress); !error.empty()) return error;
  if (rig.regions.size() > 16) return path + ": regions: " + std::to_string(rig.regions.size()) + " regions; the renderer takes 16 (four masks)";
  c.masks.resize(rig.mask_paths.size());
  for (size_t m = 0; m < rig.mask_paths.size(); ++m)
    if (std::string error = read_image(rig.mask_paths[m], c.masks[m]); !error.empty()) return error;
  for (const Region& r : rig.regions)
    if (r.mask >= c.masks.size() && !(c.masks.empty() && rig.regions.size() == 1))
      return path + ": region \"" + r.name + "\" uses mask " + std::to_string(r.mask) + " of " + std::to_string(c.masks.size());
  return "";
}

void region_weights(const Character& c, const Pose& pose, float time, std::vector<float>& stretch, std::vector<float>& compress) {
  stretch.assign(16, 0.0f);
  compress.assign(16, 0.0f);
  if (!c.has_rig) return;
  const Rig& rig = c.rig;
  const Mesh& mesh = c.scene.meshes[size_t(c.scene.nodes[size_t(c.node)].mesh)];
  const std::vector<float>& morph = pose.morph[size_t(c.node)];
  int si = -1, ci = -1;
  two_maps(rig, si, ci);
  for (const Region& r : rig.regions) {
    const size_t slot = 4 * size_t(r.mask) + r.channel;
    if (slot >= 16) continue;
    if (rig.signed_form) {
      const float s = evaluate(r.weight, time, mesh.target_names, morph);
      stretch[slot] = std::max(-s, 0.0f);
      compress[slot] = std::max(s, 0.0f);
    } else {
      if (si >= 0 && size_t(si) < r.map_weights.size()) stretch[slot] = evaluate(r.map_weights[size_t(si)], time, mesh.target_names, morph);
      if (ci >= 0 && size_t(ci) < r.map_weights.size()) compress[slot] = evaluate(r.map_weights[size_t(ci)], time, mesh.target_names, morph);
    }
  }
}

}  // namespace wr::io
