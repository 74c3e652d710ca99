#include "wrinkles/io/instance.h"

#include <algorithm>

namespace wr::io {

InstanceMesh make_instance_mesh(const Scene& scene, int node, BiasSource bias,
                                std::vector<std::string>& warnings) {
  InstanceMesh inst;
  inst.node = node;
  inst.bias_source = bias;
  const Mesh& mesh = scene.meshes[size_t(scene.nodes[size_t(node)].mesh)];
  bool any_bias = false;
  for (const Primitive& p : mesh.primitives)
    any_bias |= bias == BiasSource::none        ? false
                : bias == BiasSource::attribute ? !p.wrinkle_bias.empty()
                                                : !p.color0.empty();
  uint32_t base = 0;
  for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const Primitive& p = mesh.primitives[pi];
    inst.first_vertex.push_back(base);
    inst.rest.insert(inst.rest.end(), p.positions.begin(), p.positions.end());
    for (uint32_t i : p.indices) inst.indices.push_back(base + i);
    if (any_bias) {
      if (bias == BiasSource::attribute) {
        if (p.wrinkle_bias.empty())
          inst.bias.insert(inst.bias.end(), p.vertex_count, 0.0f);
        else
          inst.bias.insert(inst.bias.end(), p.wrinkle_bias.begin(), p.wrinkle_bias.end());
      } else {
        const size_t channel = size_t(bias) - size_t(BiasSource::color_r);
        if (p.color0.empty() && p.vertex_count)
          warnings.push_back("nodes[" + std::to_string(node) + "] primitive " + std::to_string(pi) +
                             ": no COLOR_0, bias 0");
        for (uint32_t v = 0; v < p.vertex_count; ++v)
          inst.bias.push_back(
              p.color0.empty() ? 0.0f : std::clamp(2.0f * p.color0[4 * v + channel] - 1.0f, -1.0f, 1.0f));
      }
    }
    base += p.vertex_count;
  }
  if (bias != BiasSource::attribute && bias != BiasSource::none && !any_bias)
    warnings.push_back("nodes[" + std::to_string(node) + "]: no COLOR_0 for --bias-from-color; bias 0");
  inst.first_vertex.push_back(base);
  return inst;
}

std::vector<float> instance_uvs(const Scene& scene, const InstanceMesh& instance) {
  const Mesh& mesh = scene.meshes[size_t(scene.nodes[size_t(instance.node)].mesh)];
  std::vector<float> uv;
  uv.reserve(2 * instance.vertex_count());
  for (const Primitive& p : mesh.primitives) {
    const Material* m = p.material >= 0 ? &scene.materials[size_t(p.material)] : nullptr;
    const std::vector<float>& set = m && m->map_texcoord() == 1 ? p.uv1 : p.uv0;
    if (set.size() != 2 * size_t(p.vertex_count)) return {};
    const Material plain;
    const float(&t)[2][3] = (m ? *m : plain).map_uv();
    for (size_t v = 0; v < p.vertex_count; ++v) {
      const float u = set[2 * v], w = set[2 * v + 1];
      uv.push_back(t[0][0] * u + t[0][1] * w + t[0][2]);
      uv.push_back(t[1][0] * u + t[1][1] * w + t[1][2]);
    }
  }
  return uv.size() == 2 * instance.vertex_count() ? uv : std::vector<float>{};
}

std::vector<uint32_t> file_order(const Scene& scene, const InstanceMesh& instance) {
  const Mesh& mesh = scene.meshes[size_t(scene.nodes[size_t(instance.node)].mesh)];
  std::vector<uint32_t> order(instance.vertex_count());
  for (size_t p = 0; p + 1 < instance.first_vertex.size() && p < mesh.primitives.size(); ++p) {
    const uint32_t first = instance.first_vertex[p], n = instance.first_vertex[p + 1] - first;
    const std::vector<uint32_t>& from_file = mesh.primitives[p].file_vertex;
    for (uint32_t v = 0; v < n; ++v) order[first + (from_file.size() == n ? from_file[v] : v)] = first + v;
  }
  return order;
}

void concatenate(const std::vector<std::vector<float>>& per_primitive, std::vector<float>& out) {
  out.clear();
  for (const auto& p : per_primitive) out.insert(out.end(), p.begin(), p.end());
}

}  // namespace wr::io
