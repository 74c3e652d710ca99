#include "kernels.h"

#if WR_SIMD_AVX2
#include <immintrin.h>
#endif

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "area.h"
#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace wr::detail {
namespace {

// One face, portable. The same expression order as the AVX2 lanes below.
inline float one_face(const FaceInput& in, size_t i, float& ok, bool& nonfinite) {
  const float* pa = reinterpret_cast<const float*>(in.positions + size_t(in.corner0[i]) * in.stride);
  const float* pb = reinterpret_cast<const float*>(in.positions + size_t(in.corner1[i]) * in.stride);
  const float* pc = reinterpret_cast<const float*>(in.positions + size_t(in.corner2[i]) * in.stride);
  const float len2 = twice_area_squared(pa, pb, pc);
  float len = std::sqrt(len2);
  if (in.compact_inverse) {
    // Precision::compact: 1 / A decoded (an exact product), s = max(1 - A' (1 / A), -1).
    const float inv_rest =
        compact_inverse_value(in.compact_inverse[i], in.compact_exponent[i / FrameLayout::kCompactBatch]);
    bool contributes = inv_rest != 0.0f;
    if (!in_fast_range(len2)) [[unlikely]] {
      if (!twice_area_slow(pa, pb, pc, len)) contributes = false, nonfinite = true;
    }
    ok = contributes ? 1.0f : 0.0f;
    return contributes ? std::max(1.0f - len * inv_rest, -1.0f) : 0.0f;
  }
  const float rest = in.rest_twice_area[i];
  bool contributes = rest != 0.0f;
  if (!in_fast_range(len2)) [[unlikely]] {
    if (!twice_area_slow(pa, pb, pc, len)) contributes = false, nonfinite = true;
  }
  // (A - A') / A as (A - A') * (1 / A): a multiply, and still exactly 0 when A' == A. 1 / A is
  // divided here rather than read: the same float as the layout's inv_rest_twice_area, which
  // build_topology and load_topology compute as 1.0f / rest.
  const float inv_rest = contributes ? 1.0f / rest : 0.0f;
  const float s = std::max((rest - len) * inv_rest, -1.0f);
  ok = contributes ? 1.0f : 0.0f;
  return contributes ? s : 0.0f;
}

// The same, counted, and stored in contributes[i] when the caller asked for it.
inline float one_face(const FaceInput& in, size_t i, float* contributes, bool& nonfinite,
                      FaceCounts& counts) {
  float ok = 0.0f;
  const float s = one_face(in, i, ok, nonfinite);
  if (contributes) contributes[i] = ok;
  counts.nonfinite += nonfinite;
  counts.skipped += ok == 0.0f;
  return s;
}

}  // namespace

FaceCounts face_weights_scalar(float* s, float* contributes, const FaceInput& in) {
  FaceCounts counts;
  for (size_t i = 0; i < in.face_count; ++i) {
    bool nonfinite = false;
    s[i] = one_face(in, i, contributes, nonfinite, counts);
  }
  return counts;
}

void gather_scalar(float* sum, float* den, const float* s, const float* contributes, const GatherInput& in) {
  for (size_t c = 0; c < in.chunk_count; ++c) {
    float acc[8] = {}, wsum[8] = {};
    for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8)
      for (int l = 0; l < 8; ++l) {
        const float w = in.weight16 ? compact_weight(in.weight16[e + l]) : in.weight[e + l];
        acc[l] += w * s[in.face[e + l]];
        if (den) wsum[l] += w * contributes[in.face[e + l]];
      }
    for (int l = 0; l < 8; ++l) {
      sum[8 * c + l] = acc[l];
      if (den) den[8 * c + l] = wsum[l];
    }
  }
}

namespace {
// One face of the directional pass, portable: directional_faces_avx2's lane order of operations.
inline void directional_face(float* su, float* sv, float* ok, const FaceInput& in, const float* const* uv,
                             size_t i, DirectionalCounts& counts) {
  const float* p0 = reinterpret_cast<const float*>(in.positions + size_t(in.corner0[i]) * in.stride);
  const float* p1 = reinterpret_cast<const float*>(in.positions + size_t(in.corner1[i]) * in.stride);
  const float* p2 = reinterpret_cast<const float*>(in.positions + size_t(in.corner2[i]) * in.stride);
  float T2 = 0, B2 = 0;
  for (int c = 0; c < 3; ++c) {
    const float e1 = p1[c] - p0[c], e2 = p2[c] - p0[c];
    const float tc = uv[0][i] * e1 + uv[1][i] * e2, bc = uv[2][i] * e1 + uv[3][i] * e2;
    T2 += tc * tc;
    B2 += bc * bc;
  }
  const bool finite = std::isfinite(T2) && std::isfinite(B2);
  counts.nonfinite |= !finite;
  su[i] = sv[i] = ok[i] = 0.0f;
  if (!(uv[4][i] > 0.0f) || !finite) {
    ++counts.skipped;
    return;
  }
  // (|T| - |T'|) / |T| = 1 - |T'| / |T|
  su[i] = std::min(std::max(1.0f - std::sqrt(T2) * uv[4][i], -1.0f), 1.0f);
  sv[i] = std::min(std::max(1.0f - std::sqrt(B2) * uv[5][i], -1.0f), 1.0f);
  ok[i] = 1.0f;
}
}  // namespace

DirectionalCounts directional_faces_scalar(float* su, float* sv, float* ok, const FaceInput& in,
                                           const float* const* uv) {
  DirectionalCounts counts;
  for (size_t i = 0; i < in.face_count; ++i) directional_face(su, sv, ok, in, uv, i, counts);
  return counts;
}

namespace {
// One entry of the edge measure's means, portable: edge_means_avx2's lane order of operations.
// Adds to sum and n where the entry counts; false where l' is not finite.
inline bool edge_entry(const EdgeMeanInput& in, uint32_t p_id, size_t e, float& sum, float& n) {
  const float* p = reinterpret_cast<const float*>(in.positions + size_t(p_id) * in.stride);
  const float* q = reinterpret_cast<const float*>(in.positions + size_t(in.entry_rep[e]) * in.stride);
  const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
  const float now = std::sqrt(dx * dx + dy * dy + dz * dz);
  const float l = in.entry_length[e];
  const bool finite = std::isfinite(now);
  if (l > 0.0f && finite) {
    sum += std::min(std::max((l - now) / l, -1.0f), 1.0f);
    n += 1.0f;
  }
  return finite;
}
}  // namespace

bool edge_means_scalar(float* mean, const EdgeMeanInput& in) {
  bool all_finite = true;
  for (size_t c = 0; c < in.chunk_count; ++c) {
    float sum[8] = {}, n[8] = {};
    for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8)
      for (size_t l = 0; l < 8; ++l)
        all_finite &= edge_entry(in, in.lane_rep[8 * c + l], e + l, sum[l], n[l]);
    for (int l = 0; l < 8; ++l) mean[8 * c + l] = n[l] > 0.0f ? sum[l] / n[l] : 0.0f;
  }
  return !all_finite;
}

void corner_means_scalar(float* t, const CornerMeanInput& in) {
  const size_t C = in.channels, n = in.face_count;
  for (size_t i = 0; i < n; ++i) {
    const size_t a = in.narrow ? size_t(in.narrow_base) + in.narrow[i] : in.corner0[i];
    const size_t b = in.narrow ? size_t(in.narrow_base) + in.narrow[n + i] : in.corner1[i];
    const size_t c = in.narrow ? size_t(in.narrow_base) + in.narrow[2 * n + i] : in.corner2[i];
    t[i] = (in.point[C * a] + in.point[C * b] + in.point[C * c]) / 3.0f;
  }
}

void slot_sums_scalar(float* const* sum, const SlotGatherInput& in) {
  for (size_t c = 0; c < in.chunk_count; ++c) {
    float acc[3][8] = {};
    for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8)
      for (int l = 0; l < 8; ++l)
        for (size_t a = 0; a < in.arrays; ++a)
          acc[a][l] += in.weight[e + l] * in.values[in.stride * in.slot[e + l] + a];
    for (size_t a = 0; a < in.arrays; ++a)
      for (int l = 0; l < 8; ++l) sum[a][8 * c + l] = acc[a][l];
  }
}

void gather3_scalar(float* sum_u, float* sum_v, float* den, const float* su, const float* sv, const float* ok,
                    const GatherInput& in) {
  for (size_t c = 0; c < in.chunk_count; ++c) {
    float u[8] = {}, v[8] = {}, d[8] = {};
    for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8)
      for (int l = 0; l < 8; ++l) {
        const float w = in.weight[e + l];
        const uint16_t f = in.face[e + l];
        u[l] += w * su[f];
        v[l] += w * sv[f];
        d[l] += w * ok[f];
      }
    for (int l = 0; l < 8; ++l) {
      sum_u[8 * c + l] = u[l];
      sum_v[8 * c + l] = v[l];
      den[8 * c + l] = d[l];
    }
  }
}

void finish_scalar(float* out, const float* sum, size_t count, float gain_stretch, float gain_compress,
                   const char* bias, size_t bias_stride, const uint32_t* local_vertex) {
  for (size_t i = 0; i < count; ++i) {
    const float b =
        bias ? *reinterpret_cast<const float*>(bias + size_t(local_vertex[i]) * bias_stride) : 0.0f;
    out[i] = finish_weight(sum[i], gain_stretch, gain_compress, b);
  }
}

#if WR_SIMD_AVX2

// The positions of 8 vertices as three vectors: one 16-byte load per vertex (x, y, z and 4 bytes of
// whatever follows, never used: the caller guarantees it is not the array's last vertex) and a 4 x 4
// transpose per 128-bit lane, in place of nine 8-lane gathers per 8 faces. kStride != 0 is the stride
// known at compile time (packed float3: the address is one lea, where a run-time stride costs an
// imul per vertex, 24 per 8 faces on the multiply port: measured 1.25x on the face pass).
template <size_t kStride, class Id>
__attribute__((target("avx2"))) inline void load_corners8(const char* positions, size_t stride, const Id* id,
                                                          __m256& x, __m256& y, __m256& z) {
  if constexpr (kStride != 0) stride = kStride;
  auto at = [&](int k) {
    return _mm_loadu_ps(reinterpret_cast<const float*>(positions + size_t(id[k]) * stride));
  };
  const __m256 r0 = _mm256_insertf128_ps(_mm256_castps128_ps256(at(0)), at(4), 1);
  const __m256 r1 = _mm256_insertf128_ps(_mm256_castps128_ps256(at(1)), at(5), 1);
  const __m256 r2 = _mm256_insertf128_ps(_mm256_castps128_ps256(at(2)), at(6), 1);
  const __m256 r3 = _mm256_insertf128_ps(_mm256_castps128_ps256(at(3)), at(7), 1);
  const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);  // x0 x1 y0 y1 | z0 z1 w w
  const __m256 t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
  x = _mm256_shuffle_ps(t0, t2, 0x44);
  y = _mm256_shuffle_ps(t0, t2, 0xee);
  z = _mm256_shuffle_ps(t1, t3, 0x44);
}

namespace {

// 8 ids as 32-bit lanes.
__attribute__((target("avx2"))) inline __m256i load_ids8(const uint32_t* id) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(id));
}
__attribute__((target("avx2"))) inline __m256i load_ids8(const uint16_t* id) {
  return _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(id)));
}

// A face pass's corner ids (Id = uint16_t: offsets from narrow_base) and where they point.
template <class Id>
struct FaceCorners {
  const Id* corner[3];
  const char* positions;  // the vertex that id 0 names
  __m256i last;           // the array's last vertex as an id (narrow, past 65535: -1, which no id equals)
};

template <class Id>
__attribute__((target("avx2"))) inline FaceCorners<Id> face_corners(const FaceInput& in) {
  constexpr bool kNarrow = sizeof(Id) == sizeof(uint16_t);
  const size_t n = in.face_count;
  FaceCorners<Id> f;
  for (size_t k = 0; k < 3; ++k) {
    const uint32_t* wide = k == 0 ? in.corner0 : k == 1 ? in.corner1 : in.corner2;
    f.corner[k] =
        kNarrow ? reinterpret_cast<const Id*>(in.narrow + k * n) : reinterpret_cast<const Id*>(wide);
  }
  const uint32_t base = kNarrow ? in.narrow_base : 0;
  f.positions = in.positions + size_t(base) * in.stride;
  const uint32_t last_id = in.last_vertex - base;
  f.last = _mm256_set1_epi32(kNarrow && last_id > 0xffff ? -1 : int(last_id));
  return f;
}

// Whether one of the 8 faces at i uses the array's last vertex: such a batch goes the scalar way (a
// 16-byte load would read 4 bytes past the caller's array).
template <class Id>
__attribute__((target("avx2"))) inline bool uses_last_vertex(const FaceCorners<Id>& f, size_t i) {
  const __m256i hit = _mm256_or_si256(_mm256_or_si256(_mm256_cmpeq_epi32(load_ids8(f.corner[0] + i), f.last),
                                                      _mm256_cmpeq_epi32(load_ids8(f.corner[1] + i), f.last)),
                                      _mm256_cmpeq_epi32(load_ids8(f.corner[2] + i), f.last));
  return !_mm256_testz_si256(hit, hit);
}

template <size_t kStride, class Id, bool kCompact>
__attribute__((target("avx2,popcnt"))) FaceCounts face_weights_avx2_stride(float* s, float* contributes,
                                                                           const FaceInput& in) {
  FaceCounts counts;
  const __m256 lo = _mm256_set1_ps(FLT_MIN), hi = _mm256_set1_ps(FLT_MAX), minus_one = _mm256_set1_ps(-1.0f),
               zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const FaceCorners<Id> f = face_corners<Id>(in);
  size_t i = 0;
  for (; i + 8 <= in.face_count; i += 8) {
    if (uses_last_vertex(f, i)) [[unlikely]] {
      for (size_t j = i; j < i + 8; ++j) {
        bool nonfinite = false;
        s[j] = one_face(in, j, contributes, nonfinite, counts);
      }
      continue;
    }
    __m256 ax, ay, az, bx, by, bz, qx, qy, qz;
    load_corners8<kStride>(f.positions, in.stride, f.corner[0] + i, ax, ay, az);
    load_corners8<kStride>(f.positions, in.stride, f.corner[1] + i, bx, by, bz);
    load_corners8<kStride>(f.positions, in.stride, f.corner[2] + i, qx, qy, qz);
    const __m256 e1x = _mm256_sub_ps(bx, ax), e1y = _mm256_sub_ps(by, ay), e1z = _mm256_sub_ps(bz, az);
    const __m256 e2x = _mm256_sub_ps(qx, ax), e2y = _mm256_sub_ps(qy, ay), e2z = _mm256_sub_ps(qz, az);
    const __m256 cx = _mm256_sub_ps(_mm256_mul_ps(e1y, e2z), _mm256_mul_ps(e1z, e2y));
    const __m256 cy = _mm256_sub_ps(_mm256_mul_ps(e1z, e2x), _mm256_mul_ps(e1x, e2z));
    const __m256 cz = _mm256_sub_ps(_mm256_mul_ps(e1x, e2y), _mm256_mul_ps(e1y, e2x));
    const __m256 len2 =
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(cx, cx), _mm256_mul_ps(cy, cy)), _mm256_mul_ps(cz, cz));
    const __m256 len = _mm256_sqrt_ps(len2);
    __m256 w, valid;
    if constexpr (kCompact) {
      // 1 / A from its code's bits (compact_inverse_value), s = max(1 - A' (1 / A), -1); a code
      // with k = 0 contributes nothing.
      const __m256i code =
          _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in.compact_inverse + i)));
      const __m256i k = _mm256_srli_epi32(code, 12);
      const __m256i exponent = _mm256_add_epi32(
          k, _mm256_set1_epi32(int(in.compact_exponent[i / FrameLayout::kCompactBatch]) - 15));
      const __m256 inv_rest = _mm256_castsi256_ps(
          _mm256_or_si256(_mm256_slli_epi32(exponent, 23),
                          _mm256_slli_epi32(_mm256_and_si256(code, _mm256_set1_epi32(0xfff)), 11)));
      w = _mm256_max_ps(_mm256_sub_ps(one, _mm256_mul_ps(len, inv_rest)), minus_one);
      valid = _mm256_castsi256_ps(
          _mm256_xor_si256(_mm256_cmpeq_epi32(k, _mm256_setzero_si256()), _mm256_set1_epi32(-1)));
    } else {
      const __m256 rest = _mm256_loadu_ps(in.rest_twice_area + i);
      // max(x, -1) with x first: where x == -1 both give -1; x is never NaN in lanes that are kept.
      // 1 / A divided here (as in one_face): a lane with A = 0 gets inf and is masked out below.
      const __m256 inv_rest = _mm256_div_ps(one, rest);
      w = _mm256_max_ps(_mm256_mul_ps(_mm256_sub_ps(rest, len), inv_rest), minus_one);
      valid = _mm256_cmp_ps(rest, zero, _CMP_NEQ_OQ);
    }
    w = _mm256_and_ps(w, valid);
    _mm256_storeu_ps(s + i, w);
    if (contributes) _mm256_storeu_ps(contributes + i, _mm256_and_ps(one, valid));
    const __m256 fast =
        _mm256_and_ps(_mm256_cmp_ps(len2, lo, _CMP_GE_OQ), _mm256_cmp_ps(len2, hi, _CMP_LE_OQ));
    if (_mm256_movemask_ps(fast) != 0xff) [[unlikely]] {
      for (size_t j = i; j < i + 8; ++j) {
        bool nonfinite = false;
        s[j] = one_face(in, j, contributes, nonfinite, counts);
      }
    } else {
      counts.skipped += size_t(8 - __builtin_popcount(unsigned(_mm256_movemask_ps(valid))));
    }
  }
  for (; i < in.face_count; ++i) {
    bool nonfinite = false;
    s[i] = one_face(in, i, contributes, nonfinite, counts);
  }
  return counts;
}

}  // namespace

namespace {
template <bool kCompact>
FaceCounts face_weights_avx2_precision(float* s, float* contributes, const FaceInput& in) {
  constexpr size_t kPacked = 3 * sizeof(float);
  if (in.narrow)
    return in.stride == kPacked ? face_weights_avx2_stride<kPacked, uint16_t, kCompact>(s, contributes, in)
                                : face_weights_avx2_stride<0, uint16_t, kCompact>(s, contributes, in);
  return in.stride == kPacked ? face_weights_avx2_stride<kPacked, uint32_t, kCompact>(s, contributes, in)
                              : face_weights_avx2_stride<0, uint32_t, kCompact>(s, contributes, in);
}
}  // namespace

FaceCounts face_weights_avx2(float* s, float* contributes, const FaceInput& in) {
  return in.compact_inverse ? face_weights_avx2_precision<true>(s, contributes, in)
                            : face_weights_avx2_precision<false>(s, contributes, in);
}

// A windowed row: lane l reads s[base + offset_l], offset < 16, from two 8-float loads: a permute of
// each and a blend on the offset's bit 3 (moved to the sign bit).
__attribute__((target("avx2"))) inline __m256 window_row(const float* s, uint32_t base,
                                                         const uint8_t* offset) {
  const __m256i i = _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(offset)));
  const __m256 lo = _mm256_permutevar8x32_ps(_mm256_loadu_ps(s + base), i);
  const __m256 hi = _mm256_permutevar8x32_ps(_mm256_loadu_ps(s + base + 8), i);
  return _mm256_blendv_ps(lo, hi, _mm256_castsi256_ps(_mm256_slli_epi32(i, 28)));
}

namespace {
// 8 corner weights: floats, or (compact) 16-bit fractions decoded as q * (1 / 65535.0f).
template <bool kCompact>
__attribute__((target("avx2"))) inline __m256 load_weights8(const GatherInput& in, uint32_t e) {
  if constexpr (kCompact)
    return _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_cvtepu16_epi32(
                             _mm_loadu_si128(reinterpret_cast<const __m128i*>(in.weight16 + e)))),
                         _mm256_set1_ps(1.0f / 65535.0f));
  else
    return _mm256_loadu_ps(in.weight + e);
}

template <bool kCompact>
__attribute__((target("avx2"))) void gather_avx2_precision(float* sum, float* den, const float* s,
                                                           const float* contributes, const GatherInput& in) {
  if (in.window_base && !den) {
    for (size_t c = 0; c < in.chunk_count; ++c) {
      __m256 acc = _mm256_setzero_ps();
      for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8) {
        const uint32_t base = in.window_base[e / 8];
        const __m256 v =
            base != FrameLayout::kNoWindow
                ? window_row(s, base, in.window_offset + e)
                : _mm256_i32gather_ps(
                      s,
                      _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in.face + e))),
                      4);
        acc = _mm256_add_ps(acc, _mm256_mul_ps(load_weights8<kCompact>(in, e), v));
      }
      _mm256_storeu_ps(sum + 8 * c, acc);
    }
    return;
  }
  for (size_t c = 0; c < in.chunk_count; ++c) {
    __m256 acc = _mm256_setzero_ps(), wsum = _mm256_setzero_ps();
    for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8) {
      const __m256i f = _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in.face + e)));
      const __m256 w = load_weights8<kCompact>(in, e);
      acc = _mm256_add_ps(acc, _mm256_mul_ps(w, _mm256_i32gather_ps(s, f, 4)));
      if (den) wsum = _mm256_add_ps(wsum, _mm256_mul_ps(w, _mm256_i32gather_ps(contributes, f, 4)));
    }
    _mm256_storeu_ps(sum + 8 * c, acc);
    if (den) _mm256_storeu_ps(den + 8 * c, wsum);
  }
}
}  // namespace

void gather_avx2(float* sum, float* den, const float* s, const float* contributes, const GatherInput& in) {
  if (in.weight16)
    gather_avx2_precision<true>(sum, den, s, contributes, in);
  else
    gather_avx2_precision<false>(sum, den, s, contributes, in);
}

namespace {
template <size_t kStride, class Id>
__attribute__((target("avx2,popcnt"))) DirectionalCounts directional_faces_avx2_stride(
    float* su, float* sv, float* ok, const FaceInput& in, const float* const* uv) {
  DirectionalCounts counts;
  const size_t n = in.face_count;
  const FaceCorners<Id> f = face_corners<Id>(in);
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f), minus_one = _mm256_set1_ps(-1.0f),
               hi = _mm256_set1_ps(FLT_MAX);
  __m256 finite_all = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    if (uses_last_vertex(f, i)) [[unlikely]] {
      for (size_t j = i; j < i + 8; ++j) directional_face(su, sv, ok, in, uv, j, counts);
      continue;
    }
    __m256 ax, ay, az, bx, by, bz, qx, qy, qz;
    load_corners8<kStride>(f.positions, in.stride, f.corner[0] + i, ax, ay, az);
    load_corners8<kStride>(f.positions, in.stride, f.corner[1] + i, bx, by, bz);
    load_corners8<kStride>(f.positions, in.stride, f.corner[2] + i, qx, qy, qz);
    const __m256 ka = _mm256_loadu_ps(uv[0] + i), kb = _mm256_loadu_ps(uv[1] + i),
                 kc = _mm256_loadu_ps(uv[2] + i), kd = _mm256_loadu_ps(uv[3] + i);
    __m256 T2 = zero, B2 = zero;
    const __m256 e1[3] = {_mm256_sub_ps(bx, ax), _mm256_sub_ps(by, ay), _mm256_sub_ps(bz, az)};
    const __m256 e2[3] = {_mm256_sub_ps(qx, ax), _mm256_sub_ps(qy, ay), _mm256_sub_ps(qz, az)};
    for (int c = 0; c < 3; ++c) {
      const __m256 tc = _mm256_add_ps(_mm256_mul_ps(ka, e1[c]), _mm256_mul_ps(kb, e2[c]));
      const __m256 bc = _mm256_add_ps(_mm256_mul_ps(kc, e1[c]), _mm256_mul_ps(kd, e2[c]));
      T2 = _mm256_add_ps(T2, _mm256_mul_ps(tc, tc));
      B2 = _mm256_add_ps(B2, _mm256_mul_ps(bc, bc));
    }
    // Finite: <= FLT_MAX (false for NaN and +inf; the squares' sums are never negative).
    const __m256 finite = _mm256_and_ps(_mm256_cmp_ps(T2, hi, _CMP_LE_OQ), _mm256_cmp_ps(B2, hi, _CMP_LE_OQ));
    finite_all = _mm256_and_ps(finite_all, finite);
    const __m256 ku = _mm256_loadu_ps(uv[4] + i), kv = _mm256_loadu_ps(uv[5] + i);
    const __m256 valid = _mm256_and_ps(finite, _mm256_cmp_ps(ku, zero, _CMP_GT_OQ));
    const __m256 u = _mm256_min_ps(
        _mm256_max_ps(_mm256_sub_ps(one, _mm256_mul_ps(_mm256_sqrt_ps(T2), ku)), minus_one), one);
    const __m256 v = _mm256_min_ps(
        _mm256_max_ps(_mm256_sub_ps(one, _mm256_mul_ps(_mm256_sqrt_ps(B2), kv)), minus_one), one);
    _mm256_storeu_ps(su + i, _mm256_and_ps(u, valid));
    _mm256_storeu_ps(sv + i, _mm256_and_ps(v, valid));
    _mm256_storeu_ps(ok + i, _mm256_and_ps(one, valid));
    counts.skipped += size_t(8 - __builtin_popcount(unsigned(_mm256_movemask_ps(valid))));
  }
  counts.nonfinite |= _mm256_movemask_ps(finite_all) != 0xff;
  for (; i < n; ++i) directional_face(su, sv, ok, in, uv, i, counts);
  return counts;
}
}  // namespace

DirectionalCounts directional_faces_avx2(float* su, float* sv, float* ok, const FaceInput& in,
                                         const float* const* uv) {
  constexpr size_t kPacked = 3 * sizeof(float);
  if (in.narrow)
    return in.stride == kPacked ? directional_faces_avx2_stride<kPacked, uint16_t>(su, sv, ok, in, uv)
                                : directional_faces_avx2_stride<0, uint16_t>(su, sv, ok, in, uv);
  return in.stride == kPacked ? directional_faces_avx2_stride<kPacked, uint32_t>(su, sv, ok, in, uv)
                              : directional_faces_avx2_stride<0, uint32_t>(su, sv, ok, in, uv);
}

namespace {
template <size_t kStride>
__attribute__((target("avx2"))) bool edge_means_avx2_stride(float* mean, const EdgeMeanInput& in) {
  const __m256 one = _mm256_set1_ps(1.0f), minus_one = _mm256_set1_ps(-1.0f), zero = _mm256_setzero_ps(),
               hi = _mm256_set1_ps(FLT_MAX);
  const __m256i last = _mm256_set1_epi32(int(in.last_vertex));
  bool all_finite = true;
  __m256 finite_all = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
  for (size_t c = 0; c < in.chunk_count; ++c) {
    const uint32_t* p_id = in.lane_rep + 8 * c;
    const __m256i p_hit = _mm256_cmpeq_epi32(load_ids8(p_id), last);
    if (!_mm256_testz_si256(p_hit, p_hit)) [[unlikely]] {
      float sum[8] = {}, n[8] = {};  // a lane reads the array's last vertex: the portable way
      for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8)
        for (size_t l = 0; l < 8; ++l) all_finite &= edge_entry(in, p_id[l], e + l, sum[l], n[l]);
      for (int l = 0; l < 8; ++l) mean[8 * c + l] = n[l] > 0.0f ? sum[l] / n[l] : 0.0f;
      continue;
    }
    __m256 px, py, pz;
    load_corners8<kStride>(in.positions, in.stride, p_id, px, py, pz);
    __m256 sum = zero, n = zero;
    for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8) {
      const __m256i q_hit = _mm256_cmpeq_epi32(load_ids8(in.entry_rep + e), last);
      if (!_mm256_testz_si256(q_hit, q_hit)) [[unlikely]] {
        alignas(32) float s[8], k[8];  // an entry reads the array's last vertex: the portable way
        _mm256_store_ps(s, sum);
        _mm256_store_ps(k, n);
        for (size_t j = 0; j < 8; ++j) all_finite &= edge_entry(in, p_id[j], e + j, s[j], k[j]);
        sum = _mm256_load_ps(s);
        n = _mm256_load_ps(k);
        continue;
      }
      __m256 qx, qy, qz;
      load_corners8<kStride>(in.positions, in.stride, in.entry_rep + e, qx, qy, qz);
      const __m256 dx = _mm256_sub_ps(px, qx), dy = _mm256_sub_ps(py, qy), dz = _mm256_sub_ps(pz, qz);
      const __m256 now = _mm256_sqrt_ps(
          _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz)));
      const __m256 finite = _mm256_cmp_ps(now, hi, _CMP_LE_OQ);  // now >= 0 or NaN
      finite_all = _mm256_and_ps(finite_all, finite);
      const __m256 l = _mm256_loadu_ps(in.entry_length + e);
      const __m256 valid = _mm256_and_ps(finite, _mm256_cmp_ps(l, zero, _CMP_GT_OQ));
      const __m256 v = _mm256_min_ps(_mm256_max_ps(_mm256_div_ps(_mm256_sub_ps(l, now), l), minus_one), one);
      sum = _mm256_add_ps(sum, _mm256_and_ps(v, valid));  // + 0 where it does not count: never -0
      n = _mm256_add_ps(n, _mm256_and_ps(one, valid));
    }
    const __m256 some = _mm256_cmp_ps(n, zero, _CMP_GT_OQ);
    _mm256_storeu_ps(mean + 8 * c, _mm256_and_ps(_mm256_div_ps(sum, n), some));
  }
  all_finite &= _mm256_movemask_ps(finite_all) == 0xff;
  return !all_finite;
}
}  // namespace

bool edge_means_avx2(float* mean, const EdgeMeanInput& in) {
  return in.stride == 3 * sizeof(float) ? edge_means_avx2_stride<3 * sizeof(float)>(mean, in)
                                        : edge_means_avx2_stride<0>(mean, in);
}

namespace {
// kChannels 1 or 2: the gather's index is the id or twice it.
template <size_t kChannels>
__attribute__((target("avx2"))) inline __m256i channel_index(__m256i id) {
  return kChannels == 1 ? id : _mm256_slli_epi32(id, 1);
}

template <size_t kChannels, class Id>
__attribute__((target("avx2"))) void corner_means_avx2_ids(float* t, const float* point, const Id* c0,
                                                           const Id* c1, const Id* c2, size_t n) {
  static_assert(kChannels == 1 || kChannels == 2);
  const __m256 three = _mm256_set1_ps(3.0f);
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 a = _mm256_i32gather_ps(point, channel_index<kChannels>(load_ids8(c0 + i)), 4);
    const __m256 b = _mm256_i32gather_ps(point, channel_index<kChannels>(load_ids8(c1 + i)), 4);
    const __m256 c = _mm256_i32gather_ps(point, channel_index<kChannels>(load_ids8(c2 + i)), 4);
    _mm256_storeu_ps(t + i, _mm256_div_ps(_mm256_add_ps(_mm256_add_ps(a, b), c), three));
  }
  for (; i < n; ++i)
    t[i] = (point[kChannels * c0[i]] + point[kChannels * c1[i]] + point[kChannels * c2[i]]) / 3.0f;
}

// Corner k of row r of 8 faces: from its window, or by a gather.
__attribute__((target("avx2"))) inline __m256 corner_row(const CornerMeanInput& in, const float* point,
                                                         size_t rows, size_t k, size_t r) {
  const uint16_t base = in.window_base[k * rows + r];
  return base != FrameLayout::kNoWindow
             ? window_row(point, base, in.window_offset + 8 * (k * rows + r))
             : _mm256_i32gather_ps(point, load_ids8(in.narrow + k * in.face_count + 8 * r), 4);
}

// One channel, narrow offsets, with windows.
__attribute__((target("avx2"))) void corner_means_avx2_windows(float* t, const CornerMeanInput& in) {
  const size_t n = in.face_count, rows = n / 8;
  const float* point = in.point + in.narrow_base;
  const __m256 three = _mm256_set1_ps(3.0f);
  for (size_t r = 0; r < rows; ++r) {
    const __m256 a = corner_row(in, point, rows, 0, r), b = corner_row(in, point, rows, 1, r),
                 c = corner_row(in, point, rows, 2, r);
    _mm256_storeu_ps(t + 8 * r, _mm256_div_ps(_mm256_add_ps(_mm256_add_ps(a, b), c), three));
  }
  for (size_t i = 8 * rows; i < n; ++i)
    t[i] = (point[in.narrow[i]] + point[in.narrow[n + i]] + point[in.narrow[2 * n + i]]) / 3.0f;
}

template <size_t kChannels>
void corner_means_avx2_channels(float* t, const CornerMeanInput& in) {
  const size_t n = in.face_count;
  if (kChannels == 1 && in.narrow && in.window_base)
    corner_means_avx2_windows(t, in);
  else if (in.narrow)
    corner_means_avx2_ids<kChannels>(t, in.point + kChannels * size_t(in.narrow_base), in.narrow,
                                     in.narrow + n, in.narrow + 2 * n, n);
  else
    corner_means_avx2_ids<kChannels>(t, in.point, in.corner0, in.corner1, in.corner2, n);
}
}  // namespace

void corner_means_avx2(float* t, const CornerMeanInput& in) {
  if (in.channels == 1)
    corner_means_avx2_channels<1>(t, in);
  else if (in.channels == 2)
    corner_means_avx2_channels<2>(t, in);
  else
    corner_means_scalar(t, in);
}

namespace {
template <size_t kArrays>
__attribute__((target("avx2"))) void slot_sums_avx2_arrays(float* const* sum, const SlotGatherInput& in) {
  const __m256i stride = _mm256_set1_epi32(int(in.stride));
  for (size_t c = 0; c < in.chunk_count; ++c) {
    __m256 acc[kArrays];
    for (size_t a = 0; a < kArrays; ++a) acc[a] = _mm256_setzero_ps();
    for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8) {
      __m256i slot = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(in.slot + e));
      if (in.stride != 1) slot = _mm256_mullo_epi32(slot, stride);
      const __m256 w = _mm256_loadu_ps(in.weight + e);
      for (size_t a = 0; a < kArrays; ++a)
        acc[a] = _mm256_add_ps(acc[a], _mm256_mul_ps(w, _mm256_i32gather_ps(in.values + a, slot, 4)));
    }
    for (size_t a = 0; a < kArrays; ++a) _mm256_storeu_ps(sum[a] + 8 * c, acc[a]);
  }
}
}  // namespace

void slot_sums_avx2(float* const* sum, const SlotGatherInput& in) {
  if (in.arrays == 1)
    slot_sums_avx2_arrays<1>(sum, in);
  else if (in.arrays == 2)
    slot_sums_avx2_arrays<2>(sum, in);
  else
    slot_sums_avx2_arrays<3>(sum, in);
}

__attribute__((target("avx2"))) void gather3_avx2(float* sum_u, float* sum_v, float* den, const float* su,
                                                  const float* sv, const float* ok, const GatherInput& in) {
  for (size_t c = 0; c < in.chunk_count; ++c) {
    __m256 u = _mm256_setzero_ps(), v = _mm256_setzero_ps(), d = _mm256_setzero_ps();
    for (uint32_t e = in.offsets[c]; e < in.offsets[c + 1]; e += 8) {
      const __m256 w = _mm256_loadu_ps(in.weight + e);
      __m256 a, b, q;
      const uint32_t base = in.window_base ? in.window_base[e / 8] : FrameLayout::kNoWindow;
      if (base != FrameLayout::kNoWindow) {
        a = window_row(su, base, in.window_offset + e);
        b = window_row(sv, base, in.window_offset + e);
        q = window_row(ok, base, in.window_offset + e);
      } else {
        const __m256i f =
            _mm256_cvtepu16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in.face + e)));
        a = _mm256_i32gather_ps(su, f, 4);
        b = _mm256_i32gather_ps(sv, f, 4);
        q = _mm256_i32gather_ps(ok, f, 4);
      }
      u = _mm256_add_ps(u, _mm256_mul_ps(w, a));
      v = _mm256_add_ps(v, _mm256_mul_ps(w, b));
      d = _mm256_add_ps(d, _mm256_mul_ps(w, q));
    }
    _mm256_storeu_ps(sum_u + 8 * c, u);
    _mm256_storeu_ps(sum_v + 8 * c, v);
    _mm256_storeu_ps(den + 8 * c, d);
  }
}

// finish_weight() lane by lane: max(x, -1) returns -1 for a NaN x and min(y, 1) keeps y < 1, the
// same choices as the scalar comparisons.
__attribute__((target("avx2"))) void finish_avx2(float* out, const float* sum, size_t count,
                                                 float gain_stretch, float gain_compress, const char* bias,
                                                 size_t bias_stride, const uint32_t* local_vertex) {
  const __m256 gs = _mm256_set1_ps(gain_stretch), gc = _mm256_set1_ps(gain_compress),
               zero = _mm256_setzero_ps(), minus_one = _mm256_set1_ps(-1.0f), one = _mm256_set1_ps(1.0f);
  const bool gather_bias = bias != nullptr;
  size_t i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m256 p = _mm256_loadu_ps(sum + i);
    const __m256 gain = _mm256_blendv_ps(gc, gs, _mm256_cmp_ps(p, zero, _CMP_LT_OQ));
    __m256 b = zero;
    if (gather_bias) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(local_vertex + i));
      b = _mm256_i32gather_ps(reinterpret_cast<const float*>(bias),
                              _mm256_mullo_epi32(v, _mm256_set1_epi32(int(bias_stride / 4))), 4);
    }
    const __m256 x = _mm256_add_ps(_mm256_mul_ps(gain, p), b);
    _mm256_storeu_ps(out + i, _mm256_min_ps(_mm256_max_ps(x, minus_one), one));
  }
  finish_scalar(out + i, sum + i, count - i, gain_stretch, gain_compress, bias, bias_stride,
                local_vertex + i);
}

// 8 texels a step: each texel's channels sit in one 32-bit word (4 channels: a plain load; 3
// channels: a byte shuffle spreads 4 texels of 12 bytes to 4 words per 128-bit lane), then channel c
// is (word >> 8c) & 0xff, converted and divided by 255 (exact, so equal to code / 255 by table).
namespace {
// code / 255 for 8 codes in int32 lanes, exactly as the division float(code) / 255.0f: 1 / 255 split
// into kHi, its first 16 significant bits (so code * kHi is exact), and kLo, the rest; then
// code * kHi + code * kLo rounds once, onto the quotient, for every code 0 - 255. (code / 255 is a
// repeating fraction of period 8 bits, never within 2^-9 ulp of a rounding midpoint, and the sum's
// error is below 2^-30 ulp.) The tests check all 256 codes.
constexpr float kHi = 0x1.01p-8f;                        // 0.0039215088: 1/255 to 16 bits
constexpr float kLo = float(1.0 / 255.0 - double(kHi));  // 5.98e-8
__attribute__((target("avx2"))) inline __m256 code_by_255(__m256i v) {
  const __m256 c = _mm256_cvtepi32_ps(v);
  return _mm256_add_ps(_mm256_mul_ps(c, _mm256_set1_ps(kHi)), _mm256_mul_ps(c, _mm256_set1_ps(kLo)));
}

}  // namespace

__attribute__((target("avx2"))) void unpack_row8_avx2(const uint8_t* row, uint32_t channels, uint32_t count,
                                                      uint32_t n, float* const* dst) {
  const __m256i byte = _mm256_set1_epi32(0xff);
  // 3 channels: bytes 0-11 of each lane are texels 0-3; word k takes bytes 3k, 3k + 1, 3k + 2.
  const __m256i spread = _mm256_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1, 0, 1, 2, -1,
                                          3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1);
  uint32_t i = 0;
  // Loads read 16 bytes at 3i + 12 for 3 channels; stop while that stays inside the row's 3n bytes.
  const uint32_t end = channels == 4 ? n - n % 8 : (n >= 10 ? (n - 10) / 8 * 8 : 0);
  for (; i < end; i += 8) {
    __m256i words;
    if (channels == 4) {
      words = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 4 * size_t(i)));
    } else {
      const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + 3 * size_t(i)));
      const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + 3 * size_t(i) + 12));
      words = _mm256_shuffle_epi8(_mm256_set_m128i(hi, lo), spread);
    }
    for (uint32_t c = 0; c < count; ++c) {
      const __m256i v = _mm256_and_si256(_mm256_srli_epi32(words, int(8 * c)), byte);
      _mm256_storeu_ps(dst[c] + i, code_by_255(v));
    }
  }
  for (; i < n; ++i)
    for (uint32_t c = 0; c < count; ++c) dst[c][i] = float(row[size_t(i) * channels + c]) / 255.0f;
}

namespace {
// Influences of 8 texels whose masks are the 32-byte words words[0..) (8 RGBA8 texels each), with
// weight[r K + k] = a[r K + k] in every lane. Only the regions in `regions` are added (bit r: region
// r's codes are not all 0 in these texels): a region whose 8 codes are 0 adds m a = +0 to each sum,
// which leaves it as it was (a sum is never -0), so skipping it changes no bit, as skipping a zero
// weight does. The bits are taken lowest first: region order.
// K and kM (the mask textures) are the counts where known at compile time, else 0 and k_count,
// m_count.
template <size_t K, size_t kM>
__attribute__((target("avx2"))) inline void influences8(__m256* acc, const __m256i* words, const float* a,
                                                        const __m256* weight, uint32_t regions,
                                                        size_t k_count, size_t m_count) {
  const size_t kc = K ? K : k_count;
  const __m256i byte = _mm256_set1_epi32(0xff);
  for (size_t k = 0; k < kc; ++k) acc[k] = _mm256_setzero_ps();
  for (size_t t = 0; t < (kM ? kM : m_count); ++t)
    for (uint32_t bits = (regions >> (4 * t)) & 0xfu; bits; bits &= bits - 1) {
      const uint32_t c = uint32_t(__builtin_ctz(bits)), r = uint32_t(4 * t) + c;
      const __m256i codes = _mm256_and_si256(_mm256_srli_epi32(words[t], int(8 * c)), byte);
      const __m256 m = code_by_255(codes);
      for (size_t k = 0; k < kc; ++k) {
        if (a[r * kc + k] == 0.0f) continue;  // as the portable pass: a zero weight adds nothing
        acc[k] = _mm256_add_ps(acc[k], _mm256_mul_ps(m, weight[r * kc + k]));
      }
    }
  // std::clamp(v, 0, 1): v is a sum of products of non-negative finite values, so never NaN or -0.
  for (size_t k = 0; k < kc; ++k)
    acc[k] = _mm256_min_ps(_mm256_max_ps(acc[k], _mm256_setzero_ps()), _mm256_set1_ps(1.0f));
}

// Bit 4t + c set where channel c of mask texture t is not 0 in some of the 8 texels words[t], for the
// R regions.
__attribute__((target("avx2"))) inline uint32_t nonzero_regions(const __m256i* words, size_t M, size_t R) {
  uint32_t regions = 0;
  for (size_t t = 0; t < M; ++t) {
    // a bit a byte, 4 a texel: fold the 8 texels' nibbles onto the first
    uint32_t bits = ~uint32_t(_mm256_movemask_epi8(_mm256_cmpeq_epi8(words[t], _mm256_setzero_si256())));
    bits |= bits >> 16;
    bits |= bits >> 8;
    bits |= bits >> 4;
    regions |= (bits & 0xfu) << (4 * t);
  }
  return R >= 32 ? regions : regions & ((1u << R) - 1);
}

// The columns of lanes `live` of the 8 at x whose influence is > 0 for some map, appended at cols[n].
template <size_t K>
__attribute__((target("avx2"))) inline uint32_t append_active(uint32_t* cols, uint32_t n, const __m256* acc,
                                                              size_t k_count, uint32_t x, uint32_t live) {
  __m256 most = acc[0];
  for (size_t k = 1; k < (K ? K : k_count); ++k) most = _mm256_max_ps(most, acc[k]);
  uint32_t bits = uint32_t(_mm256_movemask_ps(_mm256_cmp_ps(most, _mm256_setzero_ps(), _CMP_GT_OQ))) & live;
  if (bits == 0xff) {
    _mm256_storeu_si256(
        reinterpret_cast<__m256i*>(cols + n),
        _mm256_add_epi32(_mm256_set1_epi32(int(x)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
    return n + 8;
  }
  for (; bits; bits &= bits - 1) cols[n++] = x + uint32_t(__builtin_ctz(bits));
  return n;
}

template <size_t K, size_t kM>
__attribute__((target("avx2"))) uint32_t influences_row(float* const* influence, uint32_t* cols,
                                                        const uint8_t* const* masks, size_t m_count,
                                                        const float* a, size_t R, size_t k_count,
                                                        uint32_t W) {
  const size_t kc = K ? K : k_count, M = kM ? kM : m_count;
  __m256 weight[4 * kMaxInfluenceMasks * kMaxInfluenceMaps];
  for (size_t i = 0; i < R * kc; ++i) weight[i] = _mm256_set1_ps(a[i]);
  // acc holds the influences of the masks `last` (all 0 at first: never computed, as a group of 0
  // masks takes the branch of its own below).
  __m256i words[kMaxInfluenceMasks], last[kMaxInfluenceMasks] = {};
  __m256 acc[K ? K : kMaxInfluenceMaps] = {};
  uint32_t x = 0, n = 0;
  for (; x + 8 <= W; x += 8) {
    __m256i any = _mm256_setzero_si256(), differ = _mm256_setzero_si256();
    for (size_t t = 0; t < M; ++t) {
      // 512 texels ahead: the masks are the bake's largest stream (8 bytes a texel for 8 regions).
      _mm_prefetch(reinterpret_cast<const char*>(masks[t] + 4 * size_t(x) + 2048), _MM_HINT_T0);
      words[t] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(masks[t] + 4 * size_t(x)));
      any = _mm256_or_si256(any, words[t]);
      differ = _mm256_or_si256(differ, _mm256_xor_si256(words[t], last[t]));
    }
    if (_mm256_testz_si256(any, any)) {  // every mask 0: the sum of zeros, 0
      for (size_t k = 0; k < kc; ++k) _mm256_storeu_ps(influence[k] + x, _mm256_setzero_ps());
      continue;
    }
    // The same mask bytes as the last 8 texels computed (inside a region, where masks are flat):
    // the same influences, lane for lane.
    if (!_mm256_testz_si256(differ, differ)) {
      influences8<K, kM>(acc, words, a, weight, nonzero_regions(words, M, R), kc, M);
      for (size_t t = 0; t < M; ++t) last[t] = words[t];
    }
    for (size_t k = 0; k < kc; ++k) _mm256_storeu_ps(influence[k] + x, acc[k]);
    n = append_active<K>(cols, n, acc, kc, x, 0xff);
  }
  if (x == W) return n;
  // The last texels through the same lanes, from a zero-padded copy.
  alignas(32) uint8_t tail[kMaxInfluenceMasks][32] = {};
  for (size_t t = 0; t < M; ++t) {
    std::copy(masks[t] + 4 * size_t(x), masks[t] + 4 * size_t(W), tail[t]);
    words[t] = _mm256_load_si256(reinterpret_cast<const __m256i*>(tail[t]));
  }
  influences8<K, kM>(acc, words, a, weight, nonzero_regions(words, M, R), kc, M);
  alignas(32) float lanes[8];
  for (size_t k = 0; k < kc; ++k) {
    _mm256_store_ps(lanes, acc[k]);
    std::copy(lanes, lanes + (W - x), influence[k] + x);
  }
  return append_active<K>(cols, n, acc, kc, x, (1u << (W - x)) - 1);
}
}  // namespace

__attribute__((target("avx2"))) uint32_t row_influences_rgba8_avx2(float* const* influence, uint32_t* cols,
                                                                   const uint8_t* const* masks, size_t M,
                                                                   const float* a, size_t R, size_t K,
                                                                   uint32_t W) {
  // The talk's rig has K = 2 (stretch and compress); a face rig 1 or 2 mask textures.
  if (K == 2 && M == 1) return influences_row<2, 1>(influence, cols, masks, M, a, R, K, W);
  if (K == 2 && M == 2) return influences_row<2, 2>(influence, cols, masks, M, a, R, K, W);
  switch (K) {
    case 1:
      return influences_row<1, 0>(influence, cols, masks, M, a, R, K, W);
    case 2:
      return influences_row<2, 0>(influence, cols, masks, M, a, R, K, W);
    case 3:
      return influences_row<3, 0>(influence, cols, masks, M, a, R, K, W);
    default:
      return influences_row<0, 0>(influence, cols, masks, M, a, R, K, W);
  }
}

__attribute__((target("avx2"))) void store_codes8_avx2(uint8_t* row, uint32_t channels, const float* r,
                                                       const float* g, const float* b, uint32_t n) {
  // Within each 128-bit lane, texel words r | g << 8 | b << 16 to 12 packed bytes (3 channels).
  const __m256i pack3 = _mm256_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1, 0, 1, 2, 4,
                                         5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  const __m256i alpha = _mm256_set1_epi32(int(0xff000000u));
  uint32_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256i words =
        _mm256_or_si256(_mm256_or_si256(_mm256_cvttps_epi32(_mm256_loadu_ps(r + i)),
                                        _mm256_slli_epi32(_mm256_cvttps_epi32(_mm256_loadu_ps(g + i)), 8)),
                        _mm256_slli_epi32(_mm256_cvttps_epi32(_mm256_loadu_ps(b + i)), 16));
    if (channels == 4) {  // keep the alpha bytes already in the row
      __m256i* p = reinterpret_cast<__m256i*>(row + 4 * size_t(i));
      _mm256_storeu_si256(p, _mm256_or_si256(words, _mm256_and_si256(_mm256_loadu_si256(p), alpha)));
      continue;
    }
    alignas(32) uint8_t bytes[32];
    _mm256_store_si256(reinterpret_cast<__m256i*>(bytes), _mm256_shuffle_epi8(words, pack3));
    std::copy(bytes, bytes + 12, row + 3 * size_t(i));
    std::copy(bytes + 16, bytes + 28, row + 3 * size_t(i) + 12);
  }
  for (; i < n; ++i) {
    row[channels * size_t(i)] = uint8_t(r[i]);
    row[channels * size_t(i) + 1] = uint8_t(g[i]);
    row[channels * size_t(i) + 2] = uint8_t(b[i]);
  }
}

#else
// !WR_SIMD_AVX2: no AVX2 on this target. cpu_has_avx2() is false, so these are never chosen; they
// exist so that callers need no #if of their own, and give the portable kernels' bits.

FaceCounts face_weights_avx2(float* s, float* contributes, const FaceInput& in) {
  return face_weights_scalar(s, contributes, in);
}

void gather_avx2(float* sum, float* den, const float* s, const float* contributes, const GatherInput& in) {
  gather_scalar(sum, den, s, contributes, in);
}

void corner_means_avx2(float* t, const CornerMeanInput& in) { corner_means_scalar(t, in); }
bool edge_means_avx2(float* mean, const EdgeMeanInput& in) { return edge_means_scalar(mean, in); }
void gather3_avx2(float* sum_u, float* sum_v, float* den, const float* su, const float* sv, const float* ok,
                  const GatherInput& in) {
  gather3_scalar(sum_u, sum_v, den, su, sv, ok, in);
}
DirectionalCounts directional_faces_avx2(float* su, float* sv, float* ok, const FaceInput& in,
                                         const float* const* uv) {
  return directional_faces_scalar(su, sv, ok, in, uv);
}
void slot_sums_avx2(float* const* sum, const SlotGatherInput& in) { slot_sums_scalar(sum, in); }

void finish_avx2(float* out, const float* sum, size_t count, float gain_stretch, float gain_compress,
                 const char* bias, size_t bias_stride, const uint32_t* local_vertex) {
  finish_scalar(out, sum, count, gain_stretch, gain_compress, bias, bias_stride, local_vertex);
}

uint32_t row_influences_rgba8_avx2(float* const* influence, uint32_t* cols, const uint8_t* const* masks,
                                   size_t, const float* a, size_t R, size_t K, uint32_t W) {
  uint32_t n = 0;
  for (uint32_t x = 0; x < W; ++x) {
    bool active = false;
    for (size_t k = 0; k < K; ++k) {
      float v = 0.0f;
      for (size_t r = 0; r < R; ++r)
        if (a[r * K + k] != 0.0f) v += float(masks[r / 4][4 * size_t(x) + r % 4]) / 255.0f * a[r * K + k];
      influence[k][x] = std::clamp(v, 0.0f, 1.0f);
      active |= influence[k][x] > 0.0f;
    }
    if (active) cols[n++] = x;
  }
  return n;
}

void store_codes8_avx2(uint8_t* row, uint32_t channels, const float* r, const float* g, const float* b,
                       uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    row[channels * size_t(i)] = uint8_t(r[i]);
    row[channels * size_t(i) + 1] = uint8_t(g[i]);
    row[channels * size_t(i) + 2] = uint8_t(b[i]);
  }
}

void unpack_row8_avx2(const uint8_t* row, uint32_t channels, uint32_t count, uint32_t n, float* const* dst) {
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t c = 0; c < count; ++c) dst[c][i] = float(row[size_t(i) * channels + c]) / 255.0f;
}

#endif  // WR_SIMD_AVX2

namespace {
std::atomic<bool> simd_enabled{true};
}

bool cpu_has_avx2() {
#if WR_SIMD_AVX2
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
#else
  return false;
#endif
}

bool use_simd_kernels(bool enable) { return simd_enabled.exchange(enable); }

bool simd_kernels_active() { return simd_enabled.load(std::memory_order_relaxed) && cpu_has_avx2(); }

}  // namespace wr::detail
