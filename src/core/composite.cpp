// The CPU bake of animated wrinkles: SPEC.md section 2, row by row. Each row first samples every input
// into per-channel float rows (c = code / max), then runs the per-texel math of masks.h, blend.h and
// normal_map.h over the row.
#include "wrinkles/composite.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <vector>

#include "wrinkles/masks.h"

namespace wr {
namespace {

size_t row_bytes_of(const ImageView& v) { return v.row_bytes ? v.row_bytes : size_t(v.width) * v.channels * v.bits / 8; }
size_t row_bytes_of(const OutputImage& v) { return v.row_bytes ? v.row_bytes : size_t(v.width) * v.channels * v.bits / 8; }

bool valid_view(const ImageView& v) {
  return v.pixels && v.width > 0 && v.height > 0 && v.channels >= 1 && v.channels <= 4 && (v.bits == 8 || v.bits == 16) &&
         row_bytes_of(v) >= size_t(v.width) * v.channels * v.bits / 8;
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
  t.x0.resize(target), t.x1.resize(target), t.f.resize(target);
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
inline float code_at(const void* row, uint32_t bits, uint32_t channels, uint32_t x, uint32_t c) {
  return bits == 8 ? float(static_cast<const uint8_t*>(row)[size_t(x) * channels + c])
                   : float(static_cast<const uint16_t*>(row)[size_t(x) * channels + c]);
}

// Samples `count` channels of `img` along output row y into dst[c][0..width), as code / max.
void sample_row(const ImageView& img, const Taps& taps, uint32_t y, uint32_t out_height, uint32_t width,
                uint32_t count, float* const* dst) {
  const float max = float(img.bits == 8 ? 255 : 65535);  // c = code / max, as SPEC writes it
  const char* base = static_cast<const char*>(img.pixels);
  const size_t stride = row_bytes_of(img);
  uint32_t y0 = y, y1 = y;
  float fy = 0.0f;
  if (img.height != out_height) {
    const double s = (double(y) + 0.5) * double(img.height) / double(out_height) - 0.5;
    const double fl = std::floor(s);
    fy = float(s - fl);
    y0 = uint32_t(std::clamp<int64_t>(int64_t(fl), 0, img.height - 1));
    y1 = uint32_t(std::clamp<int64_t>(int64_t(fl) + 1, 0, img.height - 1));
  }
  const void* r0 = base + y0 * stride;
  const void* r1 = base + y1 * stride;
  for (uint32_t c = 0; c < count; ++c) {
    float* out = dst[c];
    if (taps.identity && fy == 0.0f) {
      if (img.bits == 8) {
        const uint8_t* p = static_cast<const uint8_t*>(r0) + c;
        for (uint32_t x = 0; x < width; ++x) out[x] = float(p[size_t(x) * img.channels]) / max;
      } else {
        const uint16_t* p = static_cast<const uint16_t*>(r0) + c;
        for (uint32_t x = 0; x < width; ++x) out[x] = float(p[size_t(x) * img.channels]) / max;
      }
      continue;
    }
    for (uint32_t x = 0; x < width; ++x) {
      const uint32_t x0 = taps.identity ? x : taps.x0[x], x1 = taps.identity ? x : taps.x1[x];
      const float fx = taps.identity ? 0.0f : taps.f[x];
      const float a = code_at(r0, img.bits, img.channels, x0, c), b = code_at(r0, img.bits, img.channels, x1, c);
      const float d = code_at(r1, img.bits, img.channels, x0, c), e = code_at(r1, img.bits, img.channels, x1, c);
      const float top = a + (b - a) * fx, bottom = d + (e - d) * fx;
      out[x] = (top + (bottom - top) * fy) / max;
    }
  }
}

// A code at one depth as the nearest code at another (8 -> 16 is exact: c * 257).
inline uint32_t rescale_code(uint32_t v, uint32_t from_max, uint32_t to_max) {
  if (from_max == to_max) return v;
  return to_max > from_max ? v * 257u : (v * 255u + 32767u) / 65535u;
}

inline Vec3 decode(const float* const* ch, uint32_t channels, uint32_t x, Green green) {
  return channels == 2 ? decode_normal_xy(ch[0][x], ch[1][x], green) : decode_normal(ch[0][x], ch[1][x], ch[2][x], green);
}

struct Job {
  const OutputImage* out;
  const CompositeDesc* desc;
  size_t regions, maps;
  const Taps* base_taps;
  const std::vector<Taps>* map_taps;
  const std::vector<Taps>* mask_taps;
  std::vector<std::vector<float>>* scratch;  // per worker
  uint32_t rows_per_task;
};

// Row scratch layout (floats, each `width` long): base 4 channels, each map 3, each mask 4, then K
// influence rows.
size_t scratch_rows(size_t maps, size_t masks) { return 4 + 3 * maps + 4 * masks + maps; }

template <Blend kBlend>
void composite_rows(const Job& job, size_t task, unsigned worker) {
  const OutputImage& out = *job.out;
  const CompositeDesc& d = *job.desc;
  const uint32_t W = out.width, H = out.height;
  const size_t K = job.maps, R = job.regions;
  std::vector<float>& buf = (*job.scratch)[worker];
  auto row = [&](size_t i) { return buf.data() + i * W; };
  float* base_ch[4] = {row(0), row(1), row(2), row(3)};
  std::vector<float*> map_ch(3 * K), mask_ch(4 * d.masks.size()), influence(K);
  for (size_t i = 0; i < map_ch.size(); ++i) map_ch[i] = row(4 + i);
  for (size_t i = 0; i < mask_ch.size(); ++i) mask_ch[i] = row(4 + 3 * K + i);
  for (size_t k = 0; k < K; ++k) influence[k] = row(4 + 3 * K + 4 * d.masks.size() + k);

  const uint32_t out_max = out.bits == 8 ? 255 : 65535, base_max = d.base.bits == 8 ? 255 : 65535;
  const bool pass_through = d.base.channels >= 3;  // a two-channel base must have z rebuilt
  const bool flip_green = d.input_green != d.output_green;
  const uint32_t y_end = std::min<uint32_t>(H, uint32_t((task + 1) * job.rows_per_task));
  std::vector<Vec3> wk(K);
  for (uint32_t y = uint32_t(task * job.rows_per_task); y < y_end; ++y) {
    sample_row(d.base, *job.base_taps, y, H, W, d.base.channels, base_ch);
    for (size_t k = 0; k < K; ++k)
      sample_row(d.maps[k], (*job.map_taps)[k], y, H, W, std::min<uint32_t>(3, d.maps[k].channels), &map_ch[3 * k]);
    for (size_t m = 0; m < d.masks.size(); ++m)
      sample_row(d.masks[m], (*job.mask_taps)[m], y, H, W, d.masks[m].channels, &mask_ch[4 * m]);

    // Influences: i_k = saturate(sum_r m_r a_{r,k}), one pass per region over the row.
    for (size_t k = 0; k < K; ++k) {
      float* __restrict ik = influence[k];
      if (d.masks.empty()) {
        std::fill(ik, ik + W, std::clamp(d.map_weights[k], 0.0f, 1.0f));
        continue;
      }
      std::fill(ik, ik + W, 0.0f);
      for (size_t r = 0; r < R; ++r) {
        const float a = d.map_weights[r * K + k];
        if (a == 0.0f) continue;
        const float* __restrict m = mask_ch[4 * (r / 4) + r % 4];
        for (uint32_t x = 0; x < W; ++x) ik[x] += m[x] * a;
      }
      for (uint32_t x = 0; x < W; ++x) ik[x] = std::clamp(ik[x], 0.0f, 1.0f);
    }

    // Per texel: decode, wrinkle normal, blend, encode (or pass the base through).
    char* dst_row = static_cast<char*>(out.pixels) + size_t(y) * row_bytes_of(out);
    const void* base_row = static_cast<const char*>(d.base.pixels) + size_t(y) * row_bytes_of(d.base);
    for (uint32_t x = 0; x < W; ++x) {
      bool any = false;
      for (size_t k = 0; k < K; ++k) any |= influence[k][x] > 0.0f;
      uint32_t code[4];
      if (!any && pass_through) {  // the base has the output's size (validate)
        for (uint32_t c = 0; c < 3; ++c) {
          uint32_t v = uint32_t(code_at(base_row, d.base.bits, d.base.channels, x, c));
          if (c == 1 && flip_green) v = base_max - v;
          code[c] = rescale_code(v, base_max, out_max);
        }
      } else {
        const Vec3 n_base = decode(base_ch, d.base.channels, x, d.input_green);
        for (size_t k = 0; k < K; ++k) {
          const float* const* ch = &map_ch[3 * k];
          wk[k] = d.maps[k].channels == 2 ? decode_normal_xy(ch[0][x], ch[1][x], d.input_green)
                                          : decode_normal(ch[0][x], ch[1][x], ch[2][x], d.input_green);
        }
        float ik[8];
        Vec3 w{0.0f, 0.0f, 1.0f};
        if (K <= 8) {
          for (size_t k = 0; k < K; ++k) ik[k] = influence[k][x];
          w = wrinkle_normal(ik, wk.data(), K);
        } else {
          for (size_t k = 0; k < K; ++k) w = w + Vec3{wk[k].x, wk[k].y, wk[k].z - 1.0f} * influence[k][x];
          w = normalize_or_up(w);
        }
        encode_normal(blend(kBlend, n_base, w), out_max, code, d.output_green);
      }
      if (out.channels == 4) {
        if (d.base.channels == 4) {
          code[3] = rescale_code(uint32_t(code_at(base_row, d.base.bits, d.base.channels, x, 3)), base_max, out_max);
        } else {
          code[3] = out_max;  // opaque
        }
      }
      for (uint32_t c = 0; c < out.channels; ++c) {
        if (out.bits == 8) reinterpret_cast<uint8_t*>(dst_row)[size_t(x) * out.channels + c] = uint8_t(code[c]);
        else reinterpret_cast<uint16_t*>(dst_row)[size_t(x) * out.channels + c] = uint16_t(code[c]);
      }
    }
  }
}

}  // namespace

const char* validate(const CompositeDesc& d, const OutputImage& out) {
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
  if (d.base.width != out.width || d.base.height != out.height) return "the output must have the base map's size";
  if (d.map_weights.size() % d.maps.size() != 0) return "map_weights must hold regions x maps values";
  const size_t regions = d.map_weights.size() / d.maps.size();
  if (regions == 0) return "no regions";
  for (float a : d.map_weights)
    if (!(a >= 0.0f && a <= 1.0f)) return "map weights must lie in [0, 1]";
  if (d.masks.empty()) return regions == 1 ? nullptr : "several regions need masks";
  if ((regions + 3) / 4 != d.masks.size()) return "the masks do not hold that many regions (4 a texture)";
  for (const ImageView& m : d.masks)
    if (!valid_view(m)) return "a mask is not a valid image";
  for (size_t r = 0; r < regions; ++r)
    if (d.masks[r / 4].channels <= r % 4) return "a region's mask channel is missing from its texture";
  return nullptr;
}

void composite(const OutputImage& out, const CompositeDesc& desc, ThreadPool* pool) {
  assert(validate(desc, out) == nullptr);
  const size_t K = desc.maps.size();
  const Taps base_taps = make_taps(desc.base.width, out.width);
  std::vector<Taps> map_taps, mask_taps;
  for (const ImageView& m : desc.maps) map_taps.push_back(make_taps(m.width, out.width));
  for (const ImageView& m : desc.masks) mask_taps.push_back(make_taps(m.width, out.width));
  const unsigned workers = pool ? pool->size() : 1;
  std::vector<std::vector<float>> scratch(workers, std::vector<float>(scratch_rows(K, desc.masks.size()) * out.width));
  Job job{&out, &desc, desc.map_weights.size() / K, K, &base_taps, &map_taps, &mask_taps, &scratch, 8};
  const size_t tasks = (out.height + job.rows_per_task - 1) / job.rows_per_task;
  auto run = [&](auto fn) {
    auto task = [&](size_t t, unsigned w) { fn(job, t, w); };
    if (pool) pool->run(tasks, task);
    else for (size_t t = 0; t < tasks; ++t) task(t, 0);
  };
  switch (desc.blend) {
    case Blend::whiteout: run(composite_rows<Blend::whiteout>); break;
    case Blend::rnm: run(composite_rows<Blend::rnm>); break;
    case Blend::udn: run(composite_rows<Blend::udn>); break;
    case Blend::partial_derivative: run(composite_rows<Blend::partial_derivative>); break;
    case Blend::linear: run(composite_rows<Blend::linear>); break;
  }
}

}  // namespace wr
