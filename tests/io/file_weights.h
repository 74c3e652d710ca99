// Helpers of the io tests that read real files: a file's first deformed instance weighed at a time,
// its rest positions, and small hand-written files.
#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "../temp_folder.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/weights.h"

#include <gtest/gtest.h>

namespace wr::io::test {

using wr::test::TempFolder;

inline const std::string kAssets = std::string(WRINKLES_SOURCE_DIR) + "/assets/";

// The dynamic weights of the file's first deformed instance at `time` of its first animation.
inline std::vector<float> weights_of(const std::string& path, float time) {
  Scene scene;
  EXPECT_EQ(load_gltf(path, scene).message, "");
  const std::vector<int> nodes = deformed_instances(scene);
  if (nodes.empty()) return {};
  std::vector<std::string> warnings;
  const InstanceMesh inst = make_instance_mesh(scene, nodes[0], BiasSource::attribute, warnings);
  Topology topo;
  EXPECT_TRUE(build_topology(topo, inst.indices, inst.rest.data(), inst.vertex_count(), 0));
  Pose pose;
  evaluate_pose(scene, 0, time, pose);
  std::vector<std::vector<float>> per_primitive;
  deform_instance(scene, nodes[0], pose, per_primitive);
  std::vector<float> deformed, w(inst.vertex_count());
  concatenate(per_primitive, deformed);
  WeightScratch scratch(topo, 1);
  compute_weights(w, {}, topo, deformed.data(), 0, {}, scratch);
  return w;
}

// Writes `text` as the file NAME in `dir`; returns its path.
inline std::string write_text(const TempFolder& dir, const char* name, const std::string& text) {
  const std::string path = dir / name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Rest positions of the first deformed instance.
inline std::vector<float> rest_of(const std::string& path) {
  Scene scene;
  EXPECT_EQ(load_gltf(path, scene).message, "");
  std::vector<std::string> warnings;
  return make_instance_mesh(scene, deformed_instances(scene).at(0), BiasSource::attribute, warnings).rest;
}

}  // namespace wr::io::test
