// glTF mesh instances (io) as the GL backend's MeshData, and io's skinning pose as gl::SkinPose: the
// application layer between wrinkles::io and wrinkles::gl (the tool, the viewer, the tests), not
// part of the installed library.
#include "mesh_data.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace wr::gl {

namespace {

void cross(const float* a, const float* b, const float* c, double n[3]) {
  const double e1[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
  const double e2[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
  n[0] = e1[1] * e2[2] - e1[2] * e2[1];
  n[1] = e1[2] * e2[0] - e1[0] * e2[2];
  n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

// Area-weighted face normals summed per welded point, so both sides of a UV seam get one normal.
void rest_normals(const MeshData& m, const Topology& topology, std::vector<float>& out) {
  const std::span<const uint32_t> point = topology.point_ids();
  std::vector<double> sum(3 * topology.point_count(), 0.0);
  for (size_t f = 0; f < m.indices.size() / 3; ++f) {
    const uint32_t* t = &m.indices[3 * f];
    double n[3];
    cross(&m.rest[3 * t[0]], &m.rest[3 * t[1]], &m.rest[3 * t[2]], n);
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) sum[3 * point[t[c]] + k] += n[k];
  }
  out.assign(3 * m.vertex_count(), 0.0f);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const double* n = &sum[3 * point[v]];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; ++k) out[3 * v + k] = len > 0 ? float(n[k] / len) : (k == 2 ? 1.0f : 0.0f);
  }
}

// Per-vertex tangents from the gradients of `uv` (2 per vertex; summed over the vertex's faces,
// orthogonalised against the normal), handedness from the bitangent's side.
void uv_tangents(const MeshData& m, const std::vector<float>& uv, std::vector<float>& out) {
  const size_t V = m.vertex_count();
  std::vector<double> t(3 * V, 0.0), b(3 * V, 0.0);
  for (size_t f = 0; f < m.indices.size() / 3; ++f) {
    const uint32_t* i = &m.indices[3 * f];
    const float *p0 = &m.rest[3 * i[0]], *p1 = &m.rest[3 * i[1]], *p2 = &m.rest[3 * i[2]];
    const float *w0 = &uv[2 * i[0]], *w1 = &uv[2 * i[1]], *w2 = &uv[2 * i[2]];
    const double e1[3] = {double(p1[0]) - p0[0], double(p1[1]) - p0[1], double(p1[2]) - p0[2]};
    const double e2[3] = {double(p2[0]) - p0[0], double(p2[1]) - p0[1], double(p2[2]) - p0[2]};
    const double du1 = double(w1[0]) - w0[0], dv1 = double(w1[1]) - w0[1];
    const double du2 = double(w2[0]) - w0[0], dv2 = double(w2[1]) - w0[1];
    const double det = du1 * dv2 - du2 * dv1;
    if (!(std::abs(det) > 1e-20)) continue;
    const double r = 1.0 / det;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) {
        t[3 * i[c] + k] += (e1[k] * dv2 - e2[k] * dv1) * r;
        b[3 * i[c] + k] += (e2[k] * du1 - e1[k] * du2) * r;
      }
  }
  out.assign(4 * V, 0.0f);
  for (size_t v = 0; v < V; ++v) {
    const float* n = &m.normals[3 * v];
    double* tv = &t[3 * v];
    const double d = tv[0] * n[0] + tv[1] * n[1] + tv[2] * n[2];
    double o[3] = {tv[0] - d * n[0], tv[1] - d * n[1], tv[2] - d * n[2]};
    const double len = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    if (!(len > 1e-20)) continue;
    // Handedness: the bitangent cross(n, t) * w must point up the image, towards decreasing v
    // (glTF's normal textures: +Y is up; its UV origin is the image's top-left corner), as
    // MikkTSpace gives for glTF.
    const double c[3] = {n[1] * o[2] - n[2] * o[1], n[2] * o[0] - n[0] * o[2], n[0] * o[1] - n[1] * o[0]};
    const double* bv = &b[3 * v];  // dP/dv: down the image
    for (int k = 0; k < 3; ++k) out[4 * v + k] = float(o[k] / len);
    out[4 * v + 3] = c[0] * bv[0] + c[1] * bv[1] + c[2] * bv[2] > 0 ? -1.0f : 1.0f;
  }
}

}  // namespace

MeshData make_mesh_data(const io::Scene& scene, const io::InstanceMesh& instance, const Topology& topology) {
  const io::Mesh& mesh = scene.meshes[size_t(scene.nodes[size_t(instance.node)].mesh)];
  MeshData m;
  const size_t V = instance.vertex_count();
  m.rest = instance.rest;
  m.indices = instance.indices;
  m.bias = instance.bias.empty() ? std::vector<float>(V, 0.0f) : instance.bias;
  m.uv.assign(2 * V, 0.0f);
  m.color_uv.assign(2 * V, 0.0f);
  // COLOR_0 multiplies the base colour, unless it is the painted bias's source (data, not a colour).
  const bool colour_is_bias =
      instance.bias_source != io::BiasSource::attribute && instance.bias_source != io::BiasSource::none;
  bool any_colour = false;
  for (const io::Primitive& p : mesh.primitives) any_colour |= !p.color0.empty();
  if (any_colour && !colour_is_bias) m.colors.assign(4 * V, 1.0f);
  m.joints.assign(8 * V, 0);
  m.joint_weights.assign(8 * V, 0.0f);
  m.influences.assign(V, 0);
  for (const io::Primitive& p : mesh.primitives)
    m.morph_count = std::max(m.morph_count, uint32_t(p.morph_positions.size()));
  m.morph_deltas.assign(size_t(m.morph_count) * V * 3, 0.0f);
  bool all_normals = true, all_tangents = true;
  // The maps' UVs through their transform (Material::map_uv): the normal map's texels are addressed
  // by these, so its x axis is their u (a rotated or mirrored transform turns the tangent frame too).
  std::vector<float> tangent_uv(2 * V, 0.0f);
  for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const io::Primitive& p = mesh.primitives[pi];
    const size_t first = instance.first_vertex[pi], n = p.vertex_count;
    all_normals &= !p.normals.empty();
    // The UV sets: the one the texture-space data is read through (the normal texture's, else the
    // base colour's), and the base colour texture's.
    const io::Material* material = p.material >= 0 ? &scene.materials[size_t(p.material)] : nullptr;
    const std::vector<float>& main_set = material && material->map_texcoord() == 1 ? p.uv1 : p.uv0;
    const std::vector<float>& colour_set = material && material->base_color_texcoord == 1 ? p.uv1 : p.uv0;
    all_tangents &= !p.tangents.empty() && !main_set.empty();
    if (main_set.size() == 2 * n) {
      std::copy(main_set.begin(), main_set.end(), m.uv.begin() + 2 * first);
      static constexpr float kIdentity[2][3] = {{1, 0, 0}, {0, 1, 0}};
      const float(&t)[2][3] = material ? material->map_uv() : kIdentity;
      for (size_t v = 0; v < n; ++v) {
        const float u = main_set[2 * v], w = main_set[2 * v + 1];
        for (int r = 0; r < 2; ++r) tangent_uv[2 * (first + v) + r] = t[r][0] * u + t[r][1] * w + t[r][2];
      }
    }
    if (colour_set.size() == 2 * n)
      std::copy(colour_set.begin(), colour_set.end(), m.color_uv.begin() + 2 * first);
    if (!m.colors.empty() && p.color0.size() == 4 * n)
      std::copy(p.color0.begin(), p.color0.end(), m.colors.begin() + 4 * first);
    for (size_t v = 0; v < n; ++v) {
      m.influences[first + v] = p.influences;
      for (uint32_t k = 0; k < p.influences; ++k) {
        m.joints[8 * (first + v) + k] = p.joints[v * p.influences + k];
        m.joint_weights[8 * (first + v) + k] = p.weights[v * p.influences + k];
      }
    }
    for (size_t t = 0; t < p.morph_positions.size(); ++t)
      std::copy(p.morph_positions[t].begin(), p.morph_positions[t].end(),
                m.morph_deltas.begin() + 3 * (t * V + first));
  }
  if (all_normals) {
    m.normals.reserve(3 * V);
    for (const io::Primitive& p : mesh.primitives)
      m.normals.insert(m.normals.end(), p.normals.begin(), p.normals.end());
  } else {
    rest_normals(m, topology, m.normals);
  }
  if (all_tangents) {
    m.tangents.reserve(4 * V);
    for (const io::Primitive& p : mesh.primitives)
      m.tangents.insert(m.tangents.end(), p.tangents.begin(), p.tangents.end());
  } else {
    uv_tangents(m, tangent_uv, m.tangents);
  }
  return m;
}

}  // namespace wr::gl
