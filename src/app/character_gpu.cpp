#include "character_gpu.h"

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
    Status status = build_topology(p.topology, cp.mesh.indices, cp.mesh.rest.data(), cp.mesh.vertex_count(),
                                   0, {.smoothing = smoothing, .weld_epsilon = c.weld_epsilon});
    if (!status) return std::move(status).within(where);
    p.data = make_mesh_data(c.scene, cp.mesh, p.topology);
    if (Status error = p.mesh.upload(p.data, p.topology); !error) return std::move(error).within(where);
  }
  auto normal_map = [&](Texture& t, const io::Image& image, const std::string& what) -> Status {
    if (image.pixels.empty()) return {};
    if (Status error = t.upload_normal_map(image.view()); !error)
      return std::move(error).within(c.path + ": " + what);
    return {};
  };
  bases.clear();
  bases.resize(c.bases.size());
  for (size_t b = 0; b < c.bases.size(); ++b)
    if (Status e = normal_map(bases[b], c.bases[b], "base normal map"); !e) return e;
  colors.clear();
  colors.resize(c.colors.size());
  for (size_t k = 0; k < c.colors.size(); ++k)
    if (Status e = colors[k].upload_color(c.colors[k].view()); !e)
      return std::move(e).within(c.path + ": base colour texture");
  occlusions.clear();
  occlusions.resize(c.occlusions.size());
  for (size_t k = 0; k < c.occlusions.size(); ++k)
    if (Status e = occlusions[k].upload_data(c.occlusions[k].view()); !e)
      return std::move(e).within(c.path + ": occlusion texture");
  if (c.strain.measure != Measure::area)
    if (Status e = ensure_strain(c, c.strain.measure); !e) return e;
  return upload_rig_textures(c);
}

Status CharacterGpu::ensure_strain(const io::Character& c, Measure measure) {
  for (size_t i = 0; i < parts.size() && i < c.parts.size(); ++i) {
    Part& p = *parts[i];
    if (measure == Measure::area || (measure == Measure::edge ? p.mesh.has_edges() : p.mesh.has_face_uv()))
      continue;
    if (!c.parts[i].deformed) continue;  // no dynamic weights
    const std::vector<float> uvs =
        measure == Measure::directional ? io::instance_uvs(c.scene, c.parts[i].mesh) : std::vector<float>{};
    StrainTopology edges;
    if (Status e = build_strain(edges, p.topology, c.parts[i].mesh.rest.data(), 0,
                                uvs.empty() ? nullptr : uvs.data(), measure);
        !e)
      return std::move(e).within(c.path + ": nodes[" + std::to_string(c.parts[i].node) + "]");
    if (Status e = p.mesh.upload_strain(edges); !e)
      return std::move(e).within(c.path + ": nodes[" + std::to_string(c.parts[i].node) + "]");
  }
  return {};
}

Status CharacterGpu::upload_rig_textures(const io::Character& c) {
  maps = Texture{};
  masks = Texture{};
  color_layers = Texture{};
  occlusion_layers = Texture{};
  color_variants = occlusion_variants = 0;
  std::vector<const io::Image*> images;
  std::vector<ImageView> views;
  for (size_t k = 0; k < c.maps.size() && k < WR_MAX_MAPS; ++k) images.push_back(&c.maps[k]);
  if (!images.empty())
    if (Status e = maps.upload_normal_maps(view_pointers(images, views)); !e)
      return std::move(e).within(c.path + ": wrinkle maps");
  images.clear();
  for (size_t m = 0; m < c.masks.size() && m < WR_MAX_MASKS; ++m) images.push_back(&c.masks[m]);
  io::Image everywhere;  // one region and no mask: the region covers the whole surface (as in the bake)
  everywhere.width = everywhere.height = 1, everywhere.channels = 1, everywhere.pixels = {255};
  if (c.has_rig && c.masks.empty() && c.rig.regions.size() == 1) images.push_back(&everywhere);
  if (!images.empty())
    if (Status e = masks.upload_masks(view_pointers(images, views)); !e)
      return std::move(e).within(c.path + ": masks");
  struct LayerSource {
    const io::Image& base;
    const std::vector<io::Image>& variants;
    Texture& texture;
    uint32_t& bits;
    const char* what;
  };
  for (const LayerSource& l :
       {LayerSource{c.base_color, c.color_variants, color_layers, color_variants, ": colour layers"},
        LayerSource{c.base_occlusion, c.occlusion_variants, occlusion_layers, occlusion_variants,
                    ": occlusion layers"}}) {
    if (l.base.pixels.empty()) continue;
    images.assign(1, &l.base);
    for (size_t k = 0; k < l.variants.size() && k < WR_MAX_MAPS; ++k) {
      images.push_back(l.variants[k].pixels.empty() ? nullptr : &l.variants[k]);
      if (images.back()) l.bits |= 1u << k;
    }
    if (Status e = l.texture.upload_layers(view_pointers(images, views)); !e)
      return std::move(e).within(c.path + l.what);
  }
  return {};
}

void CharacterGpu::set_pose(const io::Character& c, const io::Pose& pose) {
  for (size_t i = 0; i < parts.size(); ++i) {
    const int node = c.parts[i].node;
    const io::SkinningPose skinning = io::skinning_pose(c.scene, node, pose);
    parts[i]->mesh.set_pose(skin_pose(skinning), pose.morph[size_t(node)]);
    parts[i]->display = skinning.display;
  }
}

Status CharacterGpu::update_weights(Renderer& renderer, const WeightSettings& settings) {
  timings.deform_ms = timings.weights_ms = 0;
  for (const std::unique_ptr<Part>& p : parts) {
    if (Status refused = renderer.update_weights(p->mesh, settings); !refused) return refused;
    timings.deform_ms += renderer.timings().deform_ms;
    timings.weights_ms += renderer.timings().weights_ms;
  }
  return {};
}

Material CharacterGpu::material(const io::Character& c, const io::Pose& pose, float time, int top_k) const {
  static_assert(io::kShadedMaps == WR_MAX_MAPS && io::kShadedRegions == WR_MAX_REGIONS);
  Material m;
  m.maps = maps.id() ? &maps : nullptr;
  m.masks = masks.id() ? &masks : nullptr;
  m.mask_count = masks.layers();
  m.color_layers = color_layers.id() ? &color_layers : nullptr;
  m.occlusion_layers = occlusion_layers.id() ? &occlusion_layers : nullptr;
  m.color_variants = color_variants;
  m.occlusion_variants = occlusion_variants;
  // The dynamic weight's maps; a role the rig lacks gets a flat slot past its maps, so the weights
  // and influence views still show it.
  const uint32_t K = uint32_t(std::min<size_t>(c.maps.size(), WR_MAX_MAPS));
  uint32_t next = K;
  auto role = [&](int k) {
    return k >= 0 && uint32_t(k) < K ? uint32_t(k) : next < WR_MAX_MAPS ? next++ : uint32_t(WR_MAX_MAPS);
  };
  m.stretch_map = role(c.stretch_map);
  m.compress_map = role(c.compress_map);
  uint32_t* directional[4] = {&m.compress_u_map, &m.compress_v_map, &m.stretch_u_map, &m.stretch_v_map};
  for (int r = 0; r < 4; ++r)
    if (c.directional_maps[r] >= 0 && uint32_t(c.directional_maps[r]) < K)
      *directional[r] = uint32_t(c.directional_maps[r]);
  m.map_count = std::max(K, next);
  const std::vector<float> a = io::slot_weights(c, pose, time, top_k);
  const size_t rig_maps = c.maps.size(), slots = rig_maps ? a.size() / rig_maps : 0;
  for (size_t slot = 0; slot < slots && slot < WR_MAX_REGIONS; ++slot)
    for (size_t k = 0; k < K; ++k) m.set_weight(slot, k, a[slot * rig_maps + k]);
  m.blend = c.blend;
  m.green = c.green;
  m.dynamic = c.dynamic;
  return m;
}

void CharacterGpu::draw(Renderer& renderer, const io::Character& c, const Material& material,
                        const DrawDesc& desc, RenderTarget& target) {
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
    std::copy(&cp.color_uv[0][0], &cp.color_uv[0][0] + 6, &m.albedo_uv[0][0]);
    std::copy(&cp.map_uv[0][0], &cp.map_uv[0][0] + 6, &m.map_uv[0][0]);
    m.occlusion_map = cp.occlusion >= 0 && occlusions[size_t(cp.occlusion)].id()
                          ? &occlusions[size_t(cp.occlusion)]
                          : nullptr;
    m.occlusion_strength = cp.occlusion_strength;
    m.occlusion_on_color_uv = cp.occlusion_on_color_uv;
    std::copy(&cp.occlusion_uv[0][0], &cp.occlusion_uv[0][0] + 6, &m.occlusion_uv[0][0]);
    m.animated = material.animated && cp.rigged;
    if (!cp.rigged)
      m.color_layers = m.occlusion_layers = nullptr;  // the rig's layers are its nodes' textures
    // The colour layer is the base colour: the material's factor multiplies it (glTF's
    // baseColorFactor times its texture), not the skin-like default.
    else if (m.color_layers && !cp.has_material)
      std::fill(m.albedo, m.albedo + 3, 1.0f);
    m.dynamic = material.dynamic && cp.deformed;
    part_desc.model = parts[i]->display;
    part_desc.clear = desc.clear && i == 0;
    renderer.draw(parts[i]->mesh, m, part_desc, target);
    timings.shading_ms += renderer.timings().shading_ms;
  }
}

io::Mat4 display_transform(const io::Character& c, const io::CharacterPart& part, const io::Pose& pose) {
  return io::skinning_pose(c.scene, part.node, pose).display;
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
          lo[k] = std::min(lo[k], x);
          hi[k] = std::max(hi[k], x);
        }
  }
}

}  // namespace wr::gl
