#include "wrinkles/composite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "wrinkles/masks.h"

namespace wr {
namespace {

struct Img {
  uint32_t width, height, channels, bits;
  std::vector<uint16_t> codes;  // one per channel value; stored below as 8 or 16 bit
  std::vector<uint8_t> bytes;
  ImageView view() {
    bytes.resize(codes.size() * bits / 8);
    for (size_t i = 0; i < codes.size(); ++i) {
      if (bits == 8)
        bytes[i] = uint8_t(codes[i]);
      else
        reinterpret_cast<uint16_t*>(bytes.data())[i] = codes[i];
    }
    return {bytes.data(), width, height, channels, bits, 0};
  }
};

// A normal map whose texels encode unit normals (as a baker writes them), with a little structure.
Img normal_map(uint32_t w, uint32_t h, uint32_t channels, unsigned seed, uint32_t bits = 8,
               float tilt = 0.6f) {
  Img img{w, h, channels, bits, {}, {}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-tilt, tilt);
  const uint32_t max = bits == 8 ? 255 : 65535;
  for (uint32_t i = 0; i < w * h; ++i) {
    const Vec3 n = normalize_or_up({u(rng), u(rng), 1.0f});
    uint32_t c[3];
    encode_normal(n, max, c);
    for (uint32_t k = 0; k < channels; ++k) img.codes.push_back(uint16_t(k < 3 ? c[k] : 200 + i % 50));
  }
  return img;
}

Img constant(uint32_t w, uint32_t h, std::vector<uint16_t> texel, uint32_t bits = 8) {
  Img img{w, h, uint32_t(texel.size()), bits, {}, {}};
  for (uint32_t i = 0; i < w * h; ++i) img.codes.insert(img.codes.end(), texel.begin(), texel.end());
  return img;
}

struct Out {
  std::vector<uint8_t> bytes;
  OutputImage image;
  Out(uint32_t w, uint32_t h, uint32_t channels, uint32_t bits)
      : bytes(size_t(w) * h * channels * bits / 8, 0xAB), image{bytes.data(), w, h, channels, bits, 0} {}
  uint32_t code(uint32_t x, uint32_t y, uint32_t c) const {
    const size_t i = (size_t(y) * image.width + x) * image.channels + c;
    return image.bits == 8 ? bytes[i] : reinterpret_cast<const uint16_t*>(bytes.data())[i];
  }
};

// Runs the talk's two-map composite with signed weights.
Out run(ImageView base, ImageView stretch, ImageView compress, std::vector<ImageView> masks,
        std::vector<float> signed_weights, Blend blend = Blend::whiteout, uint32_t out_bits = 8,
        Green green = Green::opengl, unsigned threads = 2) {
  std::vector<float> a(2 * signed_weights.size());
  for (size_t r = 0; r < signed_weights.size(); ++r)
    signed_weight_to_map_weights(signed_weights[r], &a[2 * r]);
  const ImageView maps[2] = {stretch, compress};
  const CompositeDesc desc{base, maps, masks, a, blend, green, green};
  Out out(base.width, base.height, base.channels == 4 ? 4 : 3, out_bits);
  EXPECT_TRUE(validate(desc, out.image).ok());
  ThreadPool pool(threads);
  composite(out.image, desc, &pool);
  return out;
}

Vec3 decode_code(uint32_t r, uint32_t g, uint32_t b, uint32_t max) {
  return decode_normal(float(r) / float(max), float(g) / float(max), float(b) / float(max));
}

TEST(Composite, ZeroWeightsReturnTheBaseUnchanged) {
  // Random codes, not even unit normals: with zero influence the texel passes through as stored.
  Img base{33, 17, 4, 8, {}, {}};
  std::mt19937 rng(1);
  for (uint32_t i = 0; i < 33 * 17 * 4; ++i) base.codes.push_back(uint16_t(rng() % 256));
  Img s = normal_map(33, 17, 3, 2), c = normal_map(33, 17, 3, 3), mask = normal_map(33, 17, 4, 4);
  const Out out = run(base.view(), s.view(), c.view(), {mask.view()}, {0, 0, 0, 0});
  EXPECT_EQ(out.bytes, base.bytes);
  const Out single = run(base.view(), s.view(), c.view(), {}, {0.0f});
  EXPECT_EQ(single.bytes, base.bytes);
}

TEST(Composite, LinearBlendFollowsSpecOnTexelsWithoutInfluence) {
  // Every texel is blend(N, w), and with no influence w = (0, 0, 1). The linear blend's
  // normalize(N + (0, 0, 1)) is not N, so its idle texels are computed, not passed through; the
  // expected values are blend_linear (blend.h) per texel, encoded, within 1 code.
  Img base = normal_map(21, 13, 3, 5, 8, 0.9f);
  Img s = normal_map(21, 13, 3, 6), c = normal_map(21, 13, 3, 7);
  const Out out = run(base.view(), s.view(), c.view(), {}, {0.0f}, Blend::linear);
  size_t moved = 0;
  for (uint32_t y = 0; y < 13; ++y)
    for (uint32_t x = 0; x < 21; ++x) {
      const uint16_t* b = &base.codes[(size_t(y) * 21 + x) * 3];
      const Vec3 expected = blend_linear(decode_code(b[0], b[1], b[2], 255), {0, 0, 1});
      uint32_t e[3];
      encode_normal(expected, 255, e);
      for (uint32_t k = 0; k < 3; ++k)
        EXPECT_NEAR(double(out.code(x, y, k)), double(e[k]), 1.0) << x << "," << y << " channel " << k;
      moved += out.code(x, y, 0) != b[0] || out.code(x, y, 1) != b[1];
    }
  EXPECT_GT(moved, 21u * 13u / 2) << "most tilted normals lean towards +Z: not the base passed through";
  // The blends for which (0, 0, 1) is the identity still pass the stored base through exactly.
  for (Blend identity : {Blend::whiteout, Blend::rnm, Blend::udn, Blend::partial_derivative})
    EXPECT_EQ(run(base.view(), s.view(), c.view(), {}, {0.0f}, identity).bytes, base.bytes)
        << to_string(identity);
}

TEST(Composite, SignConventionPicksCompressForPositiveAndStretchForNegative) {
  // Flat base: whiteout(flat, w) = w, so full influence reproduces the chosen map's normals.
  Img flat = constant(16, 8, {128, 128, 255});
  Img s = normal_map(16, 8, 3, 5), c = normal_map(16, 8, 3, 6);
  const Out plus = run(flat.view(), s.view(), c.view(), {}, {1.0f});
  const Out minus = run(flat.view(), s.view(), c.view(), {}, {-1.0f});
  const Vec3 f = decode_code(128, 128, 255, 255);
  for (uint32_t y = 0; y < 8; ++y)
    for (uint32_t x = 0; x < 16; ++x) {
      const size_t i = (size_t(y) * 16 + x) * 3;
      uint32_t expected[3];
      encode_normal(blend_whiteout(f, decode_code(c.codes[i], c.codes[i + 1], c.codes[i + 2], 255)), 255,
                    expected);
      for (uint32_t k = 0; k < 3; ++k) ASSERT_EQ(plus.code(x, y, k), expected[k]);
      encode_normal(blend_whiteout(f, decode_code(s.codes[i], s.codes[i + 1], s.codes[i + 2], 255)), 255,
                    expected);
      for (uint32_t k = 0; k < 3; ++k) ASSERT_EQ(minus.code(x, y, k), expected[k]);
      // and the result is the map itself, to within a code
      for (uint32_t k = 0; k < 3; ++k) EXPECT_NEAR(double(plus.code(x, y, k)), double(c.codes[i + k]), 1.0);
    }
}

TEST(Composite, RegionMaskChannelsSelectTheirRegions) {
  // Mask texture: left half R = 1, right half G = 1. Region 0 (R) at +1, region 1 (G) at -1.
  Img mask{8, 2, 4, 8, {}, {}};
  for (uint32_t y = 0; y < 2; ++y)
    for (uint32_t x = 0; x < 8; ++x)
      mask.codes.insert(mask.codes.end(), {uint16_t(x < 4 ? 255 : 0), uint16_t(x < 4 ? 0 : 255), 0, 0});
  Img base = normal_map(8, 2, 3, 7), s = normal_map(8, 2, 3, 8), c = normal_map(8, 2, 3, 9);
  const Out both = run(base.view(), s.view(), c.view(), {mask.view()}, {1.0f, -1.0f});
  const Out only_c = run(base.view(), s.view(), c.view(), {}, {1.0f});
  const Out only_s = run(base.view(), s.view(), c.view(), {}, {-1.0f});
  for (uint32_t y = 0; y < 2; ++y)
    for (uint32_t x = 0; x < 8; ++x)
      for (uint32_t k = 0; k < 3; ++k)
        ASSERT_EQ(both.code(x, y, k), (x < 4 ? only_c : only_s).code(x, y, k)) << x;
}

TEST(Composite, OverlappingMasksSaturate) {
  Img mask = constant(6, 6, {255, 255, 0, 0});
  Img base = normal_map(6, 6, 3, 10), s = normal_map(6, 6, 3, 11), c = normal_map(6, 6, 3, 12);
  const Out overlapping = run(base.view(), s.view(), c.view(), {mask.view()}, {0.7f, 0.7f});  // 1.4 -> 1
  const Out full = run(base.view(), s.view(), c.view(), {}, {1.0f});
  EXPECT_EQ(overlapping.bytes, full.bytes);
}

TEST(Composite, ThreeMapRigMatchesThePerTexelFunctions) {
  // The general form: K = 3 maps, 2 regions (one mask texture, R and G), unsigned weights.
  Img base = normal_map(9, 5, 3, 13), m0 = normal_map(9, 5, 3, 14), m1 = normal_map(9, 5, 3, 15),
      m2 = normal_map(9, 5, 3, 16);
  Img mask{9, 5, 2, 8, {}, {}};
  for (uint32_t i = 0; i < 45; ++i)
    mask.codes.insert(mask.codes.end(), {uint16_t(i * 5 % 256), uint16_t(255 - i * 3)});
  const float a[6] = {0.9f, 0.0f, 0.3f,   // region 0
                      0.2f, 0.5f, 0.0f};  // region 1
  const ImageView maps[3] = {m0.view(), m1.view(), m2.view()};
  const ImageView masks[1] = {mask.view()};
  const CompositeDesc desc{base.view(), maps, masks, a, Blend::rnm};
  Out out(9, 5, 3, 16);
  ASSERT_TRUE(validate(desc, out.image).ok());
  composite(out.image, desc);
  for (uint32_t i = 0; i < 45; ++i) {
    const float m[2] = {float(mask.codes[2 * i]) / 255.0f, float(mask.codes[2 * i + 1]) / 255.0f};
    float inf[3];
    influences(inf, m, a, 2, 3);
    const Vec3 w[3] = {decode_code(m0.codes[3 * i], m0.codes[3 * i + 1], m0.codes[3 * i + 2], 255),
                       decode_code(m1.codes[3 * i], m1.codes[3 * i + 1], m1.codes[3 * i + 2], 255),
                       decode_code(m2.codes[3 * i], m2.codes[3 * i + 1], m2.codes[3 * i + 2], 255)};
    uint32_t expected[3];
    encode_normal(blend_rnm(decode_code(base.codes[3 * i], base.codes[3 * i + 1], base.codes[3 * i + 2], 255),
                            wrinkle_normal(inf, w, 3)),
                  65535, expected);
    for (uint32_t k = 0; k < 3; ++k) ASSERT_EQ(out.code(i % 9, i / 9, k), expected[k]) << "texel " << i;
  }
}

TEST(Composite, DirectXInputGivesTheSameNormalsAsItsOpenGLTwin) {
  Img base = normal_map(12, 7, 3, 17), s = normal_map(12, 7, 3, 18), c = normal_map(12, 7, 3, 19);
  Img mask = normal_map(12, 7, 4, 20);
  auto twin = [](Img img) {  // flip green: code' = max - code, exact
    for (size_t i = 1; i < img.codes.size(); i += img.channels) img.codes[i] = uint16_t(255 - img.codes[i]);
    return img;
  };
  Img base_dx = twin(base), s_dx = twin(s), c_dx = twin(c);
  for (Blend b : {Blend::whiteout, Blend::rnm, Blend::partial_derivative}) {
    const Out gl = run(base.view(), s.view(), c.view(), {mask.view()}, {0.8f, -0.5f, 0.3f, -1.0f}, b);
    const Out dx = run(base_dx.view(), s_dx.view(), c_dx.view(), {mask.view()}, {0.8f, -0.5f, 0.3f, -1.0f}, b,
                       8, Green::directx);
    for (uint32_t y = 0; y < 7; ++y)
      for (uint32_t x = 0; x < 12; ++x) {
        EXPECT_EQ(dx.code(x, y, 0), gl.code(x, y, 0));
        EXPECT_NEAR(double(dx.code(x, y, 1)), double(255 - gl.code(x, y, 1)),
                    1.0);  // a rounding tie may go either way
        EXPECT_EQ(dx.code(x, y, 2), gl.code(x, y, 2));
      }
  }
}

TEST(Composite, MaskOfAnotherResolutionIsSampledBilinearly) {
  // A 2x1 mask (R = 0 | 255) under a 4x1 output. Output texel centres u = 1/8, 3/8, 5/8, 7/8 fall at
  // mask coordinates s = 2u - 0.5 = -0.25, 0.25, 0.75, 1.25: clamped 0, then 0.25, 0.75 of the way,
  // then clamped 1. So the masks are 0, 0.25, 0.75, 1.
  Img mask{2, 1, 1, 8, {0, 255}, {}};
  Img base = normal_map(4, 1, 3, 21), s = normal_map(4, 1, 3, 22), c = normal_map(4, 1, 3, 23);
  const Out out = run(base.view(), s.view(), c.view(), {mask.view()}, {1.0f});
  const float expected_mask[4] = {0.0f, 0.25f, 0.75f, 1.0f};
  for (uint32_t x = 0; x < 4; ++x) {
    const size_t i = 3 * x;
    const Vec3 n = decode_code(base.codes[i], base.codes[i + 1], base.codes[i + 2], 255);
    const Vec3 w[2] = {decode_code(s.codes[i], s.codes[i + 1], s.codes[i + 2], 255),
                       decode_code(c.codes[i], c.codes[i + 1], c.codes[i + 2], 255)};
    const float inf[2] = {0.0f, expected_mask[x]};
    uint32_t code[3];
    encode_normal(blend_whiteout(n, wrinkle_normal(inf, w, 2)), 255, code);
    if (x == 0) {
      for (uint32_t k = 0; k < 3; ++k)
        EXPECT_EQ(out.code(x, 0, k), base.codes[i + k]);  // no influence: passed through
    } else {
      for (uint32_t k = 0; k < 3; ++k) EXPECT_EQ(out.code(x, 0, k), code[k]) << "x " << x;
    }
  }
}

TEST(Composite, WrinkleMapOfAnotherResolutionIsFilteredAsCodes) {
  // A 1x1 compress map under a 3x3 output: every sample is that texel.
  Img base = constant(3, 3, {128, 128, 255}), s = constant(1, 1, {128, 128, 255}),
      c = constant(1, 1, {200, 90, 210});
  const Out out = run(base.view(), s.view(), c.view(), {}, {1.0f});
  uint32_t code[3];
  encode_normal(blend_whiteout(decode_code(128, 128, 255, 255), decode_code(200, 90, 210, 255)), 255, code);
  for (uint32_t i = 0; i < 9; ++i)
    for (uint32_t k = 0; k < 3; ++k) EXPECT_EQ(out.code(i % 3, i / 3, k), code[k]);
}

TEST(Composite, SixteenBitAndTwoChannelInputs) {
  Img base = normal_map(5, 5, 2, 24, 16), s = normal_map(5, 5, 2, 25, 16), c = normal_map(5, 5, 3, 26, 16);
  const Out out = run(base.view(), s.view(), c.view(), {}, {0.5f}, Blend::udn, 16);
  for (uint32_t i = 0; i < 25; ++i) {
    const Vec3 n = decode_normal_xy(base.codes[2 * i] / 65535.0f, base.codes[2 * i + 1] / 65535.0f);
    const Vec3 w[2] = {decode_normal_xy(s.codes[2 * i] / 65535.0f, s.codes[2 * i + 1] / 65535.0f),
                       decode_code(c.codes[3 * i], c.codes[3 * i + 1], c.codes[3 * i + 2], 65535)};
    const float inf[2] = {0.0f, 0.5f};
    uint32_t code[3];
    encode_normal(blend_udn(n, wrinkle_normal(inf, w, 2)), 65535, code);
    for (uint32_t k = 0; k < 3; ++k) EXPECT_EQ(out.code(i % 5, i / 5, k), code[k]);
  }
}

TEST(Composite, AlphaOfTheBaseIsKeptAndThreadCountDoesNotMatter) {
  Img base = normal_map(40, 30, 4, 27), s = normal_map(40, 30, 3, 28), c = normal_map(40, 30, 3, 29),
      mask = normal_map(20, 15, 4, 30);
  const Out one = run(base.view(), s.view(), c.view(), {mask.view()}, {0.4f, -0.9f, 1.0f, -0.2f},
                      Blend::whiteout, 8, Green::opengl, 1);
  const Out three = run(base.view(), s.view(), c.view(), {mask.view()}, {0.4f, -0.9f, 1.0f, -0.2f},
                        Blend::whiteout, 8, Green::opengl, 3);
  EXPECT_EQ(one.bytes, three.bytes);
  for (uint32_t i = 0; i < 40 * 30; ++i) ASSERT_EQ(one.code(i % 40, i / 40, 3), base.codes[4 * i + 3]);
}

}  // namespace
}  // namespace wr

namespace wr::detail {
bool use_simd_kernels(bool enable);  // src/core/kernels.h
}

namespace wr {
namespace {

// Rows wide enough for the AVX2 texel fetch (and rows where only some texels are active), checked
// against the per-texel functions and against the portable path, bit for bit.
TEST(Composite, WideRowsMatchThePerTexelFunctionsOnEveryPath) {
  const uint32_t W = 67, H = 6;
  Img base = normal_map(W, H, 4, 40), s = normal_map(W, H, 3, 41), c = normal_map(W, H, 3, 42);
  Img mask{W, H, 4, 8, {}, {}};
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x)  // row 0 and 1: all active; others: a stripe
      mask.codes.insert(mask.codes.end(), {uint16_t(y < 2 || (x > 20 && x < 45) ? (x * 7 + y) % 256 : 0),
                                           uint16_t(y < 2 ? 90 : 0), 0, 0});
  const std::vector<float> weights = {0.9f, -0.6f, 0.0f, 0.0f};
  const Out simd = run(base.view(), s.view(), c.view(), {mask.view()}, weights, Blend::whiteout);
  const bool previous = detail::use_simd_kernels(false);
  const Out portable = run(base.view(), s.view(), c.view(), {mask.view()}, weights, Blend::whiteout);
  detail::use_simd_kernels(previous);
  EXPECT_EQ(simd.bytes, portable.bytes);
  for (uint32_t i = 0; i < W * H; ++i) {
    const float m[2] = {float(mask.codes[4 * i]) / 255.0f, float(mask.codes[4 * i + 1]) / 255.0f};
    const float a[4] = {0.0f, 0.9f, 0.6f, 0.0f};  // region 0: compress 0.9; region 1: stretch 0.6
    float inf[2];
    influences(inf, m, a, 2, 2);
    const uint32_t x = i % W, y = i / W;
    if (inf[0] == 0.0f && inf[1] == 0.0f) {
      for (uint32_t k = 0; k < 4; ++k) ASSERT_EQ(simd.code(x, y, k), base.codes[4 * i + k]);
      continue;
    }
    const Vec3 w[2] = {decode_code(s.codes[3 * i], s.codes[3 * i + 1], s.codes[3 * i + 2], 255),
                       decode_code(c.codes[3 * i], c.codes[3 * i + 1], c.codes[3 * i + 2], 255)};
    uint32_t code[3];
    encode_normal(
        blend_whiteout(decode_code(base.codes[4 * i], base.codes[4 * i + 1], base.codes[4 * i + 2], 255),
                       wrinkle_normal(inf, w, 2)),
        255, code);
    for (uint32_t k = 0; k < 3; ++k) ASSERT_EQ(simd.code(x, y, k), code[k]) << "texel " << x << "," << y;
    ASSERT_EQ(simd.code(x, y, 3), base.codes[4 * i + 3]);
  }
}

// The RGBA8 mask pass reads the influences straight from the mask bytes (code / 255 without a
// division or a table), skips runs of texels whose masks are all 0, reuses the influences of flat
// masks, skips the regions that are 0 over a group of 8 texels and lists the active columns itself.
// Checked bit for bit against the portable path and the per-texel functions with two mask textures
// (8 regions, and 6 with the last channels unused) whose every channel takes every code 0 - 255, rows
// of all-zero masks, regions that are 0 in a whole group, in part of one or in all lanes but one, ragged
// widths (the 8-texel tail), zero weights, and 1, 2, 3 and 5 maps (the pass's sizes), on every blend.
TEST(Composite, RgbaMasksGiveThePortableBitsForEveryCodeAndMapCount) {
  const uint32_t W = 263, H = 6;  // 263 = 32 groups of 8 and a tail of 7
  for (uint32_t K : {1u, 2u, 3u, 5u}) {
    Img base = normal_map(W, H, 3, 50);
    std::vector<Img> maps;
    for (uint32_t k = 0; k < K; ++k) maps.push_back(normal_map(W, H, 3, 51 + k));
    Img masks[2] = {{W, H, 4, 8, {}, {}}, {W, H, 4, 8, {}, {}}};
    for (uint32_t y = 0; y < H; ++y)
      for (uint32_t x = 0; x < W; ++x)
        for (uint32_t t = 0; t < 2; ++t)
          for (uint32_t c = 0; c < 4; ++c) {
            // Row 2 all 0; row 3 flat regions (the pass reuses the last group's influences), one
            // value, another from column 130, the first again from 200; elsewhere every code, and
            // runs of 0: of every region, of one region over whole rows (the pass skips a region
            // whose 8 texels are 0), and in row 4 of each region over runs of 3 texels, which
            // leave some regions 0 in part of a group of 8 and others in all of it. In row 5 each
            // region is not 0 in one texel of each group of 8, a lane that moves from group to
            // group.
            const uint32_t code = (x * 37 + c * 11 + t * 101 + y * 7) % 256;
            const bool idle = y == 2 || (x / 16) % 3 == 1 || (c + t) % 3 == y % 3 ||
                              (y == 4 && (x / 3 + c + 2 * t) % 4 == 0);
            const bool one_lane = y == 5;
            const uint32_t lone = 1 + (x * 37 + c * 11 + t * 101) % 255;  // never 0
            if (one_lane) {
              masks[t].codes.push_back(uint16_t(x % 8 == (c + 4 * t + x / 8) % 8 ? lone : 0));
              continue;
            }
            const uint32_t flat = (x >= 130 && x < 200 ? 60 : 100) + 30 * c + 7 * t;
            masks[t].codes.push_back(uint16_t(y == 3 ? flat : idle ? 0 : code));
          }
    // 8 regions, and 6: the second texture's last two channels (not 0) belong to no region.
    for (uint32_t R : {8u, 6u})
      for (Blend blend :
           {Blend::whiteout, Blend::rnm, Blend::udn, Blend::partial_derivative, Blend::linear}) {
        std::vector<float> a(R * K);
        for (uint32_t i = 0; i < a.size(); ++i) a[i] = i % 4 == 1 ? 0.0f : float((i * 7) % 11) / 10.0f;
        std::vector<ImageView> map_views;
        for (Img& m : maps) map_views.push_back(m.view());
        const ImageView mask_views[2] = {masks[0].view(), masks[1].view()};
        const CompositeDesc desc{base.view(), map_views, mask_views, a, blend};
        ThreadPool pool(2);
        Out simd(W, H, 3, 8), portable(W, H, 3, 8);
        ASSERT_TRUE(validate(desc, simd.image).ok());
        composite(simd.image, desc, &pool);
        const bool previous = detail::use_simd_kernels(false);
        composite(portable.image, desc, &pool);
        detail::use_simd_kernels(previous);
        ASSERT_EQ(simd.bytes, portable.bytes) << K << " maps, " << R << " regions, blend " << int(blend);
        for (uint32_t i = 0; i < W * H; ++i) {
          float m[8], inf[5];
          for (uint32_t r = 0; r < R; ++r) m[r] = float(masks[r / 4].codes[4 * i + r % 4]) / 255.0f;
          influences(inf, m, a.data(), R, K);
          const uint32_t x = i % W, y = i / W;
          bool any = false;
          for (uint32_t k = 0; k < K; ++k) any |= inf[k] > 0.0f;
          if (!any && blend != Blend::linear) {
            for (uint32_t c = 0; c < 3; ++c) ASSERT_EQ(simd.code(x, y, c), base.codes[3 * i + c]);
            continue;
          }
          Vec3 w[5];
          for (uint32_t k = 0; k < K; ++k)
            w[k] = decode_code(maps[k].codes[3 * i], maps[k].codes[3 * i + 1], maps[k].codes[3 * i + 2], 255);
          uint32_t code[3];
          encode_normal(
              wr::blend(blend,
                        decode_code(base.codes[3 * i], base.codes[3 * i + 1], base.codes[3 * i + 2], 255),
                        wrinkle_normal(inf, w, K)),
              255, code);
          for (uint32_t c = 0; c < 3; ++c)
            ASSERT_EQ(simd.code(x, y, c), code[c])
                << "texel " << x << "," << y << ", " << K << " maps, " << R << " regions";
        }
      }
  }
}

// A chunk of the row (256 texels) where only one map has influence reads only that map: the other
// would add (W - (0, 0, 1)) * 0, which changes no bit. Checked against the per-texel functions,
// which add every map, on chunks with only stretch, only compress, both, and none, on every blend.
TEST(Composite, ChunksWithOneLiveMapGiveThePerTexelBits) {
  const uint32_t W = 600, H = 3;  // chunks 0-255 stretch only, 256-511 compress only, 512- both
  Img base = normal_map(W, H, 3, 60), s = normal_map(W, H, 3, 61), c = normal_map(W, H, 3, 62);
  Img mask{W, H, 4, 8, {}, {}};
  for (uint32_t y = 0; y < H; ++y)
    for (uint32_t x = 0; x < W; ++x) {
      const uint16_t soft = uint16_t((x * 13 + y * 5) % 256);
      const bool stretch = x < 256 || x >= 512, compress = x >= 256 && y != 2;  // row 2: no compress
      mask.codes.insert(mask.codes.end(),
                        {uint16_t(stretch ? soft : 0), uint16_t(compress ? soft : 0), 0, 0});
    }
  const std::vector<float> weights = {-0.7f, 0.9f, 0.0f, 0.0f};  // region 0 stretches, region 1 compresses
  float a[8];
  for (uint32_t r = 0; r < 4; ++r) signed_weight_to_map_weights(weights[r], &a[2 * r]);
  for (Blend blend : {Blend::whiteout, Blend::rnm, Blend::udn, Blend::partial_derivative, Blend::linear}) {
    const Out out = run(base.view(), s.view(), c.view(), {mask.view()}, weights, blend);
    for (uint32_t i = 0; i < W * H; ++i) {
      const float m[4] = {float(mask.codes[4 * i]) / 255.0f, float(mask.codes[4 * i + 1]) / 255.0f, 0.0f,
                          0.0f};
      float inf[2];
      influences(inf, m, a, 4, 2);
      const uint32_t x = i % W, y = i / W;
      if (inf[0] == 0.0f && inf[1] == 0.0f && blend != Blend::linear) {
        for (uint32_t k = 0; k < 3; ++k) ASSERT_EQ(out.code(x, y, k), base.codes[3 * i + k]);
        continue;
      }
      const Vec3 w[2] = {decode_code(s.codes[3 * i], s.codes[3 * i + 1], s.codes[3 * i + 2], 255),
                         decode_code(c.codes[3 * i], c.codes[3 * i + 1], c.codes[3 * i + 2], 255)};
      uint32_t code[3];
      encode_normal(
          wr::blend(blend, decode_code(base.codes[3 * i], base.codes[3 * i + 1], base.codes[3 * i + 2], 255),
                    wrinkle_normal(inf, w, 2)),
          255, code);
      for (uint32_t k = 0; k < 3; ++k)
        ASSERT_EQ(out.code(x, y, k), code[k]) << "texel " << x << "," << y << " blend " << int(blend);
    }
  }
}

TEST(Composite, ValidateExplainsMismatches) {
  Img base = normal_map(4, 4, 3, 31), s = normal_map(4, 4, 3, 32), gray = constant(4, 4, {255});
  const ImageView maps[2] = {s.view(), s.view()};
  const ImageView masks[1] = {gray.view()};
  const float two_regions[4] = {0, 1, 1, 0};
  Out out(4, 4, 3, 8);
  EXPECT_EQ(validate({base.view(), maps, masks, two_regions}, out.image).message,
            "a region's mask channel is missing from its texture");
  EXPECT_EQ(validate({base.view(), maps, {}, two_regions}, out.image).message, "several regions need masks");
  const float bad[2] = {1.5f, 0};
  EXPECT_EQ(validate({base.view(), maps, {}, bad}, out.image).message, "map weights must lie in [0, 1]");
  Out small(2, 2, 3, 8);
  const float one_region[2] = {0, 1};
  EXPECT_EQ(validate({base.view(), maps, {}, one_region}, small.image).message,
            "the output must have the base map's size");
}

// Colour and occlusion layers: base + sum_k i_k (V_k - base) per channel, clamped, worked out on paper.
TEST(CompositeLayer, VariantsBlendWithTheInfluences) {
  // Base colour (100, 150, 200); map 0's variant (200, 50, 0); map 1 has none. Region 0 (mask r = 255
  // on the left half, 0 on the right) weighs 0.5 on map 0 and 1 on map 1.
  Img base = constant(4, 2, {100, 150, 200}), v0 = constant(4, 2, {200, 50, 0});
  Img mask{4, 2, 4, 8, {}, {}};
  for (uint32_t y = 0; y < 2; ++y)
    for (uint32_t x = 0; x < 4; ++x)
      mask.codes.insert(mask.codes.end(), {uint16_t(x < 2 ? 255 : 0), 0, 0, 0});
  const ImageView variants[2] = {v0.view(), ImageView{}};
  const ImageView masks[1] = {mask.view()};
  const float weights[4 * 2] = {0.5f, 1.0f, 0, 0, 0, 0, 0, 0};
  const LayerDesc desc{base.view(), variants, masks, weights};
  std::vector<uint8_t> out(4 * 2 * 3);
  const OutputImage image{out.data(), 4, 2, 3, 8, 0};
  ASSERT_TRUE(validate_layer(desc, image).ok());
  composite_layer(image, desc);
  // Left: 100 + 0.5 (200 - 100) = 150, 150 + 0.5 (50 - 150) = 100, 200 + 0.5 (0 - 200) = 100.
  // Right: no influence, the base.
  for (uint32_t y = 0; y < 2; ++y)
    for (uint32_t x = 0; x < 4; ++x) {
      const uint8_t* p = &out[(y * 4 + x) * 3];
      const std::vector<uint8_t> got(p, p + 3),
          want = x < 2 ? std::vector<uint8_t>{150, 100, 100} : std::vector<uint8_t>{100, 150, 200};
      EXPECT_EQ(got, want) << x << "," << y;
    }
}

TEST(CompositeLayer, SumsClampAndOneChannelLayersWork) {
  // Occlusion (one channel): base 100, two maps' variants 255 and 250, both at influence 1 (one
  // region, no mask): 100 + 155 + 150 = 405, clamped to 255. A 16-bit output rescales (x 257).
  Img base = constant(2, 2, {100}), a = constant(2, 2, {255}), b = constant(2, 2, {250});
  const ImageView variants[2] = {a.view(), b.view()};
  const float weights[2] = {1.0f, 1.0f};
  const LayerDesc desc{base.view(), variants, {}, weights};
  std::vector<uint16_t> out(4);
  const OutputImage image{out.data(), 2, 2, 1, 16, 0};
  ASSERT_TRUE(validate_layer(desc, image).ok());
  composite_layer(image, desc);
  for (uint16_t v : out) EXPECT_EQ(v, 65535);
  const float half[2] = {0.5f, 0.0f};
  composite_layer(image, {base.view(), variants, {}, half});
  for (uint16_t v : out) EXPECT_EQ(v, uint16_t(std::lround((100 + 0.5 * 155) / 255.0 * 65535)));
  // Mismatches are named.
  Img rgb = constant(2, 2, {1, 2, 3});
  const ImageView wrong[2] = {rgb.view(), ImageView{}};
  EXPECT_EQ(validate_layer({base.view(), wrong, {}, weights}, image).message,
            "a layer variant must have the base layer's channels");
}

}  // namespace
}  // namespace wr
