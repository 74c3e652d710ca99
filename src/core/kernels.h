// The per-block inner loops of compute_weights (weights.cpp), in a portable version and an AVX2
// version chosen at run time. Both do the same IEEE operations in the same order (no FMA; the core
// builds with -ffp-contract=off), so they give the same bits: tests check it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "frame_layout.h"

// The AVX2 kernels are built where the target is x86 and the compiler takes GCC's target attributes
// (GCC, Clang); everywhere else (aarch64, MSVC, ...) only the portable kernels are, and the *_avx2
// entry points forward to them. -DWRINKLES_NO_SIMD builds the portable kernels alone on x86 too.
#if !defined(WRINKLES_NO_SIMD) && (defined(__x86_64__) || defined(__i386__)) && \
    (defined(__GNUC__) || defined(__clang__))
#define WR_SIMD_AVX2 1
#else
#define WR_SIMD_AVX2 0
#endif

namespace wr::detail {

struct FaceInput {
  const char* positions;  // the caller's deformed float3 positions, `stride` bytes apart
  size_t stride;
  uint32_t last_vertex;     // vertex_count - 1: the one vertex a 16-byte load may not read
  const uint32_t* corner0;  // vertex of each face's corners (SoA)
  const uint32_t* corner1;
  const uint32_t* corner2;
  const float* rest_twice_area;  // its inverse is divided out here (the same float as the layout's
                                 // inv_rest_twice_area: 4 bytes a face less to stream)
  size_t face_count;
  // A narrow block (FrameLayout::block_vertex_base): the same corners as 16-bit offsets from
  // narrow_base (SoA like corner0..2: face_count first offsets, then second, then third); the AVX2
  // kernel then reads 6 bytes of ids a face instead of 12 (the scalar paths keep the 32-bit ids).
  // Null: not narrow.
  const uint16_t* narrow = nullptr;
  uint32_t narrow_base = 0;
  // Precision::compact: face i's 1 / A is compact_inverse_value(compact_inverse[i], compact_exponent[i / 8])
  // (FrameLayout), and s = max(1 - A' (1 / A), -1); rest_twice_area is then not read. Null: exact.
  const uint16_t* compact_inverse = nullptr;
  const uint8_t* compact_exponent = nullptr;
};

// s[i] = clamp((A - A') / A, -1, 1) for each face, or 0 where the face contributes nothing
// (contributes[i] = 0: degenerate at rest or a non-finite position). contributes may be null: only
// the exact pass of a frame with non-finite positions reads it, and storing it costs a stream.
struct FaceCounts {
  size_t skipped = 0;    // faces that contribute nothing
  size_t nonfinite = 0;  // of which: faces that met a non-finite position
};
FaceCounts face_weights_scalar(float* s, float* contributes, const FaceInput& in);
FaceCounts face_weights_avx2(float* s, float* contributes, const FaceInput& in);

struct GatherInput {
  const uint32_t* offsets;  // chunk_count + 1 entry offsets (relative to face/weight)
  const uint16_t* face;
  const float* weight;
  size_t chunk_count;
  // FrameLayout's windows (per row of 8 entries, indexed by entry / 8; per entry), or null: the
  // AVX2 sum then reads windowed rows with two loads and permutes (s must have kWindow - 1 floats
  // readable past the block's last face). The portable kernel and den ignore them (same values).
  const uint16_t* window_base = nullptr;
  const uint8_t* window_offset = nullptr;
  // Precision::compact: the weights as compact_weight(weight16[e]) (FrameLayout::ell_weight16);
  // weight is then not read. Null: exact.
  const uint16_t* weight16 = nullptr;
};

// sum[8c + l] = sum over k of weight[k][l] * s[face[k][l]] for chunk c; with den != nullptr also
// den[8c + l] = sum over k of weight * contributes[face]. 8 * chunk_count outputs.
void gather_scalar(float* sum, float* den, const float* s, const float* contributes, const GatherInput& in);
void gather_avx2(float* sum, float* den, const float* s, const float* contributes, const GatherInput& in);

// The directional measure's three sums over the same table in one pass: sum_u and sum_v as
// gather_*(sum, nullptr, s, ...) of su and sv, den as gather_*'s den of ok (the same operations in the
// same order, so the same bits). Windowed rows are read as gather_avx2 reads them.
void gather3_scalar(float* sum_u, float* sum_v, float* den, const float* su, const float* sv, const float* ok,
                    const GatherInput& in);
void gather3_avx2(float* sum_u, float* sum_v, float* den, const float* su, const float* sv, const float* ok,
                  const GatherInput& in);

// The end of docs/definition.md for local vertices 0..count-1, whose group sums are sum[0..count-1]:
// out[i] = finish_weight(sum[i], ...) with the bias of vertex local_vertex[i] (bias may be null).
void finish_scalar(float* out, const float* sum, size_t count, float gain_stretch, float gain_compress,
                   const char* bias, size_t bias_stride, const uint32_t* local_vertex);
void finish_avx2(float* out, const float* sum, size_t count, float gain_stretch, float gain_compress,
                 const char* bias, size_t bias_stride, const uint32_t* local_vertex);

// The directional measure's face pass (strain.cpp) for one block: per face, from its rest UV tangent
// coefficients (uv[k][i], k = 0..5: a, b, c, d, 1 / |T|, 1 / |B|, so T' = a e1 + b e2 and B' = c e1 +
// d e2) and its corners' deformed positions (FaceInput's positions, corners and narrow offsets; its
// rest area is not read): su = clamp(1 - |T'| / |T|, -1, 1), sv likewise and ok = 1, or 0, 0, 0
// where the face contributes nothing (uv[4] not > 0, or |T'|^2 or |B'|^2 not finite). Counts the
// faces that contribute nothing, and says whether some face met a value that is not finite (a
// non-finite position, or an overflow: the caller then counts the positions).
struct DirectionalCounts {
  size_t skipped = 0;
  bool nonfinite = false;
};
DirectionalCounts directional_faces_scalar(float* su, float* sv, float* ok, const FaceInput& in,
                                           const float* const* uv);
DirectionalCounts directional_faces_avx2(float* su, float* sv, float* ok, const FaceInput& in,
                                         const float* const* uv);

// The edge measure (strain.cpp), 8 welded groups to a chunk: mean[8c + l] = the plain mean, over
// the lane's entries k in order, of clamp((l_e - l'_e) / l_e, -1, 1) with l'_e = |p - q| between the
// deformed positions of the lane's representative (p = lane_rep[8c + l]) and the entry's (q =
// entry_rep[e]), leaving out entries whose l_e is not > 0 (padding has l_e = 0) or whose l'_e is not
// finite; 0 where nothing is left. Returns whether some l'_e was not finite (a non-finite position,
// or an overflow: the caller then counts the positions).
struct EdgeMeanInput {
  const char* positions;  // `stride` bytes apart
  size_t stride;
  uint32_t last_vertex;     // vertex_count - 1: the one vertex a 16-byte load may not read
  const uint32_t* offsets;  // chunk_count + 1 entry offsets
  const uint32_t* lane_rep;
  const uint32_t* entry_rep;
  const float* entry_length;
  size_t chunk_count;
};
bool edge_means_scalar(float* mean, const EdgeMeanInput& in);
bool edge_means_avx2(float* mean, const EdgeMeanInput& in);

// One smoothing iteration's face pass (strain.cpp): t[i] = (p(v0) + p(v1) + p(v2)) / 3 for the
// block's faces, summed in corner order, where p(v) = point[channels * v] (the caller offsets point
// to its channel). The corners are FaceInput's: 32-bit ids, or 16-bit offsets from narrow_base.
// The AVX2 kernel gathers with 32-bit indices: the caller keeps vertex_count * channels below 2^31.
struct CornerMeanInput {
  const float* point;
  size_t channels;
  const uint32_t* corner0;
  const uint32_t* corner1;
  const uint32_t* corner2;
  size_t face_count;
  const uint16_t* narrow = nullptr;  // FaceInput::narrow (SoA), or null
  uint32_t narrow_base = 0;
  // One channel in a narrow block: per corner k and row r of 8 faces (face_count / 8 rows), the
  // row's window: window_base[k * rows + r] = its smallest offset, or kNoWindow, and
  // window_offset[(k * rows + r) * 8 + j] = offset j minus it (< 16). A windowed row is read with two
  // 8-float loads and permutes instead of a gather (the same values). Null: no windows.
  const uint16_t* window_base = nullptr;
  const uint8_t* window_offset = nullptr;
};
void corner_means_scalar(float* t, const CornerMeanInput& in);
void corner_means_avx2(float* t, const CornerMeanInput& in);

// The shared groups of the passes in blocks (strain.cpp), 8 to a chunk like the ELL gather: for each
// of `arrays` (at most 3) values a slot, sum[a][8c + l] = the sum over k, in order, of weight[k][l] *
// values[stride * slot[k][l] + a]; padding has weight 0 and a real slot. The AVX2 kernel gathers
// with 32-bit indices: the caller keeps (the largest slot + 1) * stride below 2^31.
struct SlotGatherInput {
  const uint32_t* offsets;  // chunk_count + 1 entry offsets
  const uint32_t* slot;
  const float* weight;
  size_t chunk_count;
  const float* values;
  size_t stride;  // values a slot
  size_t arrays;  // the first `arrays` of them are summed, into sum[0 .. arrays)
};
void slot_sums_scalar(float* const* sum, const SlotGatherInput& in);
void slot_sums_avx2(float* const* sum, const SlotGatherInput& in);

// One row of 8-bit texels with 3 or 4 interleaved channels as floats c = code / 255, channel c of
// texel i into dst[c][i] for c < count (the composite's texel fetch; exact, like a code table).
void unpack_row8_avx2(const uint8_t* row, uint32_t channels, uint32_t count, uint32_t n, float* const* dst);

// The composite's influences over one row of W texels whose masks are 8-bit RGBA rows (region r in
// channel r % 4 of masks[r / 4], M of them): influence[k][x] = saturate(sum_r (code / 255) a[r K + k]),
// summed in region order, skipping zero weights and regions that are 0 over 8 texels: the bits of
// the portable row pass. A texel whose mask bytes are all 0 gets 0 (the sum of zeros) without
// arithmetic. Writes the columns where some influence is > 0 to cols[0..n), in order, and returns n.
// M <= kMaxInfluenceMasks, K <= kMaxInfluenceMaps; cols holds W + 8.
inline constexpr size_t kMaxInfluenceMasks = 4, kMaxInfluenceMaps = 8;
uint32_t row_influences_rgba8_avx2(float* const* influence, uint32_t* cols, const uint8_t* const* masks,
                                   size_t M, const float* a, size_t R, size_t K, uint32_t W);

// n computed codes (floats holding integers 0 - 255) as the R, G, B bytes of consecutive texels of an
// 8-bit row with 3 or 4 channels; a fourth channel keeps the byte already there.
void store_codes8_avx2(uint8_t* row, uint32_t channels, const float* r, const float* g, const float* b,
                       uint32_t n);

bool cpu_has_avx2();
// For tests: false forces the portable kernels (returns the previous setting).
bool use_simd_kernels(bool enable);
// Whether the AVX2 kernels run: the CPU has AVX2 and use_simd_kernels() did not turn them off.
bool simd_kernels_active();

}  // namespace wr::detail
