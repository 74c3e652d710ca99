// Writing a .glb (src/io/gltf_write.cpp): what is written reads back the same through the importer,
// and a write that cannot happen leaves nothing.
#include "wrinkles/io/gltf_write.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../temp_folder.h"
#include "wrinkles/io/gltf.h"

namespace wr::io {
namespace {

ExportScene two_bone_quad() {
  ExportScene s;
  s.mesh_name = "quad";
  s.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  s.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  s.uvs = {0, 1, 1, 1, 1, 0, 0, 0};
  s.indices = {0, 1, 2, 0, 2, 3};
  s.joints = {0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  s.weights = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  ExportJoint root{.name = "root"}, tip{.name = "tip", .parent = 0, .translation = {0, 1, 0}};
  tip.inverse_bind[13] = -1;  // the tip's bind pose is 1 up
  s.skeleton = {root, tip};
  const float h = std::sqrt(0.5f);
  s.animation_name = "bend";
  s.rotations = {{.joint = 1, .times = {0, 1}, .rotations = {0, 0, 0, 1, h, 0, 0, h}}};
  return s;
}

TEST(GltfWrite, WhatIsWrittenReadsBack) {
  wr::test::TempFolder dir;
  const std::string path = (dir.path / "quad.glb").string();
  ASSERT_TRUE(write_glb(path, two_bone_quad()));
  Scene scene;
  ASSERT_EQ(load_gltf(path, scene).message, "");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Primitive& p = scene.meshes[0].primitives[0];
  EXPECT_EQ(p.positions, two_bone_quad().positions);
  EXPECT_EQ(p.uv0, two_bone_quad().uvs);
  EXPECT_EQ(p.indices, two_bone_quad().indices);
  EXPECT_EQ(p.influences, 4u);
  ASSERT_EQ(scene.skins.size(), 1u);
  EXPECT_EQ(scene.skins[0].joints.size(), 2u);
  EXPECT_EQ(scene.skins[0].inverse_bind[1][13], -1.0f);
  ASSERT_EQ(scene.animations.size(), 1u);
  EXPECT_EQ(scene.animations[0].name, "bend");
  EXPECT_FLOAT_EQ(scene.animations[0].duration, 1.0f);
  EXPECT_EQ(scene.nodes[1].parent, 0);  // the tip hangs under the root
  EXPECT_EQ(deformed_instances(scene).size(), 1u);
}

TEST(GltfWrite, AnUnwritablePathIsAnErrorAndLeavesNothing) {
  wr::test::TempFolder dir;
  const std::string path = (dir.path / "missing" / "quad.glb").string();
  const Status s = write_glb(path, two_bone_quad());
  EXPECT_EQ(s.code, Result::io_error);
  EXPECT_EQ(s.message.rfind(path + ": ", 0), 0u) << s.message;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "missing"));
}

}  // namespace
// Further clips (ExportScene::more_animations) follow the first, by name, each with its duration.
TEST(GltfWrite, MoreAnimationsFollowTheFirst) {
  wr::test::TempFolder dir;
  ExportScene s = two_bone_quad();
  s.more_animations.push_back(
      {"twist", {{.joint = 1, .times = {0, 2}, .rotations = {0, 0, 0, 1, 0, 1, 0, 0}}}});
  const std::string path = (dir.path / "quad.glb").string();
  ASSERT_TRUE(write_glb(path, s));
  Scene scene;
  ASSERT_EQ(load_gltf(path, scene).message, "");
  ASSERT_EQ(scene.animations.size(), 2u);
  EXPECT_EQ(scene.animations[0].name, "bend");
  EXPECT_EQ(scene.animations[1].name, "twist");
  EXPECT_FLOAT_EQ(scene.animations[1].duration, 2.0f);
}

}  // namespace wr::io
