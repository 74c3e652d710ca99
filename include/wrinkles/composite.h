// Baking the animated-wrinkle normal map on the CPU: for each output texel,
// n = blend(N, w) with w the masked, weighted mix of the wrinkle maps. This is what
// `wrinkles composite` runs; a renderer does the same per pixel in GLSL (shaders/wrinkles.glsl).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "wrinkles/blend.h"
#include "wrinkles/normal_map.h"
#include "wrinkles/status.h"
#include "wrinkles/thread_pool.h"

namespace wr {

// A caller-owned image: interleaved channels, 8-bit or 16-bit (native-endian uint16) unsigned codes.
struct ImageView {
  const void* pixels = nullptr;
  uint32_t width = 0, height = 0;
  uint32_t channels = 0;  // 1..4
  uint32_t bits = 8;      // 8 or 16
  size_t row_bytes = 0;   // 0 = packed (width * channels * bits / 8)
};

struct OutputImage {
  void* pixels = nullptr;
  uint32_t width = 0, height = 0;
  uint32_t channels = 3;  // 3 (RGB) or 4 (RGBA: alpha copied from the base, or opaque)
  uint32_t bits = 8;      // 8 or 16
  size_t row_bytes = 0;   // 0 = packed
};

struct CompositeDesc {
  ImageView base;                      // the base normal map: 2 (x, y; z rebuilt), 3 or 4 channels
  std::span<const ImageView> maps;     // K wrinkle maps (the talk: {stretch, compress}), same layouts
  std::span<const ImageView> masks;    // region r is masks[r / 4], channel r % 4; empty = one region
                                       // whose mask is 1 everywhere
  std::span<const float> map_weights;  // R x K unsigned weights a_{r,k} in [0, 1], row-major
  Blend blend = Blend::whiteout;
  Green input_green = Green::opengl;  // convention of the base and wrinkle maps
  Green output_green = Green::opengl;
};

// Ok when desc and out fit together, else Result::invalid_argument and what does not, e.g. "several
// regions need masks". Checked by the tool before compositing; composite() stops the program with the message if it fails (a caller mistake).
Status validate(const CompositeDesc& desc, const OutputImage& out);

// Writes every texel of `out`. All inputs are sampled bilinearly (clamp to edge) in UV at the output
// texel centres, u = (x + 0.5) / width, so masks and wrinkle maps may have other resolutions than the
// output; at equal resolution the sample is the texel itself. Normal maps are filtered as stored codes
// and then decoded (as a GPU's linear filtering does). Every texel is the documented
// blend(N, w); where every influence is exactly 0, w = (0, 0, 1) and the whiteout, RNM, UDN and
// partial-derivative blends return N itself, so there the base texel is passed through as stored (its
// green flipped or its depth rescaled if the output asks) and compositing with zero weights returns
// the base map unchanged. The linear blend's normalize(N + (0, 0, 1)) is not N: it computes every
// texel. Multi-threaded over rows with `pool`.
void composite(const OutputImage& out, const CompositeDesc& desc, ThreadPool* pool = nullptr);

// A colour (albedo) or occlusion layer blended with the same influences as the normals:
// out = clamp(base + sum_k i_k (V_k - base)) per channel, in the stored values (code / max), where
// V_k is map k's variant of the layer. A map without a variant (pixels == nullptr) contributes
// nothing (its variant is the base itself).
struct LayerDesc {
  ImageView base;                       // 1 to 4 channels; the output has the same channels
  std::span<const ImageView> variants;  // one per map (K, as CompositeDesc::maps): each with the
                                        // base's channel count, or pixels == nullptr
  std::span<const ImageView> masks;     // as CompositeDesc::masks
  std::span<const float> map_weights;   // as CompositeDesc::map_weights (R x K)
};

// Ok when desc and out fit together (out: the base's size and channel count, 8 or 16 bits), else
// Result::invalid_argument and what does not.
Status validate_layer(const LayerDesc& desc, const OutputImage& out);

// Writes every texel of `out`; sampling as composite() (bilinear at the texel centres, clamp to
// edge). Where every influence is 0 the output is the base's sample.
void composite_layer(const OutputImage& out, const LayerDesc& desc, ThreadPool* pool = nullptr);

}  // namespace wr
