// The per-frame kernels (src/core/kernels.cpp): the AVX2 and the portable versions give the same bits,
// through the whole frame (compute_weights), so the CPU a result was computed on never shows.
#include "kernels.h"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <random>

#include "test_mesh.h"
#include "wrinkles/procedural.h"
#include "wrinkles/weights.h"

namespace wr {
namespace {

using test::build;
using test::weigh;

// The AVX2 kernels and the portable ones must give the same bits (same IEEE operations in the same
// order, no FMA), on a frame with degenerate faces, a NaN (the exact re-divided path) and odd strides.
TEST(Kernels, SimdEqualsPortableBitForBit) {
  if (!detail::cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  TubeMesh tube = make_tube({.rings = 90, .segments = 37});
  std::vector<float> deformed(tube.positions.size());
  bend_tube(deformed.data(), tube, 75.0f);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> jitter(-0.01f, 0.01f);
  for (float& x : deformed) x += jitter(rng);
  std::vector<uint32_t> indices = tube.indices;
  indices.insert(indices.end(), {0, 0, 5, 7, 8, 7});  // degenerate faces
  for (const auto& [mode, name] : kSmoothingNames) {
    const Topology t = build(indices, tube.positions, {.smoothing = mode, .block_faces = 999});
    for (bool with_nan : {false, true}) {
      std::vector<float> d = deformed;
      if (with_nan) d[3 * 100 + 1] = std::numeric_limits<float>::quiet_NaN();
      std::vector<float> bias(2 * t.vertex_count());
      for (size_t i = 0; i < bias.size(); ++i) bias[i] = 0.013f * float(i % 29) - 0.2f;
      for (const auto& [bias_stride, precision] :
           {std::pair{size_t(0), Precision::exact}, std::pair{size_t(8), Precision::exact},
            std::pair{size_t(0), Precision::compact}, std::pair{size_t(8), Precision::compact}}) {
        const WeightParams params{.gain_stretch = 0.7f,
                                  .gain_compress = 1.3f,
                                  .bias = bias.data(),
                                  .bias_stride = bias_stride,
                                  .precision = precision};
        const auto simd = weigh(t, d, params, 2);
        const bool previous = detail::use_simd_kernels(false);
        const auto portable = weigh(t, d, params, 2);
        detail::use_simd_kernels(previous);
        ASSERT_EQ(0,
                  std::memcmp(simd.vertex.data(), portable.vertex.data(), simd.vertex.size() * sizeof(float)))
            << name << (with_nan ? " with NaN" : "") << " bias stride " << bias_stride
            << (precision == Precision::compact ? " compact" : "");
        ASSERT_EQ(0, std::memcmp(simd.face.data(), portable.face.data(), simd.face.size() * sizeof(float)));
        EXPECT_EQ(simd.stats.skipped_faces, portable.stats.skipped_faces);
      }
    }
  }
}

// The layout's derived fast paths (topology.h): a block whose vertices span fewer than 65536 ids
// reads 16-bit corner offsets, a block whose gather rows fit 16-face windows reads them with
// permutes, and a frame without bias writes a narrow block's weights through 16-bit offsets. Each
// must give the bits of the way around it (the portable kernel, in both precisions; a bias of zeros),
// and so must the blocks that take neither (a shuffled mesh: wide vertex ranges, scattered rows); a
// stride other than 12 bytes takes the run-time-stride kernel. Checked on the generated sleeve, the same sleeve shuffled, and the sleeve
// padded out so that some blocks straddle more than 65536 vertex ids.
TEST(Kernels, NarrowWideWindowedAndScatteredBlocksAllGiveThePortableBits) {
  if (!detail::cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  struct Case {
    std::vector<uint32_t> indices;
    std::vector<float> rest, deformed;
  };
  auto bent = [](const TubeMesh& tube) {
    Case c{tube.indices, tube.positions, std::vector<float>(tube.positions.size())};
    bend_tube(c.deformed.data(), tube, 70.0f);
    return c;
  };
  const TubeMesh ordered = make_tube({.rings = 120, .segments = 61});
  TubeMesh shuffled = ordered;
  shuffle_tube(shuffled, 5);
  // The ordered sleeve with 70000 unused vertices between its two halves: the blocks that use both
  // halves are wide, the others narrow.
  Case padded = bent(ordered);
  const uint32_t half = uint32_t(ordered.vertex_count() / 2), gap = 70000;
  padded.rest.insert(padded.rest.begin() + 3 * size_t(half), 3 * size_t(gap), 0.0f);
  padded.deformed.insert(padded.deformed.begin() + 3 * size_t(half), 3 * size_t(gap), 0.0f);
  for (uint32_t& v : padded.indices) v += v >= half ? gap : 0;
  size_t narrow = 0, wide = 0, windowed = 0, scattered = 0, narrow_finish = 0;
  for (const Case& c : {bent(ordered), bent(shuffled), padded}) {
    const std::vector<float>& deformed = c.deformed;
    const Topology t = build(c.indices, c.rest, {.block_faces = 1500});
    const FrameLayout& L = t.layout();
    for (size_t b = 0; b < L.blocks.size(); ++b) {
      (L.block_vertex_base[b] == FrameLayout::kWideBlock ? wide : narrow) += 1;
      (L.windowed_block[b] ? windowed : scattered) += 1;
      narrow_finish += L.narrow_finish[b];
    }
    // A frame without bias writes narrow blocks' weights through 16-bit offsets; a bias of zeros
    // takes the 32-bit ids and must give the same bits.
    {
      const std::vector<float> zeros(t.vertex_count(), 0.0f);
      const auto plain = weigh(t, deformed, {}, 2);
      const auto zero_bias = weigh(t, deformed, {.bias = zeros.data()}, 2);
      ASSERT_EQ(
          0, std::memcmp(plain.vertex.data(), zero_bias.vertex.data(), plain.vertex.size() * sizeof(float)));
    }
    for (size_t stride : {size_t(0), size_t(16)}) {
      std::vector<float> d = deformed;
      if (stride == 16) {
        d.assign(4 * t.vertex_count(), 9.0f);
        for (size_t v = 0; v < t.vertex_count(); ++v)
          for (int k = 0; k < 3; ++k) d[4 * v + k] = deformed[3 * v + k];
      }
      for (Precision precision : {Precision::exact, Precision::compact}) {
        const WeightParams params{.precision = precision};
        const auto simd = weigh(t, d, params, 2, stride);
        const bool previous = detail::use_simd_kernels(false);
        const auto portable = weigh(t, d, params, 1, stride);
        detail::use_simd_kernels(previous);
        ASSERT_EQ(0,
                  std::memcmp(simd.vertex.data(), portable.vertex.data(), simd.vertex.size() * sizeof(float)))
            << "stride " << stride << " precision " << int(precision);
        ASSERT_EQ(0, std::memcmp(simd.face.data(), portable.face.data(), simd.face.size() * sizeof(float)))
            << "stride " << stride << " precision " << int(precision);
      }
    }
  }
  // Every kind of block was met (else this test would check less than it says).
  EXPECT_GT(narrow, 0u);
  EXPECT_GT(wide, 0u);
  EXPECT_GT(windowed, 0u);
  EXPECT_GT(scattered, 0u);
  EXPECT_GT(narrow_finish, 0u);
  EXPECT_LT(narrow_finish, narrow + wide);
}

// The composite's texel fetch: every 8-bit code c as the float c / 255.0f, the same bits as the
// division, both through the row unpack (3 and 4 channels) and through the RGBA8 influence pass
// (one region of weight 1, so the influence is the mask value itself). All 256 codes, in every lane.
TEST(Kernels, EveryEightBitCodeFetchesAsItsQuotient) {
  if (!detail::cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  const uint32_t W = 256 + 13;  // every code in every lane position, and the scalar tails
  for (uint32_t channels : {3u, 4u}) {
    std::vector<uint8_t> row(size_t(W) * channels);
    for (size_t i = 0; i < row.size(); ++i) row[i] = uint8_t((i * 5 + i / channels) % 256);
    std::vector<float> c0(W), c1(W), c2(W), c3(W);
    float* dst[4] = {c0.data(), c1.data(), c2.data(), c3.data()};
    detail::unpack_row8_avx2(row.data(), channels, channels, W, dst);
    for (uint32_t x = 0; x < W; ++x)
      for (uint32_t c = 0; c < channels; ++c)
        ASSERT_EQ(dst[c][x], float(row[size_t(x) * channels + c]) / 255.0f)
            << "code " << int(row[x * channels + c]);
  }
  std::vector<uint8_t> mask(4 * size_t(W));
  for (uint32_t x = 0; x < W; ++x)
    for (uint32_t c = 0; c < 4; ++c) mask[4 * x + c] = uint8_t((x + 64 * c) % 256);
  for (uint32_t region = 0; region < 4; ++region) {
    float a[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    a[region] = 1.0f;  // K = 1
    std::vector<float> influence(W);
    std::vector<uint32_t> cols(W + 8);
    float* rows[1] = {influence.data()};
    const uint8_t* masks[1] = {mask.data()};
    const uint32_t n = detail::row_influences_rgba8_avx2(rows, cols.data(), masks, 1, a, 4, 1, W);
    uint32_t expected_n = 0;
    for (uint32_t x = 0; x < W; ++x) {
      const uint8_t code = mask[4 * x + region];
      ASSERT_EQ(influence[x], float(code) / 255.0f) << "code " << int(code);
      if (code != 0) {
        ASSERT_EQ(cols[expected_n++], x);
      }
    }
    EXPECT_EQ(n, expected_n);
  }
}

}  // namespace
}  // namespace wr
