// Texture-space smoothing agrees with vertex smoothing away from UV seams and
// breaks at them (the talk's reason for vertex smoothing), shown on Blender's sleeve, whose UV seam
// runs along its length (u = 0 and u = 1 are the same positions).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "gl_fixture.h"

namespace wr::gl::test {
namespace {

using TexturePath = GlTest;

TEST_F(TexturePath, DiffersFromVertexSmoothingAtTheSeamAndAgreesAwayFromIt) {
  Instance inst;
  inst.load(asset("sleeve.glb"), Smoothing::angle);
  io::Pose pose;
  inst.pose(0, 1.0f, pose);  // full bend
  std::vector<float> angle, texture;
  EXPECT_EQ(renderer_->update_weights(inst.gpu, {.path = WeightPath::compute}).message, "");
  renderer_->read_vertex_weights(inst.gpu, angle);
  EXPECT_EQ(
      renderer_
          ->update_weights(inst.gpu, {.path = WeightPath::texture, .texture_size = 256, .blur_radius = 4})
          .message,
      "");
  renderer_->read_vertex_weights(inst.gpu, texture);
  const std::vector<float>& uv = inst.data.uv;
  const std::span<const uint32_t> point = inst.topology.point_ids();

  // Vertices by point; a point whose copies have UVs far apart lies on the UV seam.
  std::map<uint32_t, std::vector<uint32_t>> copies;
  for (uint32_t v = 0; v < point.size(); ++v) copies[point[v]].push_back(v);
  float seam_split = 0, angle_split = 0;
  size_t seam_points = 0;
  std::vector<unsigned char> on_seam(point.size(), 0);
  for (const auto& [p, vs] : copies) {
    float uv_spread = 0, tex_spread = 0, ang_spread = 0;
    for (uint32_t a : vs)
      for (uint32_t b : vs) {
        uv_spread =
            std::max(uv_spread, std::abs(uv[2 * a] - uv[2 * b]) + std::abs(uv[2 * a + 1] - uv[2 * b + 1]));
        tex_spread = std::max(tex_spread, std::abs(texture[a] - texture[b]));
        ang_spread = std::max(ang_spread, std::abs(angle[a] - angle[b]));
      }
    angle_split = std::max(angle_split, ang_spread);
    if (uv_spread > 0.25f) {
      ++seam_points;
      seam_split = std::max(seam_split, tex_spread);
      for (uint32_t a : vs) on_seam[a] = 1;
    }
  }
  ASSERT_GT(seam_points, 4u) << "the sleeve has a UV seam along its length";
  // Vertex smoothing gives every copy of a point the same weight, exactly.
  EXPECT_EQ(angle_split, 0.0f);
  // The texture path does not: the two sides of the seam are far apart in UV space and each side is
  // blurred with its own neighbours only.
  EXPECT_GT(seam_split, 0.05f);

  // Away from the seam (and from the UV island's edges, the tube's ends) the two smoothings agree
  // closely: both are local averages of the same face weights.
  double sum = 0;
  size_t n = 0;
  float worst = 0;
  for (uint32_t v = 0; v < point.size(); ++v) {
    const float u = uv[2 * v], w = uv[2 * v + 1];
    if (on_seam[v] || u < 0.15f || u > 0.85f || w < 0.15f || w > 0.85f) continue;
    const float d = std::abs(angle[v] - texture[v]);
    sum += d;
    ++n;
    worst = std::max(worst, d);
  }
  ASSERT_GT(n, 50u);
  if (std::getenv("WRINKLES_TEST_VERBOSE"))
    std::printf("seam points %zu, seam split %g; interior: %zu vertices, mean |angle - texture| %g, max %g\n",
                seam_points, double(seam_split), n, sum / double(n), double(worst));
  EXPECT_LT(sum / double(n), 0.03);
  EXPECT_LT(worst, 0.1f);
}

}  // namespace
}  // namespace wr::gl::test
