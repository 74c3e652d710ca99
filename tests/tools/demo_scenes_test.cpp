// The demo's built-in scenes (tools/demo_scenes.cpp), written as files and read back through the
// io layer: the sleeve's seam welds, its elbow compresses inside and stretches outside, and the face's
// regions follow their curves, down to the baked normal map.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "../../tools/demo_scenes.h"
#include "../temp_folder.h"
#include "wrinkles/blend.h"
#include "wrinkles/composite.h"
#include "character.h"
#include "wrinkles/normal_map.h"
#include "wrinkles/procedural.h"
#include "wrinkles/strain.h"
#include "wrinkles/weights.h"

namespace wr::tools {
namespace {

struct Assets {
  wr::test::TempFolder dir;
  DemoAssets assets;
  std::vector<std::string> written;
  Assets() { EXPECT_EQ(write_demo_assets(dir.path.string(), assets, written), ""); }
};

io::Character load(const std::string& rig) {
  io::Character c;
  std::vector<std::string> warnings;
  EXPECT_EQ(io::load_character(rig, c, warnings).message, "");
  return c;
}

std::vector<float> weights_at(const io::Character& c, float time) {
  io::Pose pose;
  io::evaluate_pose(c.scene, 0, time, pose);
  std::vector<std::vector<float>> per_primitive;
  io::deform_instance(c.scene, c.node, pose, per_primitive);
  std::vector<float> deformed, w(c.parts.at(0).mesh.vertex_count());
  io::concatenate(per_primitive, deformed);
  Topology topology;
  EXPECT_TRUE(build_topology(topology, c.parts.at(0).mesh.indices, c.parts.at(0).mesh.rest.data(),
                             c.parts.at(0).mesh.vertex_count(), 0));
  WeightScratch scratch(topology, 1);
  compute_weights(w, {}, topology, deformed.data(), 0, {}, scratch);
  return w;
}

TEST(DemoScenes, SleeveSeamVerticesSharePoints) {
  Assets a;
  const io::Character c = load(a.assets.sleeve_rig);
  ASSERT_GE(c.node, 0);
  // The exported tube keeps make_tube's vertex order in the file: column `segments` is column 0's seam
  // twin (the loader's reordering is undone through file_order).
  const TubeMesh tube = make_tube({.rings = 72, .segments = 48, .radius = 0.1f, .length = 1.0f});
  ASSERT_EQ(c.parts.at(0).mesh.vertex_count(), tube.vertex_count());
  const std::vector<uint32_t> order = io::file_order(c.scene, c.parts.at(0).mesh);
  Topology topology;
  ASSERT_TRUE(build_topology(topology, c.parts.at(0).mesh.indices, c.parts.at(0).mesh.rest.data(),
                             c.parts.at(0).mesh.vertex_count(), 0));
  EXPECT_EQ(topology.point_count(), tube.vertex_count() - tube.rings);
  for (uint32_t r = 0; r < tube.rings; ++r)
    EXPECT_EQ(topology.point_ids()[order[tube.vertex(r, 0)]],
              topology.point_ids()[order[tube.vertex(r, tube.segments)]])
        << "ring " << r;
  EXPECT_EQ(c.scene.animations.at(0).name, "bend");
}

TEST(DemoScenes, SleeveInnerElbowCompressesAndOuterElbowStretchesAtFullBend) {
  Assets a;
  const io::Character c = load(a.assets.sleeve_rig);
  ASSERT_GE(c.node, 0);
  const TubeMesh tube = make_tube({.rings = 72, .segments = 48, .radius = 0.1f, .length = 1.0f});
  const std::vector<float> w = weights_at(c, a.assets.sleeve_full_bend);
  const std::vector<uint32_t> order = io::file_order(c.scene, c.parts.at(0).mesh);  // file -> instance
  // At the elbow ring: u = 0.875 faces -Z, the side the forearm swings to (inner); u = 0.375 is +Z.
  const uint32_t elbow = tube.rings / 2, inner = tube.segments * 7 / 8, outer = tube.segments * 3 / 8;
  EXPECT_GT(w[order[tube.vertex(elbow, inner)]], 0.05f);
  EXPECT_LT(w[order[tube.vertex(elbow, outer)]], -0.05f);
  // At rest nothing wrinkles, up to rounding: skinning blends two identical (identity) joint
  // transforms, and (1 - w) p + w p is p only to within an ulp or two.
  for (float x : weights_at(c, 0.0f)) ASSERT_LE(std::abs(x), 1e-5f);
}

TEST(DemoScenes, FaceRegionsFollowTheirWeights) {
  Assets a;
  const io::Character c = load(a.assets.face_rig);
  ASSERT_GE(c.node, 0);
  ASSERT_EQ(c.rig.regions.size(), 5u);
  ASSERT_EQ(c.maps.size(), 3u);  // stretch, compress, squint
  ASSERT_EQ(c.masks.size(), 2u);
  io::Pose pose;
  io::evaluate_pose(c.scene, -1, 0, pose);
  // Slot-major (io::slot_weights): a[slot * 3 + k], slot = 4 * mask + channel.
  std::vector<float> a0 = io::slot_weights(c, pose, a.assets.face_surprise);
  ASSERT_EQ(a0.size(), 8u * 3u);
  EXPECT_FLOAT_EQ(a0[0 * 3 + 0], 1.0f);  // brow_left at surprise: stretch 1
  EXPECT_FLOAT_EQ(a0[1 * 3 + 0], 1.0f);  // brow_right
  EXPECT_FLOAT_EQ(a0[0 * 3 + 1], 0.0f);
  a0 = io::slot_weights(c, pose, a.assets.face_smile);
  EXPECT_FLOAT_EQ(a0[3 * 3 + 1], 1.0f);  // the cheeks at the smile: compress 1 (the nasolabial folds)
  EXPECT_FLOAT_EQ(a0[4 * 3 + 2], 0.5f);  // the eyes (mask 1, r): half a squint
  EXPECT_FLOAT_EQ(a0[2 * 3 + 1], 0.0f);
  a0 = io::slot_weights(c, pose, a.assets.face_lemon);
  EXPECT_FLOAT_EQ(a0[2 * 3 + 1], 1.0f);  // between the brows at lemon face: compress 1
  EXPECT_FLOAT_EQ(a0[4 * 3 + 2], 1.0f);  // the eyes squint
  EXPECT_FLOAT_EQ(a0[0 * 3 + 0], 0.0f);
  a0 = io::slot_weights(c, pose, 0.0f);
  for (float w : a0) EXPECT_EQ(w, 0.0f) << "neutral at 0 s";
  // The glTF's shape keys play the same expressions: at the smile the smile's is 1 and the squint's
  // 0.5, at the lemon face the frown's and the squint's are 1.
  ASSERT_EQ(c.scene.animations.size(), 1u);
  EXPECT_EQ(c.scene.animations[0].name, "expressions");
  const io::Mesh& mesh = c.scene.meshes.at(size_t(c.scene.nodes.at(size_t(c.node)).mesh));
  ASSERT_EQ(mesh.target_names, (std::vector<std::string>{"brow_raise", "frown", "squint", "smile"}));
  for (const auto& [time, want] : {std::pair{a.assets.face_smile, std::array{0.0f, 0.0f, 0.5f, 1.0f}},
                                   std::pair{a.assets.face_lemon, std::array{0.0f, 1.0f, 1.0f, 0.3f}}}) {
    io::Pose at;
    io::evaluate_pose(c.scene, 0, time, at);
    const std::vector<float>& morph = at.morph.at(size_t(c.node));
    ASSERT_EQ(morph.size(), 4u);
    for (size_t k = 0; k < 4; ++k)
      EXPECT_NEAR(morph[k], want[k], 1e-4f) << mesh.target_names[k] << " at " << time;
  }
  // The colour layer flushes where the brows bunch: at the lemon face, between the brows is redder
  // than the base; at 0 s it is the base. There (longitude 0, latitude 15 degrees on the head's sphere)
  // make_face.py's UVs put u = 0.5 and v = 1 - 0.43 (1 - cos(pi (15 + 90) / 180)) = 0.459 (glTF's v,
  // from the top).
  ASSERT_EQ(c.color_variants.size(), 3u);
  EXPECT_TRUE(c.color_variants[0].pixels.empty());
  const io::Image& color = c.base_color;
  const io::Image& flushed = c.color_variants[1];
  const size_t at = (size_t(0.459f * float(color.height)) * color.width + color.width / 2) * 3;
  EXPECT_GT(int(flushed.pixels[at]) - int(flushed.pixels[at + 1]),
            int(color.pixels[at]) - int(color.pixels[at + 1]) + 40);

  // The cheeks at s = +1, every other region 0, baked on the CPU: where the cheeks' mask is 1 the result
  // is blend(base, compress map) (the wrinkle normal of influence 1 is the compress map itself);
  // where no mask reaches, the base passes through unchanged.
  ASSERT_GE(c.parts.at(0).base, 0);
  const io::Image& base = c.bases.at(size_t(c.parts[0].base));
  const io::Image& masks = c.masks.at(0);
  const io::Image& compress_map = c.maps.at(size_t(c.compress_map));
  ASSERT_EQ(base.width, compress_map.width);
  std::vector<float> map_weights(4 * 3, 0.0f);
  map_weights[3 * 3 + 1] = 1.0f;  // region 3 (cheeks), map 1 (compress)
  const ImageView maps[3] = {c.maps[0].view(), c.maps[1].view(), c.maps[2].view()};
  const ImageView mask_views[1] = {masks.view()};
  std::vector<uint8_t> out(size_t(base.width) * base.height * 3);
  const OutputImage image{out.data(), base.width, base.height, 3, 8, 0};
  const CompositeDesc desc{
      .base = base.view(), .maps = maps, .masks = mask_views, .map_weights = map_weights};
  ASSERT_TRUE(validate(desc, image).ok());
  composite(image, desc);
  size_t inside = 0, outside = 0;
  const uint32_t scale = base.width / masks.width;
  for (uint32_t y = 0; y < base.height; ++y)
    for (uint32_t x = 0; x < base.width; ++x) {
      // the masks' texels around this output texel (bilinear taps)
      bool all_one = true, any_mask = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int mx = std::clamp(int(x / scale) + dx, 0, int(masks.width) - 1),
                    my = std::clamp(int(y / scale) + dy, 0, int(masks.height) - 1);
          const uint8_t* m = &masks.pixels[(size_t(my) * masks.width + size_t(mx)) * 4];
          all_one &= m[3] == 255;
          any_mask |= m[0] || m[1] || m[2] || m[3];
        }
      const size_t i = (size_t(y) * base.width + x) * 3;
      const uint8_t* b = &base.pixels[i];
      if (all_one) {
        const uint8_t* k = &compress_map.pixels[i];
        const Vec3 n = blend_whiteout(decode_normal(b[0] / 255.0f, b[1] / 255.0f, b[2] / 255.0f),
                                      decode_normal(k[0] / 255.0f, k[1] / 255.0f, k[2] / 255.0f));
        uint32_t code[3];
        encode_normal(n, 255, code);
        for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(int(out[i + ch]), int(code[ch]), 1) << x << "," << y;
        ++inside;
      } else if (!any_mask) {
        for (int ch = 0; ch < 3; ++ch) ASSERT_EQ(out[i + ch], b[ch]) << x << "," << y;
        ++outside;
      }
    }
  EXPECT_GT(inside, 500u);
  EXPECT_GT(outside, 10000u);
}

// The sleeve's twist clip and directional maps (beyond the talk): at the twist's peak linear blend skinning
// pinches the elbow, so the directional measure compresses around the arm (s_u > 0) there, while at
// the bend's peak the inner elbow compresses along it (s_v > 0) more than around it; the rig names
// its compress_u and compress_v maps.
TEST(DemoScenes, SleeveTwistCompressesAroundWhereTheBendCompressesAlong) {
  Assets a;
  const io::Character c = load(a.assets.sleeve_rig);
  ASSERT_EQ(c.scene.animations.size(), 2u);
  EXPECT_EQ(c.scene.animations[1].name, "twist");
  EXPECT_GE(c.directional_maps[0], 0);  // compress_u
  EXPECT_GE(c.directional_maps[1], 0);  // compress_v
  const io::CharacterPart& part = c.parts.at(0);
  Topology topology;
  ASSERT_TRUE(
      build_topology(topology, part.mesh.indices, part.mesh.rest.data(), part.mesh.vertex_count(), 0));
  const std::vector<float> uvs = io::instance_uvs(c.scene, part.mesh);
  StrainTopology strain;
  ASSERT_TRUE(build_strain(strain, topology, part.mesh.rest.data(), 0, uvs.data(), Measure::directional));
  StrainScratch scratch(topology, strain, 1);
  auto most = [&](int animation, size_t channel) {
    io::Pose pose;
    io::evaluate_pose(c.scene, animation, a.assets.sleeve_full_bend, pose);
    std::vector<std::vector<float>> per_primitive;
    io::deform_instance(c.scene, c.node, pose, per_primitive);
    std::vector<float> deformed, w(2 * part.mesh.vertex_count());
    io::concatenate(per_primitive, deformed);
    compute_strain(w, topology, strain, deformed.data(), 0, {}, {.measure = Measure::directional}, scratch,
                   nullptr, 0);
    float m = 0;
    for (size_t v = 0; v < part.mesh.vertex_count(); ++v) m = std::max(m, w[2 * v + channel]);
    return m;
  };
  EXPECT_GT(most(1, 0), 0.1f);        // the twist pinches around
  EXPECT_GT(most(0, 1), most(0, 0));  // the bend compresses along more than around
}

}  // namespace
}  // namespace wr::tools
