#include "wrinkles/gl/mesh.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <glm/packing.hpp>

#include "gl_errors.h"
#include "wrinkles/gpu_data.h"

namespace wr::gl {

namespace {

constexpr float kWhite[4] = {1, 1, 1, 1};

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
    o.uv[0] = m.uv[2 * v];
    o.uv[1] = m.uv[2 * v + 1];
    o.group = g.vertex_group[v];
    o.point = g.vertex_point[v];
    for (int k = 0; k < 4; ++k) {
      o.joints0[k] = m.joints[8 * v + k];
      o.joints1[k] = m.joints[8 * v + 4 + k];
      o.weights0[k] = m.joint_weights[8 * v + k];
      o.weights1[k] = m.joint_weights[8 * v + 4 + k];
    }
    o.influences = m.influences[v];
    const float* c = m.colors.size() == 4 * V ? &m.colors[4 * v] : kWhite;
    o.color_rg = glm::packHalf2x16({c[0], c[1]});
    o.color_ba = glm::packHalf2x16({c[2], c[3]});
    const float* t = m.color_uv.size() == 2 * V ? &m.color_uv[2 * v] : &m.uv[2 * v];
    o.color_uv[0] = t[0];
    o.color_uv[1] = t[1];
  }
  return vertex_in;
}

}  // namespace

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
  if (topology.vertex_count() != V || topology.face_count() != F)
    return Status::failure(Result::invalid_argument, "the topology was built for another mesh");
  GLint max_block = 0;
  glGetIntegerv(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &max_block);
  if (V * sizeof(VertexIn) > size_t(max_block) || size_t(m.morph_count) * V * 12 > size_t(max_block))
    return Status::failure(Result::too_large, "the mesh is too large for this GL's shader storage blocks (" +
                                                  std::to_string(max_block) + " bytes)");
  const detail::ErrorScope errors;
  if (!buffers_[0]) glCreateBuffers(buffer_count, buffers_);
  if (!vao_) glCreateVertexArrays(1, &vao_);

  GpuTopologyData g;  // the core's GPU data contract: the same arrays a Vulkan or D3D host uploads
  gpu_topology_data(topology, g);
  const std::vector<VertexIn> vertex_in = vertex_records(m, g);

  // At least 16 bytes (an empty binding is still a buffer); the data's own bytes are copied, so an
  // array of fewer than 16 (a two-face mesh's 16-bit corner weights: 12 bytes) is never read past.
  auto store = [&](Buffer b, const void* data, size_t bytes, GLbitfield flags = 0) {
    glDeleteBuffers(1, &buffers_[b]);
    glCreateBuffers(1, &buffers_[b]);
    const size_t size = std::max<size_t>(bytes, 16);
    std::vector<unsigned char> padded;
    if (data && bytes && bytes < size) {
      padded.assign(size, 0);
      std::memcpy(padded.data(), data, bytes);
      data = padded.data();
    }
    glNamedBufferStorage(buffers_[b], GLsizeiptr(size), bytes ? data : nullptr, flags);
  };
  store(vertices, vertex_in.data(), vertex_in.size() * sizeof(VertexIn));
  store(morph_deltas, m.morph_deltas.data(), m.morph_deltas.size() * sizeof(float));
  store(deformed, nullptr, V * sizeof(DeformedVertex));
  store(indices, m.indices.data(), m.indices.size() * sizeof(uint32_t));
  store(face_rest, g.face_rest.data(), g.face_rest.size() * sizeof(float));
  store(face_weights, nullptr, 2 * F * sizeof(float));
  store(group_offsets, g.group_offsets.data(), g.group_offsets.size() * sizeof(uint32_t));
  store(group_corners, g.group_corners.data(), g.group_corners.size() * sizeof(uint32_t));
  store(gather_corners, g.gather_corners.data(), g.gather_corners.size() * sizeof(uint32_t));
  store(corner_weights, g.corner_weights.data(), g.corner_weights.size() * sizeof(float));
  store(face_inverse, g.face_inverse.data(), g.face_inverse.size() * sizeof(float));
  store(corner_weights16, g.corner_weights16.data(), g.corner_weights16.size() * sizeof(uint32_t));
  store(vertex_weights, nullptr, V * sizeof(float));
  store(mesh_params, nullptr, sizeof(MeshParams), GL_DYNAMIC_STORAGE_BIT);
  // The beyond-the-talk passes: two point-weight buffers (they ping-pong), t_f per face, temporal state.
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
  params_.three = 3.0f;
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
  if (Status error = errors.check("uploading the mesh (" + std::to_string(V) + " vertices, " +
                                  std::to_string(F) + " faces)");
      !error)
    return error;
  if (glCheckNamedFramebufferStatus(accumulation_fbo_, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    return Status::failure(Result::gpu_error,
                           "this GL cannot render to an RGBA32F target (the geometry path needs it)");
  return {};
}

Status GpuMesh::upload_strain(const StrainTopology& strain) {
  if (strain.measure() == Measure::area || strain.vertex_count() != params_.vertex_count)
    return Status::failure(Result::invalid_argument,
                           "the strain topology was built for another mesh, or for the area measure");
  const detail::ErrorScope errors;
  GpuStrainData packed;  // the core's GPU data contract
  gpu_strain_data(strain, packed);
  if (strain.measure() == Measure::directional) {
    glDeleteBuffers(1, &buffers_[face_uv]);
    glCreateBuffers(1, &buffers_[face_uv]);
    glNamedBufferStorage(buffers_[face_uv],
                         GLsizeiptr(std::max<size_t>(packed.face_uv.size() * sizeof(float), 16)),
                         packed.face_uv.data(), 0);
    if (Status error = errors.check("uploading the directional measure's face data"); !error) return error;
    has_face_uv_ = true;
    return {};
  }
  auto store = [&](Buffer b, const void* data, size_t bytes) {
    glDeleteBuffers(1, &buffers_[b]);
    glCreateBuffers(1, &buffers_[b]);
    glNamedBufferStorage(buffers_[b], GLsizeiptr(std::max<size_t>(bytes, 16)), bytes ? data : nullptr, 0);
  };
  store(edge_groups, strain.edge_groups().data(), strain.edge_groups().size_bytes());
  store(edge_reps, strain.edge_representatives().data(), strain.edge_representatives().size_bytes());
  store(edge_offsets, strain.edge_offsets().data(), strain.edge_offsets().size_bytes());
  store(edges, packed.edges.data(), packed.edges.size() * sizeof(uint32_t));
  if (Status error = errors.check("uploading the edge measure's groups and edges"); !error) return error;
  has_edges_ = true;
  return {};
}

void GpuMesh::set_pose(const SkinPose& skinning, std::span<const float> morph) {
  const size_t J = skinning.joint_matrices.size();
  if (J > joint_capacity_ || !joint_capacity_) {
    joint_capacity_ = std::max<size_t>(J, 1);
    glDeleteBuffers(1, &buffers_[joint_matrices]);
    glCreateBuffers(1, &buffers_[joint_matrices]);
    glNamedBufferStorage(buffers_[joint_matrices], GLsizeiptr(joint_capacity_ * 64), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
  }
  if (J)
    glNamedBufferSubData(buffers_[joint_matrices], 0, GLsizeiptr(J * 64), skinning.joint_matrices.data());
  const size_t T = params_.morph_count;
  if (!morph_capacity_) {
    morph_capacity_ = std::max<size_t>(T, 1);
    glDeleteBuffers(1, &buffers_[morph_weights]);
    glCreateBuffers(1, &buffers_[morph_weights]);
    glNamedBufferStorage(buffers_[morph_weights], GLsizeiptr(morph_capacity_ * 4), nullptr,
                         GL_DYNAMIC_STORAGE_BIT);
  }
  morph_scratch_.assign(morph_capacity_, 0.0f);  // sized once: no allocation after the first frame
  for (size_t t = 0; t < T && t < morph.size(); ++t) morph_scratch_[t] = morph[t];
  glNamedBufferSubData(buffers_[morph_weights], 0, GLsizeiptr(morph_scratch_.size() * 4),
                       morph_scratch_.data());
  params_.joint_count = uint32_t(J);
  params_.skinned = skinning.skinned ? 1u : 0u;
  params_.inv_scale = skinning.inv_scale;
  for (size_t k = 0; k < 3; ++k) params_.rest_origin[k] = skinning.rest_origin[k];
  params_dirty_ = true;
}

}  // namespace wr::gl
