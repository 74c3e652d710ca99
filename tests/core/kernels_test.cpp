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
      for (size_t bias_stride : {size_t(0), size_t(8)}) {
        const WeightParams params{.gain_stretch = 0.7f, .gain_compress = 1.3f, .bias = bias.data(), .bias_stride = bias_stride};
        const auto simd = weigh(t, d, params, 2);
        const bool previous = detail::use_simd_kernels(false);
        const auto portable = weigh(t, d, params, 2);
        detail::use_simd_kernels(previous);
        ASSERT_EQ(0, std::memcmp(simd.vertex.data(), portable.vertex.data(), simd.vertex.size() * sizeof(float)))
            << name << (with_nan ? " with NaN" : "") << " bias stride " << bias_stride;
        ASSERT_EQ(0, std::memcmp(simd.face.data(), portable.face.data(), simd.face.size() * sizeof(float)));
        EXPECT_EQ(simd.stats.skipped_faces, portable.stats.skipped_faces);
      }
    }
  }
}

}  // namespace
}  // namespace wr
