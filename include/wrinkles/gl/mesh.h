// A deformable mesh on the GPU: the data uploaded once (rest pose, attributes, skin, morph targets,
// the dynamic-wrinkle topology) and the per-frame pose. Plain arrays in and out: the host fills
// MeshData from its own mesh format.
#pragma once

// GL object names are plain unsigned ints (GLuint): no GL header here, the host keeps its loader.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "wrinkles/gl/camera.h"  // Mat4
#include "wrinkles/gl/gpu_types.h"
#include "wrinkles/strain.h"
#include "wrinkles/topology.h"

namespace wr::gl {

// Every attribute of a mesh, per vertex in the vertex order of its Topology (so vertex numbers match
// the CPU core's). Every array is filled except color_uv and colors (a mesh without UVs has zeros;
// tangents of w = 0 take any perpendicular in the shader).
struct MeshData {
  std::vector<float> rest;       // 3 per vertex
  std::vector<float> normals;    // 3 per vertex
  std::vector<float> tangents;   // 4 per vertex
  std::vector<float> uv;         // 2 per vertex: the UV set the normal map, wrinkle maps and masks read
  std::vector<float> color_uv;   // 2 per vertex: the set the base colour texture reads, or empty (= uv)
  std::vector<float> colors;     // 4 per vertex (linear RGBA, multiplies the base colour), or empty (white)
  std::vector<float> bias;       // 1 per vertex
  std::vector<uint32_t> joints;  // 8 per vertex (unused slots 0)
  std::vector<float> joint_weights;  // 8 per vertex (unused slots 0)
  std::vector<uint32_t> influences;  // per vertex: 0 (its primitive has no skin weights), 4 or 8
  uint32_t morph_count = 0;
  std::vector<float> morph_deltas;  // morph_count x vertex_count x 3, target-major
  std::vector<uint32_t> indices;    // 3 per face
  size_t vertex_count() const { return rest.size() / 3; }
};

// One frame's skinning: the joint matrices (relative to a nearby origin, so positions stay small)
// and the uniform scale to divide deformed lengths by (1 = none); `skinned` false leaves the rest
// pose plus morphs. rest_origin is subtracted from the rest positions first (in double, as the
// joint matrices expect: io::skinning_pose's anchor; 0 = none). The span must stay valid during set_pose.
struct SkinPose {
  bool skinned = false;
  std::span<const Mat4> joint_matrices;
  float inv_scale = 1.0f;
  float rest_origin[3] = {0, 0, 0};
};

class Renderer;

class GpuMesh {
 public:
  GpuMesh() = default;
  ~GpuMesh();
  GpuMesh(const GpuMesh&) = delete;
  GpuMesh& operator=(const GpuMesh&) = delete;

  // Uploads the mesh and its topology (built from data.rest and data.indices with the smoothing mode
  // wanted; changing the mode means a new topology and a new upload). Returns ok or a code and the reason
  // (e.g. a buffer over the GL's limit).
  Status upload(const MeshData& data, const Topology& topology);
  // The edge and directional measures on the compute path: the welded edges, or the faces' UV
  // coefficients, of `strain` (built with Measure::edge or Measure::directional from this mesh's
  // topology). Without them the compute path cannot run that measure (Renderer::supports says so).
  Status upload_strain(const StrainTopology& strain);
  bool has_edges() const { return has_edges_; }
  bool has_face_uv() const { return has_face_uv_; }
  // The next update_weights with temporal smoothing takes its input as it is (a new shot, a jump);
  // so does the first after an update without it.
  void reset_temporal() { params_.temporal_started = 0, params_dirty_ = true; }
  // The pose of this frame: joint matrices and root scale, and morph weights (one per target).
  void set_pose(const SkinPose& skinning, std::span<const float> morph_weights);

  size_t vertex_count() const { return params_.vertex_count; }
  size_t face_count() const { return params_.face_count; }
  Smoothing smoothing() const { return Smoothing(params_.smoothing); }

  // The GL buffers a host may bind in its own shaders, without a read-back (names valid until the
  // next upload or the GpuMesh's end; 0 before the first upload). Layouts are std430:
  //   vertex_weights_buffer():   a float per vertex, the finished weight s_v (s_u for the directional
  //                              measure), written by update_weights on the compute path and by
  //                              read_vertex_weights on the others;
  //   vertex_weights_v_buffer(): a float per vertex, the directional measure's s_v (compute path);
  //   deformed_buffer():         a DeformedVertex per vertex (gpu_types.h: position, normal, tangent
  //                              after morphs and skinning), written by update_weights.
  // After update_weights returns, the writes are visible to the host's commands that follow
  // (the library issues glMemoryBarrier(GL_ALL_BARRIER_BITS) after its dispatches).
  unsigned vertex_weights_buffer() const { return buffers_[vertex_weights]; }
  unsigned vertex_weights_v_buffer() const { return buffers_[vertex_weights_v]; }
  unsigned deformed_buffer() const { return buffers_[deformed]; }

 private:
  friend class Renderer;
  enum Buffer {
    vertices,
    morph_deltas,
    joint_matrices,
    morph_weights,
    deformed,
    indices,
    face_rest,
    face_weights,
    group_offsets,
    group_corners,
    gather_corners,
    corner_weights,
    face_inverse,
    corner_weights16,
    vertex_weights,
    mesh_params,
    points_a,
    points_b,
    strain_faces,
    temporal,
    edge_groups,
    edge_reps,
    edge_offsets,
    edges,
    face_uv,
    vertex_weights_v,
    buffer_count
  };
  unsigned buffers_[buffer_count] = {};
  unsigned vao_ = 0;
  MeshParams params_{};
  size_t joint_capacity_ = 0, morph_capacity_ = 0;
  std::vector<float> morph_scratch_;  // the morph weights as uploaded
  // the geometry path's accumulation target and the texture path's raster and blur targets
  unsigned accumulation_texture_ = 0, accumulation_fbo_ = 0;
  unsigned raster_texture_ = 0, raster_fbo_ = 0, smoothed_texture_ = 0, smoothed_fbo_ = 0;
  uint32_t smoothed_size_ = 0;
  bool params_dirty_ = true;
  bool has_edges_ = false, has_face_uv_ = false;
};

}  // namespace wr::gl
