// Preprocessing once per mesh for dynamic wrinkles (SPEC.md section 3): point ids, rest areas, rest
// corner angles, the point -> corners list, and the compact per-frame layout that compute_weights()
// streams through.
//
// Vocabulary: a *face* is a triangle (index triple); a *corner* is (face f, slot c), numbered 3f + c;
// a *point* is a welded rest position (see welding.h); a *group* is what the per-frame average runs
// over: the point for the `angle` and `uniform` modes, the vertex itself for `vertex-index` and `none`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace wr {

// How per-face weights become per-vertex weights (SPEC.md section 3).
enum class Smoothing : uint8_t {
  angle,         // default: average over the point's corners weighted by the rest corner angle
  uniform,       // average over the point's corners, every corner weighing 1
  none,          // faceted: no average. A vertex takes the weight of the first non-degenerate face
                 // (in index order) that uses it; face_weights is the real faceted output
  vertex_index,  // the talk's broken D3D10 VertexID way: angle-weighted average grouped by vertex
                 // index instead of point, so UV seams split (a diagnostic)
};
const char* to_string(Smoothing mode);

// Zero/default-constructed means the documented default (STYLE.md 7).
struct TopologyOptions {
  Smoothing smoothing = Smoothing::angle;  // the per-frame average; changing it means a rebuild
  float weld_epsilon = 0.0f;               // 0 = exact position welding; > 0 = tolerance (welding.h)
  uint32_t block_faces = 0;                // faces per work block, 0 = 16384. The per-frame result
                                           // is bit-identical for any thread count; it depends only
                                           // on this partition
};

enum class TopologyError : uint8_t {
  none,
  index_count_not_multiple_of_three,
  index_out_of_range,       // `where` = position in the index list
  too_many_vertices,        // vertex_count must fit in 32 bits (minus one)
  invalid_weld_epsilon,     // negative or non-finite
};
const char* to_string(TopologyError error);

struct TopologyStatus {
  TopologyError error = TopologyError::none;
  size_t where = 0;  // for index_out_of_range: the position in the index list
  explicit operator bool() const { return error == TopologyError::none; }
};

// The per-frame layout, built once. Faces are cut into blocks of consecutive faces; each block has
// its own small list of the vertices and groups it touches, so the kernel indexes them with 16-bit
// local ids and accumulates in a per-thread scratch array that stays in cache. A group all of whose
// corners and vertices lie in one block is *owned* by it and finished inside the block; the others
// (straddling blocks, or with vertices no face uses) are *shared*: each block writes its partial sum
// to a slot of its own, and a last pass adds a group's slots in block order. No two threads ever
// write the same memory and every sum runs in a fixed order, so any thread count gives the same bits.
struct FrameLayout {
  struct Block {
    uint32_t face_begin, face_end;                  // a contiguous range of faces
    uint32_t local_vertex_begin, local_vertex_end;  // into local_vertex / local_vertex_group
    uint32_t local_group_begin, local_group_end;    // into local_group_slot
  };
  static constexpr uint32_t kOwned = 0xffffffffu;

  std::vector<Block> blocks;
  std::vector<uint16_t> corner_local;        // 3 per face: local vertex id within its block
  std::vector<float> rest_twice_area;        // per face: |cross(e1, e2)| at rest, 0 = degenerate
  std::vector<float> corner_weight;          // 3 per face: theta / (sum of theta over the group)
  std::vector<uint32_t> local_vertex;        // global vertex of each local vertex
  std::vector<uint16_t> local_vertex_group;  // local group of each local vertex
  std::vector<uint32_t> local_group_slot;    // kOwned, or the partial-sum slot of a shared group
  std::vector<uint32_t> shared_slot_offsets;    // per shared group: slots [o[k], o[k+1])
  std::vector<uint32_t> shared_vertex_offsets;  // per shared group: vertices [o[k], o[k+1])
  std::vector<uint32_t> shared_vertices;
  size_t slot_count = 0;
  size_t max_block_groups = 0;  // the per-thread scratch size
};

class Topology {
 public:
  size_t vertex_count() const { return vertex_count_; }
  size_t face_count() const { return rest_area_.size(); }
  size_t point_count() const { return point_count_; }
  Smoothing smoothing() const { return smoothing_; }

  // point id of each vertex (vertex_count entries)
  std::span<const uint32_t> point_ids() const { return point_ids_; }
  // the index list as given (3 * face_count entries)
  std::span<const uint32_t> indices() const { return indices_; }
  // rest area A_f of each face. A face is degenerate when its area is non-finite or below
  // FLT_MIN (2^-126, zero included); its stored area is 0 and it never contributes
  std::span<const float> rest_areas() const { return rest_area_; }
  // rest corner angle theta at corner 3f + c, in radians (0 for corners of degenerate faces)
  std::span<const float> corner_angles() const { return corner_angle_; }
  // point -> corners (CSR): the corners of point p are point_corners()[offsets[p] .. offsets[p+1])
  std::span<const uint32_t> point_corner_offsets() const { return point_corner_offsets_; }
  std::span<const uint32_t> point_corners() const { return point_corners_; }
  // number of degenerate faces (see rest_areas)
  size_t degenerate_face_count() const { return degenerate_faces_; }
  // vertices that share their point with at least one other vertex (UV seams, splits)
  size_t seam_vertex_count() const { return seam_vertices_; }

  // the compact layout that the per-frame kernel streams through (see FrameLayout)
  const FrameLayout& layout() const { return layout_; }

  friend TopologyStatus build_topology(Topology&, std::span<const uint32_t>, const float*, size_t,
                                       size_t, const TopologyOptions&);

 private:
  FrameLayout layout_;
  size_t vertex_count_ = 0;
  size_t point_count_ = 0;
  size_t degenerate_faces_ = 0;
  size_t seam_vertices_ = 0;
  Smoothing smoothing_ = Smoothing::angle;
  std::vector<uint32_t> point_ids_;
  std::vector<uint32_t> indices_;
  std::vector<float> rest_area_;
  std::vector<float> corner_angle_;
  std::vector<uint32_t> point_corner_offsets_;
  std::vector<uint32_t> point_corners_;
};

// Builds `out` from a triangle list and rest positions (vertex_count float3, `stride` bytes apart,
// 0 = packed). Untrusted input is checked here once: an index >= vertex_count or an index count that
// is not a multiple of 3 is an error (out is left empty), never undefined behaviour. After a
// successful build the per-frame path trusts the indices. Allocates; call once per mesh.
TopologyStatus build_topology(Topology& out, std::span<const uint32_t> indices,
                              const float* rest_positions, size_t vertex_count, size_t stride,
                              const TopologyOptions& options = {});

}  // namespace wr
