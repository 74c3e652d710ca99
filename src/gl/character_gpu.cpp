#include "wrinkles/gl/character_gpu.h"

#include <epoxy/gl.h>

#include <numbers>
#include <algorithm>
#include <cmath>

namespace wr::gl {

Status CharacterGpu::upload(const io::Character& c, Smoothing smoothing) {
  parts.clear();
  for (size_t i = 0; i < c.parts.size(); ++i) {
    const io::CharacterPart& cp = c.parts[i];
    parts.push_back(std::make_unique<Part>());
    Part& p = *parts.back();
    const std::string where = c.path + ": nodes[" + std::to_string(cp.node) + "]";
    Status status = build_topology(p.topology, cp.mesh.indices, cp.mesh.rest.data(), cp.mesh.vertex_count(), 0,
                                   {.smoothing = smoothing, .weld_epsilon = c.weld_epsilon});
    if (!status) return std::move(status).within(where);
    p.data = make_mesh_data(c.scene, cp.mesh, p.topology);
    if (Status error = p.mesh.upload(p.data, p.topology); !error) return std::move(error).within(where);
  }
  auto normal_map = [&](Texture& t, const io::Image& image, const std::string& what) -> Status {
    if (image.pixels.empty()) return {};
    if (Status error = t.upload_normal_map(image); !error) return std::move(error).within(c.path + ": " + what);
    return {};
  };
  bases.clear();
  bases.resize(c.bases.size());
  for (size_t b = 0; b < c.bases.size(); ++b)
    if (Status e = normal_map(bases[b], c.bases[b], "base normal map"); !e) return e;
  colors.clear();
  colors.resize(c.colors.size());
  for (size_t k = 0; k < c.colors.size(); ++k)
    if (Status e = colors[k].upload_color(c.colors[k]); !e) return std::move(e).within(c.path + ": base colour texture");
  if (Status e = normal_map(stretch, c.stretch, "stretch map"); !e) return e;
  if (Status e = normal_map(compress, c.compress, "compress map"); !e) return e;
  masks.clear();
  masks.resize(std::min<size_t>(c.masks.size(), WR_MAX_MASKS));
  for (size_t m = 0; m < masks.size(); ++m)
    if (Status error = masks[m].upload_mask(c.masks[m]); !error) return std::move(error).within(c.path + ": masks[" + std::to_string(m) + "]");
  if (c.has_rig && c.masks.empty() && c.rig.regions.size() == 1) {
    // One region and no mask: the region covers the whole surface (as in the composite bake).
    io::Image everywhere;
    everywhere.width = everywhere.height = 1, everywhere.channels = 1, everywhere.pixels = {255};
    masks.resize(1);
    if (Status error = masks[0].upload_mask(everywhere); !error) return std::move(error).within(c.path + ": the one region's mask");
  }
  return {};
}

void CharacterGpu::set_pose(const io::Character& c, const io::Pose& pose) {
  for (size_t i = 0; i < parts.size(); ++i) {
    const int node = c.parts[i].node;
    const io::SkinningPose skinning = io::skinning_pose(c.scene, node, pose);
    parts[i]->mesh.set_pose(skinning, pose.morph[size_t(node)]);
    parts[i]->display = skinning.skinned ? skinning.display : pose.world[size_t(node)];
  }
}

void CharacterGpu::update_weights(Renderer& renderer, const WeightSettings& settings) {
  timings.deform_ms = timings.weights_ms = 0;
  for (const std::unique_ptr<Part>& p : parts) {
    renderer.update_weights(p->mesh, settings);
    timings.deform_ms += renderer.timings().deform_ms, timings.weights_ms += renderer.timings().weights_ms;
  }
}

Material CharacterGpu::material(const io::Character& c, const io::Pose& pose, float time) const {
  Material m;
  m.stretch = stretch.id() ? &stretch : nullptr;
  m.compress = compress.id() ? &compress : nullptr;
  m.mask_count = uint32_t(masks.size());
  for (size_t i = 0; i < masks.size(); ++i) m.masks[i] = &masks[i];
  std::vector<float> s, k;
  io::region_weights(c, pose, time, s, k);
  for (size_t r = 0; r < WR_MAX_REGIONS && r < s.size(); ++r) m.stretch_weights[r] = s[r], m.compress_weights[r] = k[r];
  m.blend = c.blend;
  m.green = c.green;
  m.dynamic = c.dynamic;
  return m;
}

void CharacterGpu::draw(Renderer& renderer, const io::Character& c, const Material& material, const DrawDesc& desc,
                        RenderTarget& target) {
  DrawDesc part_desc = desc;
  timings.shading_ms = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    const io::CharacterPart& cp = c.parts[i];
    Material m = material;
    m.base = cp.base >= 0 && bases[size_t(cp.base)].id() ? &bases[size_t(cp.base)] : nullptr;
    m.normal_scale = cp.normal_scale;
    if (cp.has_material) std::copy(cp.base_color, cp.base_color + 3, m.albedo);
    m.albedo_map = cp.color >= 0 && colors[size_t(cp.color)].id() ? &colors[size_t(cp.color)] : nullptr;
    std::copy(&cp.base_uv[0][0], &cp.base_uv[0][0] + 6, &m.base_uv[0][0]);
    m.animated = material.animated && cp.rigged;
    m.dynamic = material.dynamic && cp.deformed;
    part_desc.model = parts[i]->display;
    part_desc.clear = desc.clear && i == 0;
    renderer.draw(parts[i]->mesh, m, part_desc, target);
    timings.shading_ms += renderer.timings().shading_ms;
  }
}

io::Mat4 display_transform(const io::Character& c, const io::CharacterPart& part, const io::Pose& pose) {
  const io::Node& node = c.scene.nodes[size_t(part.node)];
  if (node.skin >= 0) return io::skinning_pose(c.scene, part.node, pose).display;
  return pose.world[size_t(part.node)];
}

void expand_bounds(const io::Character& c, const io::Pose& pose, float lo[3], float hi[3]) {
  std::vector<std::vector<float>> per_primitive;
  for (const io::CharacterPart& part : c.parts) {
    io::deform_instance(c.scene, part.node, pose, per_primitive);
    const io::Mat4 m = display_transform(c, part, pose);
    for (const std::vector<float>& p : per_primitive)
      for (size_t v = 0; v + 2 < p.size(); v += 3)
        for (size_t k = 0; k < 3; ++k) {
          const float x = m[k] * p[v] + m[4 + k] * p[v + 1] + m[8 + k] * p[v + 2] + m[12 + k];
          lo[k] = std::min(lo[k], x), hi[k] = std::max(hi[k], x);
        }
  }
}

}  // namespace wr::gl
