// Texture uploads (src/gl/texture.cpp) decoded by the shading shader: a normal map stored with
// OpenGL green, the same normals stored with DirectX green (-Y), and a two-channel (x, y) map whose z
// the GPU rebuilds all shade a flat quad with the normal the CPU decodes (normal_map.h) from the
// stored codes, within 1 code of 255 (the read-back's rounding).
#include <epoxy/gl.h>

#include <cmath>

#include "gl_fixture.h"
#include "wrinkles/blend.h"
#include "wrinkles/normal_map.h"

namespace wr::gl::test {
namespace {

using Textures = GlTest;

// A 2x2 map holding one normal everywhere, as `channels` channels (2: x and y only), green stored
// flipped for DirectX.
io::Image uniform_map(Vec3 n, uint32_t channels, Green green) {
  const uint8_t code[3] = {uint8_t(std::lround((n.x * 0.5f + 0.5f) * 255)),
                           uint8_t(std::lround(((green == Green::directx ? -n.y : n.y) * 0.5f + 0.5f) * 255)),
                           uint8_t(std::lround((n.z * 0.5f + 0.5f) * 255))};
  io::Image img;
  img.width = img.height = 2;
  img.channels = channels;
  img.bits = 8;
  for (int texel = 0; texel < 4; ++texel) img.pixels.insert(img.pixels.end(), code, code + channels);
  return img;
}

// The normals view's centre pixel: n * 0.5 + 0.5 as 8-bit codes.
std::array<int, 3> centre_normal(Renderer& renderer, Quad& quad, const Texture& base, Green green,
                                 Blend blend = Blend::whiteout) {
  RenderTarget target;
  EXPECT_EQ(target.create(32, 32, 1).message, "");
  Material m;
  m.base = &base;
  m.green = green;
  m.blend = blend;
  m.animated = m.dynamic = false;
  DrawDesc desc;
  desc.view = View::normals;
  EXPECT_EQ(renderer.update_weights(quad.mesh, {}).message,
            "");  // the deformation pass: the draw reads its output
  renderer.draw(quad.mesh, m, desc, target);
  std::vector<uint8_t> rgba;
  target.read_rgba8(rgba);
  const size_t at = (16 * 32 + 16) * 4;
  return {rgba[at], rgba[at + 1], rgba[at + 2]};
}

TEST_F(Textures, DirectXGreenAndTwoChannelMapsDecodeLikeTheCpu) {
  Quad quad;
  for (const Vec3 n : {Vec3{0.3f, -0.5f, 0.812404f}, Vec3{-0.6f, 0.2f, 0.774597f}, Vec3{0.0f, 0.0f, 1.0f}}) {
    for (const Green green : {Green::opengl, Green::directx})
      for (const uint32_t channels : {2u, 3u}) {
        const io::Image img = uniform_map(n, channels, green);
        Texture base;
        ASSERT_EQ(base.upload_normal_map(img.view()).message, "");
        EXPECT_EQ(base.two_channel(), channels == 2);
        // What the CPU decodes from the same stored codes (the independent path).
        const float r = img.pixels[0] / 255.0f, g = img.pixels[1] / 255.0f;
        const Vec3 expected = channels == 2 ? decode_normal_xy(r, g, green)
                                            : decode_normal(r, g, img.pixels[2] / 255.0f, green);
        const std::array<int, 3> got = centre_normal(*renderer_, quad, base, green);
        const float want[3] = {expected.x, expected.y, expected.z};
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(got[size_t(c)], (want[c] * 0.5f + 0.5f) * 255.0f, 1.0f)
              << "channel " << c << ", " << channels << " channels, " << to_string(green) << ", n = (" << n.x
              << ", " << n.y << ")";
      }
  }
}

// The composite on the GPU: with no influence the wrinkle normal is (0, 0, 1), and the linear blend shades
// normalize(N + (0, 0, 1)), as the CPU bake does; the whiteout blend shades N.
TEST_F(Textures, LinearBlendWithoutInfluenceIsSpecsFormula) {
  Quad quad;
  const io::Image img = uniform_map(Vec3{0.6f, -0.3f, 0.74162f}, 3, Green::opengl);
  Texture base;
  ASSERT_EQ(base.upload_normal_map(img.view()).message, "");
  const Vec3 n = decode_normal(img.pixels[0] / 255.0f, img.pixels[1] / 255.0f, img.pixels[2] / 255.0f);
  for (const Blend blend : {Blend::linear, Blend::whiteout}) {
    const Vec3 e = blend == Blend::linear ? blend_linear(n, {0, 0, 1}) : n;
    const float want[3] = {e.x, e.y, e.z};
    const std::array<int, 3> got = centre_normal(*renderer_, quad, base, Green::opengl, blend);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(got[size_t(c)], (want[c] * 0.5f + 0.5f) * 255.0f, 1.0f)
          << to_string(blend) << " channel " << c;
  }
}

TEST_F(Textures, UploadsRefuseWhatIsNotAnImage) {
  Texture t;
  const Status empty = t.upload_normal_map(io::Image{}.view());
  EXPECT_EQ(empty.code, Result::invalid_argument);
  io::Image huge;
  huge.width = 1u << 20, huge.height = 1, huge.channels = 1,
  huge.pixels.assign(1u << 20, 0);  // wider than any GL's limit
  EXPECT_EQ(t.upload_mask(huge.view()).code, Result::too_large);
  // A row stride: every other row of a 2 x 4 image, read as 2 x 2 through row_bytes.
  const uint8_t rows[4 * 2 * 3] = {10, 0, 0, 20, 0, 0, 99, 99, 99, 99, 99, 99,
                                   30, 0, 0, 40, 0, 0, 99, 99, 99, 99, 99, 99};
  Texture strided;
  ASSERT_EQ(strided.upload_mask({rows, 2, 2, 3, 8, 12}).message, "");
  std::vector<uint8_t> got(2 * 2 * 4);
  glGetTextureImage(strided.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(got.size()), got.data());
  EXPECT_EQ(got[0], 10);
  EXPECT_EQ(got[4], 20);
  EXPECT_EQ(got[8], 30);
  EXPECT_EQ(got[12], 40);
}

// Array uploads: one size for every layer, the largest (the layers' base for colour layers); a
// smaller image resampled bilinearly at texel centres; null layers flat (normal maps) or zero.
TEST_F(Textures, ArrayLayersShareOneSizeAndResampleAtTexelCentres) {
  io::Image small, big;
  small.width = 2;
  small.height = 1;
  small.channels = 3;
  small.pixels = {0, 100, 255, 200, 100, 255};
  big.width = 4;
  big.height = 2;
  big.channels = 2;
  big.pixels.assign(4 * 2 * 2, 77);
  Texture maps;
  const ImageView small_view = small.view(), big_view = big.view();
  const ImageView* three[] = {&small_view, &big_view, nullptr};
  ASSERT_EQ(maps.upload_normal_maps(three).message, "");
  EXPECT_EQ(maps.width(), 4u);
  EXPECT_EQ(maps.height(), 2u);
  EXPECT_EQ(maps.layers(), 3u);
  EXPECT_EQ(maps.two_channel_layers(), 2u);
  std::vector<uint8_t> texels(4 * 2 * 3 * 4);
  glGetTextureImage(maps.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(texels.size()), texels.data());
  // Layer 0, red along x: output texel centres (x + 0.5) / 4 sit at source coordinates
  // (x + 0.5) / 4 * 2 - 0.5 = -0.25, 0.25, 0.75, 1.25, clamped to [0, 1]: weights 0, 0.25, 0.75, 1
  // of the second texel, so 0, 50, 150, 200.
  const int red[4] = {0, 50, 150, 200};
  for (int x = 0; x < 4; ++x) EXPECT_EQ(texels[size_t(4 * x)], red[x]) << x;
  EXPECT_EQ(texels[4 * 4 + 1], 100);  // row 1: the same row (clamped)
  // Layer 1 (two channels): z = 255 (rebuilt in the shader); layer 2: the flat normal.
  EXPECT_EQ(texels[4 * 8 + 0], 77);
  EXPECT_EQ(texels[4 * 8 + 2], 255);
  EXPECT_EQ(texels[4 * 16 + 0], 128);
  EXPECT_EQ(texels[4 * 16 + 2], 255);
  // Colour layers take layer 0's size, even when a variant is larger; gray spreads to RGB.
  io::Image gray;
  gray.width = gray.height = 1;
  gray.channels = 1;
  gray.pixels = {90};
  Texture layers;
  const ImageView gray_view = gray.view();
  const ImageView* two[] = {&gray_view, &big_view};
  ASSERT_EQ(layers.upload_layers(two).message, "");
  EXPECT_EQ(layers.width(), 1u);
  std::vector<uint8_t> rgba(2 * 4);
  glGetTextureImage(layers.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(rgba.size()), rgba.data());
  EXPECT_EQ(rgba[0], 90);
  EXPECT_EQ(rgba[2], 90);
  EXPECT_EQ(rgba[3], 255);
  const ImageView* none[] = {nullptr};
  Texture masks;
  ASSERT_EQ(masks.upload_masks(none).message, "");
  EXPECT_EQ(masks.layers(), 1u);
  EXPECT_EQ(masks.upload_masks({}).code, Result::invalid_argument);
}

}  // namespace
}  // namespace wr::gl::test
