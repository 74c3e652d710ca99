// shaders/wrinkles.glsl run by the GL against the C++ headers (blend.h, normal_map.h, masks.h) on a few
// thousand random normal pairs: each blend, the decode and the two-map wrinkle normal agree within
// 1e-5 (the GLSL and C++ blends must agree).
#include <epoxy/gl.h>
#include <random>

#include "gl_fixture.h"
#include "wrinkles/blend.h"
#include "wrinkles/masks.h"
#include "wrinkles/normal_map.h"

namespace wr::gl::test {
namespace {

using Glsl = GlTest;

Vec3 random_normal(std::mt19937& rng, float min_z) {
  std::uniform_real_distribution<float> u(-1, 1);
  for (;;) {
    const Vec3 v{u(rng), u(rng), u(rng)};
    const float l = std::sqrt(dot(v, v));
    if (l < 0.1f || l > 1) continue;
    const Vec3 n{v.x / l, v.y / l, v.z / l};
    if (n.z >= min_z) return n;
  }
}

TEST_F(Glsl, BlendsDecodeAndWrinkleNormalEqualTheCppFunctions) {
  constexpr uint32_t kPairs = 4096;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> weight(-1, 1), mask(0, 1);
  std::vector<float> in(8 * kPairs);
  for (uint32_t i = 0; i < kPairs; ++i) {
    // Tangent-space normals point out of the surface (z > 0); a few near-grazing ones test the edges.
    const Vec3 n = random_normal(rng, i % 16 == 0 ? 0.0f : 0.05f),
               w = random_normal(rng, i % 16 == 1 ? 0.0f : 0.05f);
    const float m = mask(rng), s = weight(rng);
    const float values[8] = {n.x, n.y, n.z, m, w.x, w.y, w.z, s};
    std::copy(values, values + 8, &in[8 * i]);
  }
  Program program;
  ASSERT_EQ(build_program(program, {"blend_check.comp"}).message, "");
  GLuint buffers[2];
  glCreateBuffers(2, buffers);
  glNamedBufferStorage(buffers[0], GLsizeiptr(in.size() * 4), in.data(), 0);
  glNamedBufferStorage(buffers[1], GLsizeiptr(kPairs * 32 * 4), nullptr, 0);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, WR_SSBO_TEST_IN, buffers[0]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, WR_SSBO_TEST_OUT, buffers[1]);
  glUseProgram(program.id());
  glDispatchCompute((kPairs + WR_GROUP_SIZE - 1) / WR_GROUP_SIZE, 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> out(kPairs * 32);
  glGetNamedBufferSubData(buffers[1], 0, GLsizeiptr(out.size() * 4), out.data());
  glDeleteBuffers(2, buffers);

  float worst = 0;
  const char* worst_name = "";
  auto check = [&](const char* name, Vec3 expected, const float* got, uint32_t i) {
    const float d = std::max(
        {std::abs(expected.x - got[0]), std::abs(expected.y - got[1]), std::abs(expected.z - got[2])});
    if (d > worst) {
      worst = d;
      worst_name = name;
    }
    EXPECT_LE(d, 1e-5f) << name << " pair " << i;
  };
  for (uint32_t i = 0; i < kPairs; ++i) {
    const float* p = &in[8 * i];
    const Vec3 n{p[0], p[1], p[2]}, w{p[4], p[5], p[6]};
    const float* r = &out[32 * i];
    check("whiteout", blend(Blend::whiteout, n, w), r + 0, i);
    check("rnm", blend(Blend::rnm, n, w), r + 4, i);
    check("udn", blend(Blend::udn, n, w), r + 8, i);
    check("partial-derivative", blend(Blend::partial_derivative, n, w), r + 12, i);
    check("linear", blend(Blend::linear, n, w), r + 16, i);
    check("decode", decode_normal(n.x * 0.5f + 0.5f, n.y * 0.5f + 0.5f, n.z * 0.5f + 0.5f), r + 20, i);
    // One region with mask p[3] and signed weight p[7]; maps: stretch = n, compress = w.
    float a[2];
    signed_weight_to_map_weights(p[7], a);
    float influence[2];
    influences(influence, &p[3], a, 1, 2);
    const Vec3 maps[2] = {n, w};
    check("wrinkle_normal", wrinkle_normal(influence, maps, 2), r + 24, i);
    EXPECT_NEAR(influence[0], r[28], 1e-6f) << "stretch influence, pair " << i;
    EXPECT_NEAR(influence[1], r[29], 1e-6f) << "compress influence, pair " << i;
    if (::testing::Test::HasFailure()) break;
  }
  RecordProperty("worst", std::to_string(worst) + " " + worst_name);
}

}  // namespace
}  // namespace wr::gl::test
