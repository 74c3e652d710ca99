// Internal: the per-frame layout of a Topology (what compute_weights streams through). Not installed:
// the library's own code, its tests and benchmarks read it; hosts see Topology's public accessors and
// the GPU data contract (wrinkles/gpu_data.h).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "wrinkles/topology.h"

namespace wr {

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
// The compact precision's decodings (the CPU's kernels and the GPU data give the same floats). A
// 16-bit inverse code is k << 12 | m: k = 0 means the face contributes nothing; otherwise the float
// 2^(E - 15 + k - 127) (1 + m / 4096), built from its bits, where E is the batch's biased exponent.
inline float compact_weight(uint16_t q) { return float(q) * (1.0f / 65535.0f); }
// A weight's code: w in [0, 1] to the nearest multiple of 1 / 65535, in double.
inline uint16_t compact_weight_code(float w) {
  const double x = w < 0.0f ? 0.0 : w > 1.0f ? 1.0 : double(w);
  return uint16_t(x * 65535.0 + 0.5);
}
inline float compact_inverse_value(uint16_t code, uint8_t batch_exponent) {
  const uint32_t k = code >> 12, m = code & 0xfffu;
  return k == 0 ? 0.0f : std::bit_cast<float>((uint32_t(batch_exponent) - 15u + k) << 23 | m << 11);
}

struct FrameLayout {
  struct Block {
    uint32_t face_begin, face_end;          // a contiguous range of faces
    uint32_t vertex_begin;                  // into local_vertex / local_vertex_group
    uint32_t vertex_count, owned_vertices;  // local vertex i < owned_groups is of local group i
    uint32_t group_count, owned_groups;
    uint32_t chunk_begin;  // into ell_offsets: ceil(group_count / 8) chunks
    uint32_t slot_begin;   // first partial-sum slot of this block's shared groups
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
  // A base is a local face, so 16 bits hold it; kNoWindow is 0xffff (a row based there, possible
  // only in a block of 65536 faces, takes the gather instruction: the same values).
  static constexpr uint32_t kWindow = 16, kNoWindow = 0xffff;
  std::vector<uint16_t> ell_window_base;
  std::vector<uint8_t> ell_window_offset;
  std::vector<uint8_t> windowed_block;
  // Also derived: a block is *narrow* when its vertices lie within 65536 consecutive ids (a mesh in
  // an exporter's or an optimiser's vertex order); block_vertex_base[b] is then its smallest vertex
  // and corner_offset holds corner_vertex - base as 16-bit offsets (same SoA layout; 0 in blocks that
  // are not narrow, whose base is kWideBlock).
  static constexpr uint32_t kWideBlock = ~0u;
  std::vector<uint32_t> block_vertex_base;
  std::vector<uint16_t> corner_offset;
  // Also derived: in a narrow block whose owned vertices (local vertices [0, owned_vertices)) all lie
  // within 65536 ids of block_vertex_base (narrow_finish[b] = 1), local_vertex_offset holds them as
  // 16-bit offsets from it, and a frame without bias writes its weights through them (2 bytes a
  // vertex instead of 4); 0 elsewhere.
  std::vector<uint8_t> narrow_finish;
  std::vector<uint16_t> local_vertex_offset;
  // Also derived: the compact precision's tables (WeightParams::precision, docs/definition.md,
  // "Compact precision"). ell_weight16[e] = round(ell_weight[e] * 65535), read as q * (1 / 65535.0f).
  // Per face, its inverse rest twice-area 1 / A rounded to 13 significant bits, as a 16-bit code
  // (compact_inverse_value): 4 bits of exponent below its batch's and 12 of mantissa. A block's
  // faces go in batches of 8 (batch k of block b is faces face_begin + 8k .. + 8, its index
  // compact_batch_begin[b] + k); compact_exponent[batch] is the float exponent (biased) of the batch's
  // largest inverse. A face whose inverse is 2^15 or more times below its batch's largest (a face
  // 2^15 times larger than a neighbour in the kernel's order) gets code 0: it contributes nothing.
  static constexpr uint32_t kCompactBatch = 8;
  std::vector<uint16_t> ell_weight16;
  std::vector<uint16_t> compact_inverse;
  std::vector<uint8_t> compact_exponent;
  std::vector<uint32_t> compact_batch_begin;
  std::vector<uint32_t> shared_slot_offsets;    // per shared group: [o[k], o[k+1]) into shared_slots
  std::vector<uint32_t> shared_slots;           // slot of each (shared group, block), in block order
  std::vector<uint32_t> shared_vertex_offsets;  // per shared group: [o[k], o[k+1]) into shared_vertices
  std::vector<uint32_t> shared_vertices;
  // The kernel's own face order (build_topology sorts faces along a space-filling curve when the mesh
  // has more than one block, so blocks are compact whatever the caller's order): internal face i is
  // the caller's face face_order[i]; empty = the caller's order. Per-face arrays above and the blocks'
  // face ranges are in internal order; outputs stay in the caller's.
  std::vector<uint32_t> face_order;
  uint32_t face_of(size_t internal) const {
    return face_order.empty() ? uint32_t(internal) : face_order[internal];
  }
  size_t slot_count = 0;
  // the largest block's faces and groups size the scratch; its local vertices bound load_topology's checks
  size_t max_block_faces = 0, max_block_vertices = 0, max_block_groups = 0;
};

}  // namespace wr
