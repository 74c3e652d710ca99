// A character on the GPU (src/gl/character_gpu.cpp): every part uploaded with its own base map, the
// deformed ones weighted like the CPU core, and the bounds covering every part where it is shown.
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../../tools/demo_scenes.h"
#include "../temp_folder.h"
#include "gl_fixture.h"
#include "character_gpu.h"
#include "character.h"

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
  EXPECT_EQ(gpu.update_weights(*renderer_, {.path = WeightPath::compute}).message, "");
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
    for (size_t v = 0; v < cpu.size(); ++v)
      ASSERT_NEAR(gpu_weights[v], cpu[v], 1e-5f) << "part " << i << " vertex " << v;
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

// A K-map rig on the GPU (the demo face: three maps, five regions over two masks, colour and
// occlusion variants on the compress map): every map, mask and layer is uploaded, and the material
// carries io::slot_weights for every region and map, the dynamic weight on the maps named stretch and
// compress.
TEST_F(CharacterOnGpu, AKMapRigUploadsEveryMapMaskAndLayer) {
  wr::test::TempFolder dir;
  tools::DemoAssets assets;
  std::vector<std::string> written, warnings;
  ASSERT_EQ(tools::write_demo_assets(dir.path.string(), assets, written), "");
  io::Character c;
  ASSERT_EQ(io::load_character(assets.face_rig, c, warnings).message, "");
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  CharacterGpu gpu;
  ASSERT_EQ(gpu.upload(c, Smoothing::angle).message, "");
  EXPECT_EQ(gpu.maps.layers(), 3u);
  EXPECT_EQ(gpu.masks.layers(), 2u);
  EXPECT_EQ(gpu.color_layers.layers(), 4u);  // the base and one per map
  EXPECT_EQ(gpu.color_variants, 0b010u);     // compress
  EXPECT_EQ(gpu.occlusion_variants, 0b010u);
  io::Pose pose;
  io::evaluate_pose(c.scene, -1, 0, pose);
  const Material m = gpu.material(c, pose, assets.face_lemon);
  EXPECT_EQ(m.map_count, 3u);
  EXPECT_EQ(m.mask_count, 2u);
  EXPECT_EQ(m.stretch_map, 0u);
  EXPECT_EQ(m.compress_map, 1u);
  const std::vector<float> a = io::slot_weights(c, pose, assets.face_lemon);
  ASSERT_EQ(a.size(), 8u * 3u);
  size_t nonzero = 0;
  for (size_t slot = 0; slot < WR_MAX_REGIONS; ++slot)
    for (size_t k = 0; k < WR_MAX_MAPS; ++k) {
      const float want = slot < 8 && k < 3 ? a[slot * 3 + k] : 0.0f;
      EXPECT_EQ(m.map_weights[k * WR_MAX_REGIONS + slot], want) << "slot " << slot << ", map " << k;
      nonzero += want > 0;
    }
  EXPECT_GE(nonzero, 5u);
  // Top-K 1 keeps one region's weights.
  const Material one = gpu.material(c, pose, assets.face_lemon, 1);
  size_t kept = 0;
  for (float w : one.map_weights) kept += w > 0;
  EXPECT_EQ(kept, 1u);
}

// What the renderer leaves out is said: variants without their base layer, more maps than it shades.
TEST_F(CharacterOnGpu, LayersWithoutABaseAndMapsPastEightAreWarnedAbout) {
  wr::test::TempFolder dir;
  tools::DemoAssets assets;
  std::vector<std::string> written;
  ASSERT_EQ(tools::write_demo_assets(dir.path.string(), assets, written), "");
  nlohmann::json rig = nlohmann::json::parse(std::ifstream(assets.face_rig));
  rig.erase("base_color");
  for (int k = 3; k < 9; ++k)
    rig["maps"].push_back({{"name", "extra" + std::to_string(k)}, {"file", "face_squint.png"}});
  const std::string path = (dir.path / "edited.rig.json").string();
  std::ofstream(path) << rig.dump();
  io::Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(io::load_character(path, c, warnings).message, "");
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("9 wrinkle maps; the renderer shades the first 8"), std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[1].find("colour variants need base_color; not shown"), std::string::npos) << warnings[1];
  CharacterGpu gpu;
  ASSERT_EQ(gpu.upload(c, Smoothing::angle).message, "");
  EXPECT_EQ(gpu.maps.layers(), 8u);
  EXPECT_EQ(gpu.color_layers.id(), 0u);
  EXPECT_EQ(gpu.occlusion_layers.layers(), 9u);  // its base and the first eight maps' variants
}

}  // namespace
}  // namespace wr::gl::test
