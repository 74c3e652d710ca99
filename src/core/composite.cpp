// The CPU bake of animated wrinkles: docs/definition.md, row by row. Each row first samples every input
// into per-channel float rows (c = code / max), then runs the per-texel math of masks.h, blend.h and
// normal_map.h over the row.
#include "wrinkles/composite.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <vector>

#include "contract.h"
#include "kernels.h"
#include "wrinkles/masks.h"

// The loops below write arrays that never overlap: say so, so they vectorise without runtime checks.
#if defined(__clang__)
#define WR_IVDEP _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define WR_IVDEP _Pragma("GCC ivdep")
#elif defined(_MSC_VER)
#define WR_IVDEP __pragma(loop(ivdep))
#else
#define WR_IVDEP
#endif

namespace wr {
namespace {

size_t row_bytes_of(const ImageView& v) {
  return v.row_bytes ? v.row_bytes : size_t(v.width) * v.channels * v.bits / 8;
}
size_t row_bytes_of(const OutputImage& v) {
  return v.row_bytes ? v.row_bytes : size_t(v.width) * v.channels * v.bits / 8;
}

bool valid_view(const ImageView& v) {
  return v.pixels && v.width > 0 && v.height > 0 && v.channels >= 1 && v.channels <= 4 &&
         (v.bits == 8 || v.bits == 16) && row_bytes_of(v) >= size_t(v.width) * v.channels * v.bits / 8;
}

// Horizontal bilinear taps of one input for every output column (clamp to edge).
struct Taps {
  std::vector<uint32_t> x0, x1;
  std::vector<float> f;
  bool identity = false;
};

Taps make_taps(uint32_t source, uint32_t target) {
  Taps t;
  t.identity = source == target;
  if (t.identity) return t;
  t.x0.resize(target);
  t.x1.resize(target);
  t.f.resize(target);
  for (uint32_t x = 0; x < target; ++x) {
    const double s = (double(x) + 0.5) * double(source) / double(target) - 0.5;
    const double fl = std::floor(s);
    const int64_t i0 = int64_t(fl);
    t.f[x] = float(s - fl);
    t.x0[x] = uint32_t(std::clamp<int64_t>(i0, 0, source - 1));
    t.x1[x] = uint32_t(std::clamp<int64_t>(i0 + 1, 0, source - 1));
  }
  return t;
}

// channel c of texel x in row `row` as a code
inline uint32_t code_at(const void* row, uint32_t bits, uint32_t channels, uint32_t x, uint32_t c) {
  return bits == 8 ? static_cast<const uint8_t*>(row)[size_t(x) * channels + c]
                   : static_cast<const uint16_t*>(row)[size_t(x) * channels + c];
}

// c = code / max for every code, so decoding a texel is a table look-up (exact division, done once).
struct CodeTables {
  float by8[256];
  std::vector<float> by16;
  CodeTables(bool need16) {
    for (uint32_t i = 0; i < 256; ++i) by8[i] = float(i) / 255.0f;
    if (need16) {
      by16.resize(65536);
      for (uint32_t i = 0; i < 65536; ++i) by16[i] = float(i) / 65535.0f;
    }
  }
  const float* table(uint32_t bits) const { return bits == 8 ? by8 : by16.data(); }
};

// Where output row y falls in an image of another height: rows y0, y1 and the weight of y1.
struct RowTaps {
  uint32_t y0, y1;
  float fy;
};
RowTaps row_taps(const ImageView& img, uint32_t y, uint32_t out_height) {
  if (img.height == out_height) return {y, y, 0.0f};
  const double s = (double(y) + 0.5) * double(img.height) / double(out_height) - 0.5;
  const double fl = std::floor(s);
  return {uint32_t(std::clamp<int64_t>(int64_t(fl), 0, img.height - 1)),
          uint32_t(std::clamp<int64_t>(int64_t(fl) + 1, 0, img.height - 1)), float(s - fl)};
}

// The active columns of a chunk as runs of consecutive columns: run r is cols[begin[r]] ..
// cols[begin[r + 1] - 1]. begin[runs] = n.
struct Runs {
  const uint32_t* begin = nullptr;
  uint32_t runs = 0;
};

// Splits the sorted columns cols[0..n) into runs; begin holds n + 1.
Runs find_runs(uint32_t* begin, const uint32_t* cols, uint32_t n) {
  uint32_t runs = 0;
  for (uint32_t i = 0; i < n; ++i)
    if (i == 0 || cols[i] != cols[i - 1] + 1) begin[runs++] = i;
  begin[runs] = n;
  return {begin, runs};
}

// Samples `count` channels of `img` at the output columns x0 .. x0 + n - 1 of output row y, into
// dst[c][i], as code / max. Equal sizes read the texel; others filter the codes bilinearly (clamp to
// edge) and then divide.
void sample(const ImageView& img, const Taps& taps, const CodeTables& tables, uint32_t y, uint32_t out_height,
            uint32_t x0, uint32_t n, uint32_t count, float* const* dst) {
  const char* base = static_cast<const char*>(img.pixels);
  const size_t stride = row_bytes_of(img);
  const RowTaps rt = row_taps(img, y, out_height);
  const void* r0 = base + rt.y0 * stride;
  const void* r1 = base + rt.y1 * stride;
  const float max = float(img.bits == 8 ? 255 : 65535);  // c = code / max, as docs/definition.md writes it
  const float* table = tables.table(img.bits);
  if (taps.identity && rt.fy == 0.0f && img.bits == 8 && img.channels >= 3 && detail::simd_kernels_active()) {
    detail::unpack_row8_avx2(static_cast<const uint8_t*>(r0) + size_t(x0) * img.channels, img.channels, count,
                             n, dst);
    return;
  }
  for (uint32_t c = 0; c < count; ++c) {
    float* out = dst[c];
    if (taps.identity && rt.fy == 0.0f) {
      if (img.bits == 8) {
        const uint8_t* p = static_cast<const uint8_t*>(r0) + c;
        for (uint32_t i = 0; i < n; ++i) out[i] = table[p[size_t(x0 + i) * img.channels]];
      } else {
        const uint16_t* p = static_cast<const uint16_t*>(r0) + c;
        for (uint32_t i = 0; i < n; ++i) out[i] = table[p[size_t(x0 + i) * img.channels]];
      }
      continue;
    }
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t x = x0 + i;
      const uint32_t xa = taps.identity ? x : taps.x0[x], xb = taps.identity ? x : taps.x1[x];
      const float fx = taps.identity ? 0.0f : taps.f[x];
      const float a = float(code_at(r0, img.bits, img.channels, xa, c)),
                  b = float(code_at(r0, img.bits, img.channels, xb, c));
      const float d = float(code_at(r1, img.bits, img.channels, xa, c)),
                  e = float(code_at(r1, img.bits, img.channels, xb, c));
      const float top = a + (b - a) * fx, bottom = d + (e - d) * fx;
      out[i] = (top + (bottom - top) * rt.fy) / max;
    }
  }
}

// A code at one depth as the nearest code at another (8 -> 16 is exact: c * 257).
inline uint32_t rescale_code(uint32_t v, uint32_t from_max, uint32_t to_max) {
  if (from_max == to_max) return v;
  return to_max > from_max ? v * 257u : (v * 255u + 32767u) / 65535u;
}

inline void put(void* row, uint32_t bits, size_t i, uint32_t code) {
  if (bits == 8)
    static_cast<uint8_t*>(row)[i] = uint8_t(code);
  else
    static_cast<uint16_t*>(row)[i] = uint16_t(code);
}

struct Job {
  const OutputImage* out;
  const CompositeDesc* desc;
  size_t regions, maps;
  const Taps* base_taps;
  const std::vector<Taps>* map_taps;
  const std::vector<Taps>* mask_taps;
  const CodeTables* tables;
  std::vector<std::vector<float>>* scratch;     // per worker
  std::vector<std::vector<uint32_t>>* columns;  // per worker: the active columns of a row and their runs
  uint32_t rows_per_task;
  bool rgba8_masks;  // every mask RGBA8 at the output's size, and the AVX2 kernels run
};

// Columns a row is computed in at a time: 20-odd scratch rows of this many floats fit a 32 KiB
// first-level cache with the inputs streaming by.
constexpr uint32_t kChunk = 256;
// The maps are read only where some influence is > 0, in short runs a row that the hardware's
// prefetch does not follow: the same columns kAhead rows further down are prefetched (a face's
// regions change slowly from row to row).
constexpr uint32_t kAhead = 2;

// Row scratch (floats, each `chunk` long): masks 4 a texture, K influences, then for a run of
// computed texels: base 3 channels, each map 3, 3 output codes; plus the any-influence row. The
// active columns are integers and have their own row (Job::columns): no uint32_t in float storage.
size_t scratch_rows(size_t maps, size_t masks) { return 4 * masks + maps + 3 + 3 * maps + 3 + 1; }

// The per-texel math of docs/definition.md over n active texels held in per-channel arrays, as a few
// simple loops the compiler vectorises: the same operations, in the same order, as the scalar
// functions of normal_map.h, masks.h and blend.h (decode_normal, wrinkle_normal, blend, encode_normal),
// so the bits agree with them; the tests compare against those.
struct Soa {
  float* x;
  float* y;
  float* z;
};

// normalize_or_up() lane by lane, in place.
inline void normalize_soa(Soa v, uint32_t n) {
  float* __restrict x = v.x;
  float* __restrict y = v.y;
  float* __restrict z = v.z;
  WR_IVDEP
  for (uint32_t i = 0; i < n; ++i) {
    const Vec3 u = normalize_or_up({x[i], y[i], z[i]});
    x[i] = u.x;
    y[i] = u.y;
    z[i] = u.z;
  }
}

// Raw decoded vectors 2c - 1 (three channels) or (2r - 1, 2g - 1, sqrt(max(0, 1 - x^2 - y^2))) in
// place of the channel values, then normalised and flipped to +Y.
inline void decode_soa(Soa v, uint32_t n, uint32_t channels, Green green) {
  float* __restrict x = v.x;
  float* __restrict y = v.y;
  float* __restrict z = v.z;
  if (channels == 2) {
    WR_IVDEP
    for (uint32_t i = 0; i < n; ++i) {
      const float a = 2.0f * x[i] - 1.0f, b = 2.0f * y[i] - 1.0f;
      const float zz = 1.0f - a * a - b * b;
      x[i] = a, y[i] = b, z[i] = std::sqrt(zz > 0.0f ? zz : 0.0f);  // as decode_normal_xy()
    }
  } else {
    WR_IVDEP
    for (uint32_t i = 0; i < n; ++i) {
      x[i] = 2.0f * x[i] - 1.0f;
      y[i] = 2.0f * y[i] - 1.0f;
      z[i] = 2.0f * z[i] - 1.0f;
    }
  }
  normalize_soa(v, n);
  if (green == Green::directx)
    for (uint32_t i = 0; i < n; ++i) y[i] = -y[i];
}

template <Blend kBlend>
inline void blend_soa(Soa base, Soa w, uint32_t n) {
  const float* __restrict bx = base.x;
  const float* __restrict by = base.y;
  const float* __restrict bz = base.z;
  float* __restrict wx = w.x;
  float* __restrict wy = w.y;
  float* __restrict wz = w.z;
  WR_IVDEP
  for (uint32_t i = 0; i < n; ++i) {
    const Vec3 r = blend(kBlend, {bx[i], by[i], bz[i]}, {wx[i], wy[i], wz[i]});
    wx[i] = r.x;
    wy[i] = r.y;
    wz[i] = r.z;
  }
}

// encode_channel() lane by lane, into float codes (exact integers).
inline void encode_soa(float* __restrict v, uint32_t n, uint32_t max) {
  const float fmax = float(max);
  for (uint32_t i = 0; i < n; ++i) {
    const float c = (v[i] * 0.5f + 0.5f) * fmax + 0.5f;
    v[i] = float(int32_t(std::max(0.0f, std::min(c, fmax))));  // as encode_channel()
  }
}

// Built for AVX2 as well as the baseline, picked at load time (the same IEEE operations either way:
// no FMA, -ffp-contract=off). Not under ThreadSanitizer: the load-time resolver runs before TSan's
// runtime is up and crashes in an instrumented build.
#if defined(__SANITIZE_THREAD__) || !WR_SIMD_AVX2
#define WR_CLONES
#else
#define WR_CLONES __attribute__((target_clones("avx2", "default")))
#endif
WR_CLONES
void shade(Blend mode, uint32_t n, size_t K, uint32_t base_channels, const uint32_t* map_channels,
           Green in_green, Green out_green, uint32_t out_max, Soa base, const Soa* maps,
           float* const* influence, Soa w) {
  decode_soa(base, n, base_channels, in_green);
  std::fill(w.x, w.x + n, 0.0f);
  std::fill(w.y, w.y + n, 0.0f);
  std::fill(w.z, w.z + n, 1.0f);
  for (size_t k = 0; k < K; ++k) {
    decode_soa(maps[k], n, map_channels[k], in_green);
    const float* __restrict mx = maps[k].x;
    const float* __restrict my = maps[k].y;
    const float* __restrict mz = maps[k].z;
    const float* __restrict ik = influence[k];
    float* __restrict wx = w.x;
    float* __restrict wy = w.y;
    float* __restrict wz = w.z;
    WR_IVDEP
    for (uint32_t i = 0; i < n; ++i) {  // w = w + (W_k - (0,0,1)) * i_k
      wx[i] = wx[i] + mx[i] * ik[i];
      wy[i] = wy[i] + my[i] * ik[i];
      wz[i] = wz[i] + (mz[i] - 1.0f) * ik[i];
    }
  }
  normalize_soa(w, n);
  switch (mode) {
    case Blend::whiteout:
      blend_soa<Blend::whiteout>(base, w, n);
      break;
    case Blend::rnm:
      blend_soa<Blend::rnm>(base, w, n);
      break;
    case Blend::udn:
      blend_soa<Blend::udn>(base, w, n);
      break;
    case Blend::partial_derivative:
      blend_soa<Blend::partial_derivative>(base, w, n);
      break;
    case Blend::linear:
      blend_soa<Blend::linear>(base, w, n);
      break;
  }
  if (out_green == Green::directx)
    for (uint32_t i = 0; i < n; ++i) w.y[i] = -w.y[i];
  encode_soa(w.x, n, out_max);
  encode_soa(w.y, n, out_max);
  encode_soa(w.z, n, out_max);
}

// i_k over a row: influence[k][x] = saturate(sum_r masks[r][x] * a[r][k]), summed in region order as
// influences() does (a zero weight adds nothing, so it is skipped).
WR_CLONES
void row_influences(float* const* influence, float* const* mask_rows, const float* a, size_t R, size_t K,
                    uint32_t W) {
  for (size_t k = 0; k < K; ++k) {
    float* __restrict ik = influence[k];
    std::fill(ik, ik + W, 0.0f);
    for (size_t r = 0; r < R; ++r) {
      const float w = a[r * K + k];
      if (w == 0.0f) continue;
      const float* __restrict m = mask_rows[4 * (r / 4) + r % 4];
      for (uint32_t x = 0; x < W; ++x) ik[x] += m[x] * w;
    }
    for (uint32_t x = 0; x < W; ++x) ik[x] = std::clamp(ik[x], 0.0f, 1.0f);
  }
}

// The columns where some influence is > 0, in order; returns their count. A vectorised count first:
// a row that is all active or all idle needs no list.
WR_CLONES
uint32_t active_columns(uint32_t* cols, float* __restrict any, float* const* influence, size_t K,
                        uint32_t W) {
  uint32_t count = 0;
  std::copy(influence[0], influence[0] + W, any);
  {
    for (size_t k = 1; k < K; ++k) {
      const float* __restrict ik = influence[k];
      for (uint32_t x = 0; x < W; ++x) any[x] = any[x] > ik[x] ? any[x] : ik[x];
    }
  }
  for (uint32_t x = 0; x < W; ++x) count += any[x] > 0.0f;
  if (count == W || count == 0) return count;
  uint32_t n = 0;
  for (uint32_t x = 0; x < W; ++x) {
    cols[n] = x;
    n += any[x] > 0.0f;
  }
  return n;
}

// n computed codes into consecutive texels of an output row.
template <class T, uint32_t kChannels>
void store_codes_as(T* __restrict row, float* const* codes, uint32_t n) {
  const float* __restrict r = codes[0];
  const float* __restrict g = codes[1];
  const float* __restrict b = codes[2];
  for (uint32_t i = 0; i < n; ++i) {
    row[kChannels * i] = T(r[i]);
    row[kChannels * i + 1] = T(g[i]);
    row[kChannels * i + 2] = T(b[i]);
  }
}
WR_CLONES
void store_codes(void* row, uint32_t bits, uint32_t channels, float* const* codes, uint32_t n) {
  if (bits == 8 && detail::simd_kernels_active()) {
    detail::store_codes8_avx2(static_cast<uint8_t*>(row), channels, codes[0], codes[1], codes[2], n);
  } else if (bits == 8) {
    if (channels == 3)
      store_codes_as<uint8_t, 3>(static_cast<uint8_t*>(row), codes, n);
    else
      store_codes_as<uint8_t, 4>(static_cast<uint8_t*>(row), codes, n);
  } else {
    if (channels == 3)
      store_codes_as<uint16_t, 3>(static_cast<uint16_t*>(row), codes, n);
    else
      store_codes_as<uint16_t, 4>(static_cast<uint16_t*>(row), codes, n);
  }
}

// Whether some v[i] > 0, for influences: in [0, 1] and never -0 (sums of non-negative products from
// +0), so a positive one is one with some bit set.
WR_CLONES
bool any_positive(const float* v, uint32_t n) {
  uint32_t bits = 0;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t b;
    std::memcpy(&b, v + i, 4);
    bits |= b;
  }
  return bits != 0;
}

template <Blend kBlend>
void composite_rows(const Job& job, size_t task, unsigned worker) {
  const OutputImage& out = *job.out;
  const CompositeDesc& d = *job.desc;
  const uint32_t W = out.width, H = out.height;
  const size_t K = job.maps, R = job.regions, M = d.masks.size();
  std::vector<float>& buf = (*job.scratch)[worker];
  const uint32_t chunk = std::min(W, kChunk);
  size_t next = 0;
  auto take = [&]() { return buf.data() + chunk * next++; };
  float* mask_ch[16];  // 4 x up to 4 mask textures are common; more go through `more`
  std::vector<float*> more;
  float** mask_rows = mask_ch;
  if (4 * M > 16) {
    more.resize(4 * M);
    mask_rows = more.data();
  }
  for (size_t i = 0; i < 4 * M; ++i) mask_rows[i] = take();
  std::vector<float*> influence(K), base(3), maps(3 * K), codes(3);
  for (auto& p : influence) p = take();
  for (auto& p : base) p = take();
  for (auto& p : maps) p = take();
  for (auto& p : codes) p = take();
  uint32_t* cols = (*job.columns)[worker].data();
  uint32_t* run_begin = cols + chunk + 8;  // the columns' runs (find_runs), chunk + 1 at most
  float* any_row = take();
  std::vector<Soa> map_soa(K);
  for (size_t k = 0; k < K; ++k) map_soa[k] = {maps[3 * k], maps[3 * k + 1], maps[3 * k + 2]};
  std::vector<uint32_t> live_channels(K);  // of the maps with some influence in a run, in map order
  std::vector<float*> live_influence(K);
  std::vector<uint32_t> map_channels(K);
  for (size_t k = 0; k < K; ++k) map_channels[k] = std::min<uint32_t>(3, d.maps[k].channels);

  const uint32_t out_max = out.bits == 8 ? 255 : 65535, base_max = d.base.bits == 8 ? 255 : 65535;
  const bool flip_green = d.input_green != d.output_green;
  const bool copy_rows = d.base.channels == out.channels && d.base.bits == out.bits && !flip_green;
  const uint32_t y_end = std::min<uint32_t>(H, uint32_t((task + 1) * job.rows_per_task));
  for (uint32_t y = uint32_t(task * job.rows_per_task); y < y_end; ++y) {
    const void* base_row = static_cast<const char*>(d.base.pixels) + size_t(y) * row_bytes_of(d.base);
    void* dst_row = static_cast<char*>(out.pixels) + size_t(y) * row_bytes_of(out);
    const size_t texel_bytes = size_t(out.channels) * out.bits / 8;
    // The base passes through first (the texels without influence keep it); the computed texels
    // overwrite it below.
    if (copy_rows) {
      std::memcpy(dst_row, base_row, size_t(W) * texel_bytes);
    } else {
      for (uint32_t x = 0; x < W; ++x) {
        for (uint32_t c = 0; c < 3 && d.base.channels >= 3; ++c) {
          uint32_t v = code_at(base_row, d.base.bits, d.base.channels, x, c);
          if (c == 1 && flip_green) v = base_max - v;
          put(dst_row, out.bits, size_t(x) * out.channels + c, rescale_code(v, base_max, out_max));
        }
        if (out.channels == 4)
          put(dst_row, out.bits, size_t(x) * 4 + 3,
              d.base.channels == 4 ? rescale_code(code_at(base_row, d.base.bits, 4, x, 3), base_max, out_max)
                                   : out_max);
      }
    }

    // The row a chunk of columns at a time, so that every scratch row stays in the first-level cache.
    for (uint32_t x0 = 0; x0 < W; x0 += chunk) {
      const uint32_t w = std::min(chunk, W - x0);
      // Influences: i_k = saturate(sum_r m_r a_{r,k}), one pass per region over the chunk, or
      // straight from the mask bytes where they are RGBA8 at the output's size.
      uint32_t active_count = 0;  // from the RGBA8 pass, which lists the active columns as it goes
      if (job.rgba8_masks) {
        const uint8_t* mask_bytes[detail::kMaxInfluenceMasks];
        for (size_t m = 0; m < M; ++m)
          mask_bytes[m] = static_cast<const uint8_t*>(d.masks[m].pixels) +
                          size_t(y) * row_bytes_of(d.masks[m]) + 4 * size_t(x0);
        active_count = detail::row_influences_rgba8_avx2(influence.data(), cols, mask_bytes, M,
                                                         d.map_weights.data(), R, K, w);
      } else if (M == 0) {
        for (size_t k = 0; k < K; ++k)
          std::fill(influence[k], influence[k] + w, std::clamp(d.map_weights[k], 0.0f, 1.0f));
      } else {
        for (size_t m = 0; m < M; ++m)
          sample(d.masks[m], (*job.mask_taps)[m], *job.tables, y, H, x0, w, d.masks[m].channels,
                 &mask_rows[4 * m]);
        row_influences(influence.data(), mask_rows, d.map_weights.data(), R, K, w);
      }

      // Texels with some influence are computed; the others keep the base as stored, which is the
      // animated wrinkles' blend(N, (0, 0, 1)) = N for every blend but `linear` (normalize(N + (0, 0,
      // 1)) leans N towards +Z). A linear blend, and a two-channel base (no stored z), compute every
      // texel.
      const bool every_texel = d.base.channels == 2 || d.blend == Blend::linear;
      const uint32_t n = every_texel       ? w
                         : job.rgba8_masks ? active_count
                                           : active_columns(cols, any_row, influence.data(), K, w);
      if (n == 0) continue;

      // The computed texels a run of consecutive columns at a time (the whole chunk if every texel
      // is computed).
      const Runs runs = n < w ? find_runs(run_begin, cols, n) : Runs{};
      for (uint32_t r = 0; r < (n < w ? runs.runs : 1); ++r) {
        const uint32_t c0 = n < w ? cols[runs.begin[r]] : 0,
                       length = n < w ? runs.begin[r + 1] - runs.begin[r] : n;
        if (y + kAhead < H)  // the maps' bytes for these columns kAhead rows further down
          for (size_t k = 0; k < K; ++k) {
            const ImageView& m = d.maps[k];
            if (m.width != W || m.height != H) continue;
            const size_t texel = size_t(m.channels) * m.bits / 8;
            const char* p = static_cast<const char*>(m.pixels) + size_t(y + kAhead) * row_bytes_of(m);
            for (size_t b = (x0 + c0) * texel; b < (x0 + c0 + length) * texel; b += 64)
              __builtin_prefetch(p + b);
          }
        sample(d.base, *job.base_taps, *job.tables, y, H, x0 + c0, length,
               std::min<uint32_t>(3, d.base.channels), base.data());
        // Only the maps with some influence in the run are read: a map whose influence is 0 adds
        // (W_k - (0, 0, 1)) * 0 = +-0 to each component of w, which leaves it as it was (w is never
        // -0), so skipping it changes no bit. A region stretches or compresses, so most texels have
        // one live map of the talk's two.
        size_t live = 0;
        for (size_t k = 0; k < K; ++k) {
          if (!any_positive(influence[k] + c0, length)) continue;
          sample(d.maps[k], (*job.map_taps)[k], *job.tables, y, H, x0 + c0, length, map_channels[k],
                 &maps[3 * live]);
          live_channels[live] = map_channels[k];
          live_influence[live] = influence[k] + c0;
          ++live;
        }
        shade(kBlend, length, live, d.base.channels, live_channels.data(), d.input_green, d.output_green,
              out_max, {base[0], base[1], base[2]}, map_soa.data(), live_influence.data(),
              {codes[0], codes[1], codes[2]});
        store_codes(static_cast<char*>(dst_row) + size_t(x0 + c0) * texel_bytes, out.bits, out.channels,
                    codes.data(), length);
      }
    }
  }
}

}  // namespace

namespace {

// The regions' weights (R x `maps`) and the masks that hold them: what does not fit, or nullptr.
const char* regions_mismatch(size_t maps, std::span<const ImageView> masks,
                             std::span<const float> map_weights) {
  if (map_weights.size() % maps != 0) return "map_weights must hold regions x maps values";
  const size_t regions = map_weights.size() / maps;
  if (regions == 0) return "no regions";
  for (float a : map_weights)
    if (!(a >= 0.0f && a <= 1.0f)) return "map weights must lie in [0, 1]";
  if (masks.empty()) return regions == 1 ? nullptr : "several regions need masks";
  if ((regions + 3) / 4 != masks.size()) return "the masks do not hold that many regions (4 a texture)";
  for (const ImageView& m : masks)
    if (!valid_view(m)) return "a mask is not a valid image";
  for (size_t r = 0; r < regions; ++r)
    if (masks[r / 4].channels <= r % 4) return "a region's mask channel is missing from its texture";
  return nullptr;
}

// What does not fit, or nullptr.
const char* mismatch(const CompositeDesc& d, const OutputImage& out) {
  if (!out.pixels || out.width == 0 || out.height == 0) return "the output image is empty";
  if (out.channels != 3 && out.channels != 4) return "the output must have 3 or 4 channels";
  if (out.bits != 8 && out.bits != 16) return "the output must be 8 or 16 bits per channel";
  if (!valid_view(d.base)) return "the base map is not a valid image";
  if (d.base.channels < 2) return "the base map needs 2, 3 or 4 channels";
  if (d.maps.empty()) return "no wrinkle maps";
  for (const ImageView& m : d.maps) {
    if (!valid_view(m)) return "a wrinkle map is not a valid image";
    if (m.channels < 2) return "a wrinkle map needs 2, 3 or 4 channels";
  }
  if (d.base.width != out.width || d.base.height != out.height)
    return "the output must have the base map's size";
  return regions_mismatch(d.maps.size(), d.masks, d.map_weights);
}

}  // namespace

Status validate(const CompositeDesc& desc, const OutputImage& out) {
  if (const char* problem = mismatch(desc, out)) return Status::failure(Result::invalid_argument, problem);
  return {};
}

namespace {
// Whether the influences can be read straight from the mask bytes (row_influences_rgba8_avx2).
bool rgba8_masks(const CompositeDesc& d, const OutputImage& out) {
  if (!detail::simd_kernels_active() || d.masks.empty() || d.masks.size() > detail::kMaxInfluenceMasks ||
      d.maps.size() > detail::kMaxInfluenceMaps)
    return false;
  for (const ImageView& m : d.masks)
    if (m.bits != 8 || m.channels != 4 || m.width != out.width || m.height != out.height) return false;
  return true;
}
}  // namespace

void composite(const OutputImage& out, const CompositeDesc& desc, ThreadPool* pool) {
  if (const char* problem = mismatch(desc, out)) detail::contract_failed(__func__, problem);
  const size_t K = desc.maps.size();
  const Taps base_taps = make_taps(desc.base.width, out.width);
  std::vector<Taps> map_taps, mask_taps;
  for (const ImageView& m : desc.maps) map_taps.push_back(make_taps(m.width, out.width));
  for (const ImageView& m : desc.masks) mask_taps.push_back(make_taps(m.width, out.width));
  const unsigned workers = pool ? pool->size() : 1;
  bool need16 = desc.base.bits == 16;
  for (const ImageView& m : desc.maps) need16 |= m.bits == 16;
  for (const ImageView& m : desc.masks) need16 |= m.bits == 16;
  const CodeTables tables(need16);
  std::vector<std::vector<float>> scratch(
      workers, std::vector<float>(scratch_rows(K, desc.masks.size()) * std::min(out.width, kChunk)));
  std::vector<std::vector<uint32_t>> columns(
      workers, std::vector<uint32_t>(2 * size_t(std::min(out.width, kChunk)) + 9));
  Job job{
      &out,     &desc, desc.map_weights.size() / K, K, &base_taps, &map_taps, &mask_taps, &tables, &scratch,
      &columns, 8,     rgba8_masks(desc, out)};
  const size_t tasks = (out.height + job.rows_per_task - 1) / job.rows_per_task;
  auto run = [&](auto fn) {
    auto task = [&](size_t t, unsigned w) { fn(job, t, w); };
    if (pool)
      pool->run(tasks, task);
    else
      for (size_t t = 0; t < tasks; ++t) task(t, 0);
  };
  switch (desc.blend) {
    case Blend::whiteout:
      run(composite_rows<Blend::whiteout>);
      break;
    case Blend::rnm:
      run(composite_rows<Blend::rnm>);
      break;
    case Blend::udn:
      run(composite_rows<Blend::udn>);
      break;
    case Blend::partial_derivative:
      run(composite_rows<Blend::partial_derivative>);
      break;
    case Blend::linear:
      run(composite_rows<Blend::linear>);
      break;
  }
}

namespace {

const char* layer_mismatch(const LayerDesc& d, const OutputImage& out) {
  if (!out.pixels || out.width == 0 || out.height == 0) return "the output image is empty";
  if (!valid_view(d.base)) return "the base layer is not a valid image";
  if (out.channels != d.base.channels) return "the output must have the base layer's channels";
  if (out.bits != 8 && out.bits != 16) return "the output must be 8 or 16 bits per channel";
  if (d.base.width != out.width || d.base.height != out.height)
    return "the output must have the base layer's size";
  if (d.variants.empty()) return "no maps";
  for (const ImageView& v : d.variants) {
    if (!v.pixels) continue;
    if (!valid_view(v)) return "a layer variant is not a valid image";
    if (v.channels != d.base.channels) return "a layer variant must have the base layer's channels";
  }
  return regions_mismatch(d.variants.size(), d.masks, d.map_weights);
}

}  // namespace

Status validate_layer(const LayerDesc& desc, const OutputImage& out) {
  if (const char* problem = layer_mismatch(desc, out))
    return Status::failure(Result::invalid_argument, problem);
  return {};
}

void composite_layer(const OutputImage& out, const LayerDesc& d, ThreadPool* pool) {
  if (const char* problem = layer_mismatch(d, out)) detail::contract_failed(__func__, problem);
  const size_t K = d.variants.size(), R = d.map_weights.size() / K, M = d.masks.size(), C = d.base.channels;
  const uint32_t W = out.width, H = out.height;
  const Taps base_taps = make_taps(d.base.width, W);
  std::vector<Taps> variant_taps, mask_taps;
  for (const ImageView& v : d.variants) variant_taps.push_back(make_taps(v.pixels ? v.width : 1, W));
  for (const ImageView& m : d.masks) mask_taps.push_back(make_taps(m.width, W));
  bool need16 = d.base.bits == 16;
  for (const ImageView& v : d.variants) need16 |= v.pixels && v.bits == 16;
  for (const ImageView& m : d.masks) need16 |= m.bits == 16;
  const CodeTables tables(need16);
  const float out_max = float(out.bits == 8 ? 255 : 65535);
  auto rows = [&](size_t y_begin, size_t y_end) {
    // Row scratch: 4 per mask, K influences, C base channels, C variant channels.
    std::vector<float> buf(size_t(W) * (4 * M + K + 2 * C));
    size_t next = 0;
    auto take = [&]() { return buf.data() + W * next++; };
    std::vector<float*> mask_rows(4 * M), influence(K), base(C), variant(C);
    for (float*& p : mask_rows) p = take();
    for (float*& p : influence) p = take();
    for (float*& p : base) p = take();
    for (float*& p : variant) p = take();
    std::vector<float> value(size_t(W) * C);
    for (size_t y = y_begin; y < y_end; ++y) {
      for (size_t m = 0; m < M; ++m)
        sample(d.masks[m], mask_taps[m], tables, uint32_t(y), H, 0, W, d.masks[m].channels,
               &mask_rows[4 * m]);
      if (M == 0) {
        for (size_t k = 0; k < K; ++k)
          std::fill(influence[k], influence[k] + W, std::clamp(d.map_weights[k], 0.0f, 1.0f));
      } else {
        row_influences(influence.data(), mask_rows.data(), d.map_weights.data(), R, K, W);
      }
      sample(d.base, base_taps, tables, uint32_t(y), H, 0, W, uint32_t(C), base.data());
      for (size_t c = 0; c < C; ++c)
        for (uint32_t x = 0; x < W; ++x) value[x * C + c] = base[c][x];
      for (size_t k = 0; k < K; ++k) {
        if (!d.variants[k].pixels) continue;
        sample(d.variants[k], variant_taps[k], tables, uint32_t(y), H, 0, W, uint32_t(C), variant.data());
        for (size_t c = 0; c < C; ++c)
          for (uint32_t x = 0; x < W; ++x) value[x * C + c] += influence[k][x] * (variant[c][x] - base[c][x]);
      }
      char* row =
          static_cast<char*>(out.pixels) + y * (out.row_bytes ? out.row_bytes : size_t(W) * C * out.bits / 8);
      for (size_t i = 0; i < value.size(); ++i) {
        const uint32_t code = uint32_t(std::lround(std::clamp(value[i], 0.0f, 1.0f) * out_max));
        if (out.bits == 8)
          reinterpret_cast<uint8_t*>(row)[i] = uint8_t(code);
        else
          reinterpret_cast<uint16_t*>(row)[i] = uint16_t(code);
      }
    }
  };
  const size_t rows_per_task = 8, tasks = (H + rows_per_task - 1) / rows_per_task;
  auto task = [&](size_t t, unsigned) {
    rows(t * rows_per_task, std::min<size_t>(H, (t + 1) * rows_per_task));
  };
  if (pool)
    pool->run(tasks, task);
  else
    for (size_t t = 0; t < tasks; ++t) task(t, 0);
}

}  // namespace wr
