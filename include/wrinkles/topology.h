// Preprocessing once per mesh for dynamic wrinkles: point ids, rest areas, rest
// corner angles, the point -> corners list, and the compact per-frame layout that compute_weights()
// streams through.
//
// Vocabulary: a *face* is a triangle (index triple); a *corner* is (face f, slot c), numbered 3f + c;
// a *point* is a welded rest position (see welding.h); a *group* is what the per-frame average runs
// over: the point for the `angle` and `uniform` modes, the vertex itself for `vertex-index` and `none`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "wrinkles/names.h"
#include "wrinkles/status.h"

namespace wr {

// How per-face weights become per-vertex weights.
enum class Smoothing : uint8_t {
  angle,         // default: average over the point's corners weighted by the rest corner angle
  uniform,       // average over the point's corners, every corner weighing 1
  none,          // faceted: no average. A vertex takes the weight of the first non-degenerate face
                 // (in index order) that uses it; face_weights is the real faceted output
  vertex_index,  // the talk's broken D3D10 VertexID way: angle-weighted average grouped by vertex
                 // index instead of point, so UV seams split (a diagnostic)
};
// Every value, in order, and its name: the one table the command line, the rig file and the viewer
// read (names.h).
inline constexpr NamedValue<Smoothing> kSmoothingNames[] = {{Smoothing::angle, "angle"},
                                                            {Smoothing::uniform, "uniform"},
                                                            {Smoothing::none, "none"},
                                                            {Smoothing::vertex_index, "vertex-index"}};
constexpr std::span<const NamedValue<Smoothing>> name_table(Smoothing) { return kSmoothingNames; }

// Zero/default-constructed means the documented default.
struct TopologyOptions {
  Smoothing smoothing = Smoothing::angle;  // the per-frame average; changing it means a rebuild
  float weld_epsilon = 0.0f;               // 0 = exact position welding; > 0 = tolerance (welding.h)
  uint32_t block_faces = 0;                // faces per work block, 0 = 16384. The per-frame result
                                           // is bit-identical for any thread count; it depends only
                                           // on this partition
};

// The per-frame layout the kernel streams through: private to the library (src/core/frame_layout.h,
// drawn in docs/architecture.md). What a GPU host needs of it comes from gpu_topology_data
// (wrinkles/gpu_data.h).
struct FrameLayout;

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
  // FLT_MIN (2^-126, zero included), ill-conditioned when ill_conditioned_face() says so; either way
  // its stored area is 0 and it never contributes
  std::span<const float> rest_areas() const { return rest_area_; }
  // rest corner angle theta at corner 3f + c, in radians (0 for corners of degenerate faces)
  std::span<const float> corner_angles() const { return corner_angle_; }
  // point -> corners (CSR): the corners of point p are point_corners()[offsets[p] .. offsets[p+1])
  std::span<const uint32_t> point_corner_offsets() const { return point_corner_offsets_; }
  std::span<const uint32_t> point_corners() const { return point_corners_; }
  // the group of each vertex (vertex_count entries): its point id for `angle` and `uniform`, the vertex
  // itself for `none` and `vertex-index` (what the per-frame average runs over; GPU paths use it)
  std::span<const uint32_t> vertex_groups() const { return vertex_group_; }
  // the corner weight of corner 3f + c, normalised over its group: theta / (sum of theta over the
  // group) for `angle` and `vertex-index`, 1 / (corner count) for `uniform`, 1 for the corner that
  // carries a vertex alone in `none` (else 0); 0 for corners of degenerate faces
  std::span<const float> corner_weights() const { return corner_weight_; }
  // number of degenerate faces (see rest_areas)
  size_t degenerate_face_count() const { return degenerate_faces_; }
  // number of ill-conditioned faces (see ill_conditioned_face): stored area 0, they never contribute
  size_t ill_conditioned_face_count() const { return ill_conditioned_faces_; }
  // vertices that share their point with at least one other vertex (UV seams, splits)
  size_t seam_vertex_count() const { return seam_vertices_; }

  Topology();
  ~Topology();
  Topology(const Topology& other);
  Topology(Topology&& other) noexcept;
  Topology& operator=(const Topology& other);
  Topology& operator=(Topology&& other) noexcept;

  // the compact layout that the per-frame kernel streams through (opaque outside the library)
  const FrameLayout& layout() const;

  friend Status build_topology(Topology&, std::span<const uint32_t>, const float*, size_t, size_t,
                               const TopologyOptions&);
  friend std::vector<unsigned char> save_topology(const Topology&);
  friend Status load_topology(Topology&, std::span<const unsigned char>);
  friend class CookedTopologyReader;

 private:
  // The stages of build_topology (topology.cpp): points, rest areas and angles; groups and weights.
  void build_rest_geometry(const float* rest_positions, size_t stride, float weld_epsilon);
  void build_point_corners();
  void build_corner_weights();
  void build_layout(const float* rest_positions, size_t stride, uint32_t block_faces);

  FrameLayout& mutable_layout();

  std::unique_ptr<FrameLayout>
      layout_;  // never null except in a moved-from Topology (layout() is then empty)
  size_t vertex_count_ = 0;
  size_t point_count_ = 0;
  size_t degenerate_faces_ = 0;
  size_t ill_conditioned_faces_ = 0;
  size_t seam_vertices_ = 0;
  Smoothing smoothing_ = Smoothing::angle;
  std::vector<uint32_t> point_ids_;
  std::vector<uint32_t> indices_;
  std::vector<float> rest_area_;
  std::vector<float> corner_angle_;
  std::vector<uint32_t> point_corner_offsets_;
  std::vector<uint32_t> point_corners_;
  std::vector<uint32_t> vertex_group_;
  std::vector<float> corner_weight_;
};

// The sliver rule (docs/definition.md, "Face weight"): a rest triangle is ill-conditioned when its height
// h = 2A / (its longest edge) is below 2^-16 x (the largest absolute coordinate of its corners), both
// computed in double from the float positions. Float positions carry rounding of about 2^-24 of their
// magnitude, so such a face's area is mostly rounding noise (a rigid robot's slivers flicker between
// -0.5 and +0.2). Faces of zero or non-finite area are degenerate, not ill-conditioned (false).
bool ill_conditioned_face(const float* a, const float* b, const float* c);

// Builds `out` from a triangle list and rest positions (vertex_count float3, `stride` bytes apart,
// 0 = packed, else a multiple of 4). Untrusted input is checked here once, never undefined behaviour:
// an index >= vertex_count, an index count that is not a multiple of 3 or a negative or non-finite
// weld epsilon is Result::invalid_argument, 2^32 - 1 or more vertices or faces Result::too_large,
// and `out` is then left empty; the message names the index position or the value. After a
// successful build the per-frame path trusts the indices. Allocates; call once per mesh.
Status build_topology(Topology& out, std::span<const uint32_t> indices, const float* rest_positions,
                      size_t vertex_count, size_t stride, const TopologyOptions& options = {});

// The corners of each group (vertex_groups()) as a CSR list, every corner, ascending: the corners of
// group g are corners[offsets[g] .. offsets[g + 1]); offsets has vertex_count + 1 entries (group ids
// are below vertex_count in every mode). What the GPU's gather reads.
void group_corners(const Topology& topology, std::vector<uint32_t>& offsets, std::vector<uint32_t>& corners);

// Cooked topology: build once offline, save, and load at run time without the rest positions. The
// bytes are versioned (kCookedTopologyVersion is written; version 1 is still read) and little-endian,
// laid out as docs/architecture.md ("Cooked topology") describes: version 2 holds the rest geometry
// (point ids, indices, rest areas and angles, the kernel's face order; about 40 bytes a face) and
// ends with a CRC-32C of every byte before it, and load_topology rebuilds the frame layout from it
// with build_topology's own code. load_topology checks everything before `out` is touched, never
// undefined behaviour: bytes without the signature are Result::unknown_format, another version
// Result::unsupported, bytes that end inside a field Result::data_too_short, a checksum that does
// not match (any change of one byte, or of a burst of up to 32 bits) or an inconsistent size, range
// or count Result::invalid_data, each with a message naming the field or the failed check; `out` is
// then left unchanged. A loaded topology gives the same weights, bit for bit, as the one that was
// saved. Both allocate.
inline constexpr uint32_t kCookedTopologyVersion = 2;
std::vector<unsigned char> save_topology(const Topology& topology);
Status load_topology(Topology& out, std::span<const unsigned char> bytes);

}  // namespace wr
