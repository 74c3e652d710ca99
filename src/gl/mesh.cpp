#include "wrinkles/gl/mesh.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "wrinkles/gpu_data.h"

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

// Per-vertex tangents from UV gradients (summed over the vertex's faces, orthogonalised against the
// normal), handedness from the bitangent's side.
void uv_tangents(const MeshData& m, std::vector<float>& out) {
  const size_t V = m.vertex_count();
  std::vector<double> t(3 * V, 0.0), b(3 * V, 0.0);
  for (size_t f = 0; f < m.indices.size() / 3; ++f) {
    const uint32_t* i = &m.indices[3 * f];
    const float *p0 = &m.rest[3 * i[0]], *p1 = &m.rest[3 * i[1]], *p2 = &m.rest[3 * i[2]];
    const float *w0 = &m.uv[2 * i[0]], *w1 = &m.uv[2 * i[1]], *w2 = &m.uv[2 * i[2]];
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

// The per-vertex records of WR_SSBO_VERTICES (gpu_types.h): rest data, skin, group and point.
std::vector<VertexIn> vertex_records(const MeshData& m, const GpuTopologyData& g) {
  const size_t V = m.vertex_count();
  std::vector<VertexIn> vertex_in(V);
  for (size_t v = 0; v < V; ++v) {
    VertexIn& o = vertex_in[v];
    std::memset(&o, 0, sizeof o);
    for (int k = 0; k < 3; ++k) o.rest[k] = m.rest[3 * v + k], o.normal[k] = m.normals[3 * v + k];
    for (int k = 0; k < 4; ++k) o.tangent[k] = m.tangents[4 * v + k];
    if (o.tangent[3] == 0.0f) o.tangent[3] = 1.0f;
    o.rest[3] = m.bias[v];
    o.normal[3] = g.vertex_on_seam[v] ? 1.0f : 0.0f;
    o.uv[0] = m.uv[2 * v], o.uv[1] = m.uv[2 * v + 1];
    o.group = g.vertex_group[v];
    o.point = g.vertex_point[v];
    for (int k = 0; k < 4; ++k) {
      o.joints0[k] = m.joints[8 * v + k], o.joints1[k] = m.joints[8 * v + 4 + k];
      o.weights0[k] = m.joint_weights[8 * v + k], o.weights1[k] = m.joint_weights[8 * v + 4 + k];
    }
    o.influences = m.influences[v];
  }
  return vertex_in;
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
  m.joints.assign(8 * V, 0);
  m.joint_weights.assign(8 * V, 0.0f);
  m.influences.assign(V, 0);
  for (const io::Primitive& p : mesh.primitives) m.morph_count = std::max(m.morph_count, uint32_t(p.morph_positions.size()));
  m.morph_deltas.assign(size_t(m.morph_count) * V * 3, 0.0f);
  bool all_normals = true, all_tangents = true;
  for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
    const io::Primitive& p = mesh.primitives[pi];
    const size_t first = instance.first_vertex[pi], n = p.vertex_count;
    all_normals &= !p.normals.empty();
    all_tangents &= !p.tangents.empty() && !p.uv0.empty();
    if (!p.uv0.empty()) std::copy(p.uv0.begin(), p.uv0.end(), m.uv.begin() + 2 * first);
    for (size_t v = 0; v < n; ++v) {
      m.influences[first + v] = p.influences;
      for (uint32_t k = 0; k < p.influences; ++k) {
        m.joints[8 * (first + v) + k] = p.joints[v * p.influences + k];
        m.joint_weights[8 * (first + v) + k] = p.weights[v * p.influences + k];
      }
    }
    for (size_t t = 0; t < p.morph_positions.size(); ++t)
      std::copy(p.morph_positions[t].begin(), p.morph_positions[t].end(), m.morph_deltas.begin() + 3 * (t * V + first));
  }
  if (all_normals) {
    m.normals.reserve(3 * V);
    for (const io::Primitive& p : mesh.primitives) m.normals.insert(m.normals.end(), p.normals.begin(), p.normals.end());
  } else {
    rest_normals(m, topology, m.normals);
  }
  if (all_tangents) {
    m.tangents.reserve(4 * V);
    for (const io::Primitive& p : mesh.primitives) m.tangents.insert(m.tangents.end(), p.tangents.begin(), p.tangents.end());
  } else {
    uv_tangents(m, m.tangents);
  }
  return m;
}

GpuMesh::~GpuMesh() {
  glDeleteBuffers(buffer_count, buffers_);
  if (vao_) glDeleteVertexArrays(1, &vao_);
  const GLuint textures[] = {accumulation_texture_, raster_texture_, smoothed_texture_};
  const GLuint fbos[] = {accumulation_fbo_, raster_fbo_, smoothed_fbo_};
  glDeleteTextures(3, textures);
  glDeleteFramebuffers(3, fbos);
}

Status GpuMesh::upload(const MeshData& m, const Topology& topology) {
  const size_t V = m.vertex_count(), F = m.indices.size() / 3;
  if (V == 0 || F == 0) return Status::failure(Result::invalid_argument, "the mesh has no triangles");
  if (topology.vertex_count() != V || topology.face_count() != F) return Status::failure(Result::invalid_argument, "the topology was built for another mesh");
  GLint max_block = 0;
  glGetIntegerv(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_block);
  if (V * sizeof(VertexIn) > size_t(max_block) || size_t(m.morph_count) * V * 12 > size_t(max_block))
    return Status::failure(Result::too_large, "the mesh is too large for this GL's shader storage blocks (" + std::to_string(max_block) + " bytes)");
  if (!buffers_[0]) glCreateBuffers(buffer_count, buffers_);
  if (!vao_) glCreateVertexArrays(1, &vao_);

  GpuTopologyData g;  // the core's GPU data contract: the same arrays a Vulkan or D3D host uploads
  gpu_topology_data(topology, g);
  const std::vector<VertexIn> vertex_in = vertex_records(m, g);

  auto store = [&](Buffer b, const void* data, size_t bytes, GLbitfield flags = 0) {
    glDeleteBuffers(1, &buffers_[b]);
    glCreateBuffers(1, &buffers_[b]);
    glNamedBufferStorage(buffers_[b], GLsizeiptr(std::max<size_t>(bytes, 16)), bytes ? data : nullptr, flags);
  };
  store(vertices, vertex_in.data(), vertex_in.size() * sizeof(VertexIn));
  store(morph_deltas, m.morph_deltas.data(), m.morph_deltas.size() * sizeof(float));
  store(deformed, nullptr, V * sizeof(DeformedVertex));
  store(indices, m.indices.data(), m.indices.size() * sizeof(uint32_t));
  store(face_rest, g.face_rest.data(), g.face_rest.size() * sizeof(float));
  store(face_weights, nullptr, 2 * F * sizeof(float));
  store(group_offsets, g.group_offsets.data(), g.group_offsets.size() * sizeof(uint32_t));
  store(group_corners, g.group_corners.data(), g.group_corners.size() * sizeof(uint32_t));
  store(corner_weights, g.corner_weights.data(), g.corner_weights.size() * sizeof(float));
  store(vertex_weights, nullptr, V * sizeof(float));
  store(mesh_params, nullptr, sizeof(MeshParams), GL_DYNAMIC_STORAGE_BIT);
  // SPEC 3a's passes: two point-weight buffers (they ping-pong), t_f per face, temporal state.
  store(points_a, nullptr, 2 * V * sizeof(float));
  store(points_b, nullptr, 2 * V * sizeof(float));
  store(strain_faces, nullptr, 4 * F * sizeof(float));
  store(temporal, nullptr, 2 * V * sizeof(float));
  store(vertex_weights_v, nullptr, V * sizeof(float));
  for (Buffer b : {edge_groups, edge_reps, edge_offsets, edges, face_uv}) store(b, nullptr, 0);
  has_edges_ = has_face_uv_ = false;
  joint_capacity_ = morph_capacity_ = 0;
  glVertexArrayElementBuffer(vao_, buffers_[indices]);

  params_ = {};
  params_.vertex_count = uint32_t(V);
  params_.face_count = uint32_t(F);
  params_.morph_count = m.morph_count;
  params_.smoothing = uint32_t(topology.smoothing());
  params_.accumulation_width = uint32_t(std::min<size_t>(V, 4096));
  params_.inv_scale = 1.0f;
  params_.gain_stretch = params_.gain_compress = 1.0f;
  params_.weight_path = WR_PATH_COMPUTE;
  params_.power = 1.0f;
  uint32_t influences = 0;
  for (uint32_t i : m.influences) influences = std::max(influences, i);
  params_.influences = influences;
  params_dirty_ = true;

  // The geometry path's target: one RGBA32F texel per bin.
  glDeleteTextures(1, &accumulation_texture_);
  glDeleteFramebuffers(1, &accumulation_fbo_);
  glCreateTextures(GL_TEXTURE_2D, 1, &accumulation_texture_);
  const GLsizei width = GLsizei(params_.accumulation_width), height = GLsizei((V + width - 1) / width);
  glTextureStorage2D(accumulation_texture_, 1, GL_RGBA32F, width, height);
  glTextureParameteri(accumulation_texture_, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(accumulation_texture_, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glCreateFramebuffers(1, &accumulation_fbo_);
  glNamedFramebufferTexture(accumulation_fbo_, GL_COLOR_ATTACHMENT0, accumulation_texture_, 0);
  if (glCheckNamedFramebufferStatus(accumulation_fbo_, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return Status::failure(Result::gpu_error, "this GL cannot render to an RGBA32F target (the geometry path needs it)");
  return {};
}

Status GpuMesh::upload_strain(const StrainTopology& strain) {
  if (strain.measure() == Measure::area || strain.vertex_count() != params_.vertex_count)
    return Status::failure(Result::invalid_argument, "the strain topology was built for another mesh, or for the area measure");
  if (strain.measure() == Measure::directional) {
    std::vector<float> packed(8 * params_.face_count, 0.0f);  // (a, b, c, d), (1/|T|, 1/|B|, 0, 0) per face
    for (size_t f = 0; f < params_.face_count; ++f)
      for (int k = 0; k < 6; ++k) packed[8 * f + size_t(k)] = strain.face_uv()[6 * f + size_t(k)];
    glDeleteBuffers(1, &buffers_[face_uv]);
    glCreateBuffers(1, &buffers_[face_uv]);
    glNamedBufferStorage(buffers_[face_uv], GLsizeiptr(std::max<size_t>(packed.size() * sizeof(float), 16)), packed.data(), 0);
    has_face_uv_ = true;
    return {};
  }
  std::vector<float> packed(2 * strain.edge_others().size());
  for (size_t k = 0; k < strain.edge_others().size(); ++k) {
    std::memcpy(&packed[2 * k], &strain.edge_others()[k], 4);  // the other group's id, as uint bits
    packed[2 * k + 1] = strain.edge_rest_lengths()[k];
  }
  auto store = [&](Buffer b, const void* data, size_t bytes) {
    glDeleteBuffers(1, &buffers_[b]);
    glCreateBuffers(1, &buffers_[b]);
    glNamedBufferStorage(buffers_[b], GLsizeiptr(std::max<size_t>(bytes, 16)), bytes ? data : nullptr, 0);
  };
  store(edge_groups, strain.edge_groups().data(), strain.edge_groups().size_bytes());
  store(edge_reps, strain.edge_representatives().data(), strain.edge_representatives().size_bytes());
  store(edge_offsets, strain.edge_offsets().data(), strain.edge_offsets().size_bytes());
  store(edges, packed.data(), packed.size() * sizeof(float));
  has_edges_ = true;
  return {};
}

void GpuMesh::set_pose(const io::SkinningPose& skinning, std::span<const float> morph) {
  const size_t J = skinning.joint_matrices.size();
  if (J > joint_capacity_ || !joint_capacity_) {
    joint_capacity_ = std::max<size_t>(J, 1);
    glDeleteBuffers(1, &buffers_[joint_matrices]);
    glCreateBuffers(1, &buffers_[joint_matrices]);
    glNamedBufferStorage(buffers_[joint_matrices], GLsizeiptr(joint_capacity_ * 64), nullptr, GL_DYNAMIC_STORAGE_BIT);
  }
  if (J) glNamedBufferSubData(buffers_[joint_matrices], 0, GLsizeiptr(J * 64), skinning.joint_matrices.data());
  const size_t T = params_.morph_count;
  if (!morph_capacity_) {
    morph_capacity_ = std::max<size_t>(T, 1);
    glDeleteBuffers(1, &buffers_[morph_weights]);
    glCreateBuffers(1, &buffers_[morph_weights]);
    glNamedBufferStorage(buffers_[morph_weights], GLsizeiptr(morph_capacity_ * 4), nullptr, GL_DYNAMIC_STORAGE_BIT);
  }
  morph_scratch_.assign(morph_capacity_, 0.0f);  // sized once: no allocation after the first frame
  for (size_t t = 0; t < T && t < morph.size(); ++t) morph_scratch_[t] = morph[t];
  glNamedBufferSubData(buffers_[morph_weights], 0, GLsizeiptr(morph_scratch_.size() * 4), morph_scratch_.data());
  params_.joint_count = uint32_t(J);
  params_.skinned = skinning.skinned ? 1u : 0u;
  params_.inv_scale = skinning.inv_scale;
  params_dirty_ = true;
}

}  // namespace wr::gl
