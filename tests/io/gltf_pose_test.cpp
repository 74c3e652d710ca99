// Evaluating a scene at a time (src/io/gltf_pose.cpp): node hierarchies, the joint matrices composed in
// double, and linear blend skinning, on a two-joint strip (gltf_builder.h) worked out on paper.
// (Animation sampling itself: gltf_test.cpp, RotationsInterpolateOnTheShortArc...)
#include <gtest/gtest.h>

#include <cmath>

#include "../temp_folder.h"
#include "gltf_builder.h"
#include "wrinkles/io/gltf.h"

namespace wr::io {
namespace {

TEST(GltfPose, WorldTransformsComposeParentsFirst) {
  wr::test::TempFolder dir;
  test::GltfBuilder b;
  b.vec3({0, 0, 0});  // tinygltf refuses an empty buffer: one unused accessor
  // root translated by (1, 0, 0) and scaled by 2; its child translated by (0, 1, 0) in root space,
  // so the child's world position is (1, 2, 0) (the parent's scale applies to the child's offset).
  const int child = b.node({{"name", "child"}, {"translation", {0, 1, 0}}});
  const int root =
      b.node({{"name", "root"}, {"translation", {1, 0, 0}}, {"scale", {2, 2, 2}}, {"children", {child}}});
  b.scene({root});
  b.j["asset"] = {{"version", "2.0"}};
  b.finish();
  Scene scene;
  const Status loaded = load_gltf(b.write_gltf(dir.path.string(), "nodes"), scene);
  ASSERT_TRUE(loaded) << loaded.message;
  Pose pose;
  evaluate_pose(scene, -1, 0.0f, pose);
  const Mat4& w = pose.world[size_t(child)];
  EXPECT_FLOAT_EQ(w[12], 1.0f);
  EXPECT_FLOAT_EQ(w[13], 2.0f);
  EXPECT_FLOAT_EQ(w[14], 0.0f);
  EXPECT_FLOAT_EQ(w[0], 2.0f);  // the scale is inherited
}

TEST(GltfPose, SkinningAtTheRestPoseGivesTheRestPositions) {
  // Joint matrices are world(joint) * inverseBind, taken relative to the mesh's anchor; at the bind
  // pose world(joint) * inverseBind is the identity, so the skinned positions are the rest positions
  // less the anchor (its rest bounding-box centre), and `display` puts them back.
  wr::test::TempFolder dir;
  test::GltfBuilder b = test::skinned_strip();
  Scene scene;
  ASSERT_TRUE(load_gltf(b.write_glb(dir.path.string(), "strip"), scene));
  const int node = deformed_instances(scene).at(0);
  Pose pose;
  evaluate_pose(scene, -1, 0.0f, pose);  // no animation: the nodes as stored
  std::vector<std::vector<float>> positions;
  deform_instance(scene, node, pose, positions);
  const Primitive& p = scene.meshes[size_t(scene.nodes[size_t(node)].mesh)].primitives[0];
  ASSERT_EQ(positions[0].size(), p.positions.size());
  const SkinningPose skin = skinning_pose(scene, node, pose);
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (size_t i = 0; i < p.positions.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], p.positions[i]);
    hi[i % 3] = std::max(hi[i % 3], p.positions[i]);
  }
  for (size_t k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(skin.rest_origin[k], 0.5f * (lo[k] + hi[k])) << k;
  for (size_t i = 0; i < p.positions.size(); ++i) {
    EXPECT_NEAR(positions[0][i], p.positions[i] - skin.rest_origin[i % 3], 1e-6f) << i;
    EXPECT_NEAR(positions[0][i] + skin.display[12 + i % 3], p.positions[i], 1e-6f)
        << i;  // display: T(anchor), scale 1
  }
  EXPECT_FLOAT_EQ(skin.inv_scale, 1.0f);
}

}  // namespace
}  // namespace wr::io
