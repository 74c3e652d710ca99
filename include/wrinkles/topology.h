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
inline constexpr NamedValue<Smoothing> kSmoothingNames[] = {
    {Smoothing::angle, "angle"}, {Smoothing::uniform, "uniform"}, {Smoothing::none, "none"}, {Smoothing::vertex_index, "vertex-index"}};
constexpr std::span<const NamedValue<Smoothing>> name_table(Smoothing) { return kSmoothingNames; }

// Zero/default-constructed means the documented default.
struct TopologyOptions {
  Smoothing smoothing = Smoothing::angle;  // the per-frame average; changing it means a rebuild
  float weld_epsilon = 0.0f;               // 0 = exact position welding; > 0 = tolerance (welding.h)
  uint32_t block_faces = 0;                // faces per work block, 0 = 16384. The per-frame result
                                           // is bit-identical for any thread count; it depends only
                                           // on this partition
};

// The per-frame layout, built once (docs/architecture.md draws it). Faces are cut into blocks of
// consecutive faces; each block has its own small lists of the vertices and groups it touches, so the
// kernel works on 16-bit local ids in per-thread scratch that stays in L1/L2:
//   1. per face, s_f from the caller's deformed positions (SoA corner vertex ids: all first corners,
//      then all second, then all third), one 16-byte load per corner;
//   2. per local group, the weighted sum of its corners' s_f, read through an ELL table: groups in
//      chunks of 8 lanes, each chunk as wide as its largest valence, entry [k][lane] = (local face,
//      normalised weight), padding = (0, 0.0f). The sum runs over k in order;
//   3. finish: local groups [0, owned_groups) are *owned* (every corner and vertex of the group is in
//      this block) and their vertices, local vertices [0, owned_vertices), get their final weight here.
//      The other groups are *shared* (they straddle blocks, or have vertices no face uses): the block
//      writes their partial sums to slots slot_begin + (g - owned_groups), and a last pass adds each
//      shared group's slots in block order.
// No two threads ever write the same memory and every sum runs in a fixed order, so any thread count
// gives the same bits.
struct FrameLayout {
  struct Block {
    uint32_t face_begin, face_end;      // a contiguous range of faces
    uint32_t vertex_begin;              // into local_vertex / local_vertex_group
    uint32_t vertex_count, owned_vertices;  // local vertex i < owned_groups is of local group i
    uint32_t group_count, owned_groups;
    uint32_t chunk_begin;               // into ell_offsets: ceil(group_count / 8) chunks
    uint32_t slot_begin;                // first partial-sum slot of this block's shared groups
  };
  static constexpr uint32_t kLanes = 8;

  std::vector<Block> blocks;
  std::vector<uint32_t> corner_vertex;       // 3 per face, SoA per block: the caller's vertex ids
  std::vector<float> rest_twice_area;        // per face: |cross(e1, e2)| at rest, 0 = degenerate
  std::vector<float> inv_rest_twice_area;    // per face: 1 / rest_twice_area, 0 = degenerate
  std::vector<uint32_t> local_vertex;        // global vertex of each local vertex
  std::vector<uint16_t> local_vertex_group;  // local group of each local vertex
  std::vector<uint32_t> ell_offsets;         // per chunk (+1): first entry; width = size / 8
  std::vector<uint16_t> ell_face;            // local face of each entry
  std::vector<float> ell_weight;             // theta / (sum of theta over the group), 0 = padding
                                             // (a padding entry's face is a real face of its row)
  // Derived by build_topology and load_topology (detail::derive_fast_paths), not cooked: for each ELL row (8
  // entries) whose faces all lie in a window of kWindow consecutive local faces, the window's first
  // face, else kNoWindow; each entry's face minus that base. A windowed row is read with two 8-float
  // loads and two permutes instead of a gather instruction (the same values, so the same bits).
  // windowed_block[b] = 1 when most rows of block b are windowed (the kernel then takes that path).
  static constexpr uint32_t kWindow = 16, kNoWindow = ~0u;
  std::vector<uint32_t> ell_window_base;
  std::vector<uint8_t> ell_window_offset;
  std::vector<uint8_t> windowed_block;
  // Also derived: a block is *narrow* when its vertices lie within 65536 consecutive ids (a mesh in
  // an exporter's or an optimiser's vertex order); block_vertex_base[b] is then its smallest vertex
  // and corner_offset holds corner_vertex - base as 16-bit offsets (same SoA layout; 0 in blocks that
  // are not narrow, whose base is kWideBlock).
  static constexpr uint32_t kWideBlock = ~0u;
  std::vector<uint32_t> block_vertex_base;
  std::vector<uint16_t> corner_offset;
  std::vector<uint32_t> shared_slot_offsets;    // per shared group: [o[k], o[k+1]) into shared_slots
  std::vector<uint32_t> shared_slots;           // slot of each (shared group, block), in block order
  std::vector<uint32_t> shared_vertex_offsets;  // per shared group: [o[k], o[k+1]) into shared_vertices
  std::vector<uint32_t> shared_vertices;
  // The kernel's own face order (build_topology sorts faces along a space-filling curve when the mesh
  // has more than one block, so blocks are compact whatever the caller's order): internal face i is
  // the caller's face face_order[i]; empty = the caller's order. Per-face arrays above and the blocks'
  // face ranges are in internal order; outputs stay in the caller's.
  std::vector<uint32_t> face_order;
  uint32_t face_of(size_t internal) const { return face_order.empty() ? uint32_t(internal) : face_order[internal]; }
  size_t slot_count = 0;
  // the largest block's faces and groups size the scratch; its local vertices bound load_topology's checks
  size_t max_block_faces = 0, max_block_vertices = 0, max_block_groups = 0;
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

  // the compact layout that the per-frame kernel streams through (see FrameLayout)
  const FrameLayout& layout() const { return layout_; }

  friend Status build_topology(Topology&, std::span<const uint32_t>, const float*, size_t, size_t, const TopologyOptions&);
  friend std::vector<unsigned char> save_topology(const Topology&);
  friend Status load_topology(Topology&, std::span<const unsigned char>);
  friend class CookedTopologyReader;

 private:
  // The stages of build_topology (topology.cpp): points, rest areas and angles; groups and weights.
  void build_rest_geometry(const float* rest_positions, size_t stride, float weld_epsilon);
  void build_point_corners();
  void build_corner_weights();
  void build_layout(const float* rest_positions, size_t stride, uint32_t block_faces);

  FrameLayout layout_;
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

// The sliver rule (docs/conventions.md, "Face weight"): a rest triangle is ill-conditioned when its height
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
Status build_topology(Topology& out, std::span<const uint32_t> indices,
                              const float* rest_positions, size_t vertex_count, size_t stride,
                              const TopologyOptions& options = {});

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
