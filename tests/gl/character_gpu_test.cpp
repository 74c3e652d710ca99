// A character on the GPU (src/gl/character_gpu.cpp): every part uploaded with its own base map, the
// deformed ones weighted like the CPU core, and the bounds covering every part where it is shown.
#include <cmath>

#include "gl_fixture.h"
#include "wrinkles/gl/character_gpu.h"
#include "wrinkles/io/character.h"

namespace wr::gl::test {
namespace {

using CharacterOnGpu = GlTest;

TEST_F(CharacterOnGpu, EveryPartUploadsAndTheDeformedOnesWeighLikeTheCpu) {
  io::Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(io::load_character(asset("character.glb"), c, warnings).message, "");
  CharacterGpu gpu;
  ASSERT_EQ(gpu.upload(c, Smoothing::angle).message, "");
  ASSERT_EQ(gpu.parts.size(), c.parts.size());
  EXPECT_EQ(gpu.bases.size(), c.bases.size());
  io::Pose pose;
  io::evaluate_pose(c.scene, 0, 0.5f, pose);
  gpu.set_pose(c, pose);
  gpu.update_weights(*renderer_, {.path = WeightPath::compute});
  size_t deformed = 0;
  for (size_t i = 0; i < c.parts.size(); ++i) {
    const io::CharacterPart& part = c.parts[i];
    ASSERT_EQ(gpu.parts[i]->mesh.vertex_count(), part.mesh.vertex_count());
    if (!part.deformed) continue;
    ++deformed;
    // The CPU core on the same instance and pose (the independent path).
    std::vector<std::vector<float>> per_primitive;
    io::deform_instance(c.scene, part.node, pose, per_primitive);
    std::vector<float> positions, cpu(part.mesh.vertex_count()), gpu_weights;
    io::concatenate(per_primitive, positions);
    WeightScratch scratch(gpu.parts[i]->topology, 1);
    compute_weights(cpu, {}, gpu.parts[i]->topology, positions.data(), 0, {}, scratch);
    renderer_->read_vertex_weights(gpu.parts[i]->mesh, gpu_weights);
    ASSERT_EQ(gpu_weights.size(), cpu.size());
    for (size_t v = 0; v < cpu.size(); ++v) ASSERT_NEAR(gpu_weights[v], cpu[v], 1e-5f) << "part " << i << " vertex " << v;
  }
  EXPECT_GT(deformed, 0u);
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  expand_bounds(c, pose, lo, hi);
  for (int k = 0; k < 3; ++k) EXPECT_LT(lo[k], hi[k]) << "axis " << k;
}

TEST_F(CharacterOnGpu, AnUnreadableMapIsNamedWithItsFile) {
  io::Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(io::load_character(asset("sleeve.glb"), c, warnings).message, "");
  c.bases.push_back(io::Image{});  // an empty image where a base map should be
  c.bases.back().width = 1u << 20, c.bases.back().height = 1, c.bases.back().channels = 3;
  c.bases.back().pixels.assign(size_t(3) << 20, 128);
  CharacterGpu gpu;
  const Status s = gpu.upload(c, Smoothing::angle);
  EXPECT_EQ(s.code, Result::too_large);
  EXPECT_EQ(s.message.rfind(c.path + ": base normal map: ", 0), 0u) << s.message;
}

}  // namespace
}  // namespace wr::gl::test
