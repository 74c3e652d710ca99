// Precision::compact against the exact kernel on every real file of the project, through the same
// pipeline as `wrinkles weights` (load, pose, deform, compute_weights): the largest difference over
// every deformed node at nine times of its first animation, and at the rest pose. The bound is the one
// docs/definition.md ("Compact precision") states; WRINKLES_TEST_VERBOSE=1 prints each file's figure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/weights.h"

namespace wr::io {
namespace {

struct Difference {
  double posed = 0;  // the largest |compact - exact| over the animation's frames
  double rest = 0;   // the largest |compact| at the rest pose (exact gives 0 there)
};

Difference compact_against_exact(const std::string& path) {
  Scene scene;
  EXPECT_EQ(load_gltf(path, scene).message, "") << path;
  const float end = scene.animations.empty() ? 0.0f : scene.animations[0].duration;
  Difference d;
  ThreadPool pool(2);
  for (int node : deformed_instances(scene)) {
    std::vector<std::string> warnings;
    const InstanceMesh inst = make_instance_mesh(scene, node, BiasSource::none, warnings);
    Topology topo;
    EXPECT_TRUE(build_topology(topo, inst.indices, inst.rest.data(), inst.vertex_count(), 0));
    WeightScratch scratch(topo, pool.size());
    std::vector<float> exact(inst.vertex_count()), compact(inst.vertex_count()), one(inst.vertex_count());
    WeightParams compact_params;
    compact_params.precision = Precision::compact;
    compute_weights(compact, {}, topo, inst.rest.data(), 0, compact_params, scratch, &pool);
    for (float w : compact) d.rest = std::max(d.rest, double(std::fabs(w)));
    for (int k = 0; k <= 8; ++k) {
      Pose pose;
      evaluate_pose(scene, 0, end * float(k) / 8.0f, pose);
      std::vector<std::vector<float>> per;
      deform_instance(scene, node, pose, per);
      std::vector<float> deformed;
      concatenate(per, deformed);
      compute_weights(exact, {}, topo, deformed.data(), 0, {}, scratch, &pool);
      compute_weights(compact, {}, topo, deformed.data(), 0, compact_params, scratch, &pool);
      // Any thread count gives the same bits in compact mode too.
      compute_weights(one, {}, topo, deformed.data(), 0, compact_params, scratch);
      EXPECT_EQ(0, std::memcmp(one.data(), compact.data(), one.size() * sizeof(float))) << path;
      for (size_t v = 0; v < exact.size(); ++v)
        d.posed = std::max(d.posed, std::fabs(double(compact[v]) - double(exact[v])));
    }
  }
  return d;
}

TEST(Compact, EveryRealFileStaysWithinTheBoundOfExact) {
  for (const char* name :
       {"blender/character.glb", "blender/character_no_morphs.glb", "blender/sleeve.glb",
        "blender/sleeve_scaled.glb", "blender/sleeve_tangents.glb", "blender/squash.glb",
        "blender/face/face.glb", "compressed/character_draco.glb", "compressed/character_meshopt.glb",
        "compressed/character_quantized.glb", "compressed/sleeve_draco.glb", "compressed/sleeve_meshopt.glb",
        "compressed/sleeve_meshopt_cc.gltf", "compressed/sleeve_meshopt_cf.glb",
        "compressed/sleeve_quantized.glb"}) {
    const Difference d = compact_against_exact(std::string(WRINKLES_SOURCE_DIR) + "/assets/" + name);
    if (std::getenv("WRINKLES_TEST_VERBOSE"))
      std::printf("%s: compact - exact %.3g posed, %.3g at rest\n", name, d.posed, d.rest);
    EXPECT_LT(d.posed, 2e-4) << name;
    EXPECT_LT(d.rest, 2e-4) << name;
  }
}

}  // namespace
}  // namespace wr::io
