// libFuzzer target for the glTF importer (io/gltf.h): any bytes, as .gltf JSON or .glb, must give a
// scene or a one-line error; a scene that loads is evaluated and its dynamic weights computed, so
// whatever the validation lets through is exercised downstream too.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wr::io::Scene scene;
  // External files resolve against a folder that does not exist, so inputs cannot read the disk.
  const std::string error =
      wr::io::load_gltf_memory({data, size}, "fuzz.gltf", "/nonexistent-wrinkles-fuzz", scene).message;
  if (!error.empty()) {
    if (error.find('\n') != std::string::npos || error.rfind("fuzz.gltf: ", 0) != 0) std::abort();
    return 0;
  }
  wr::io::Pose pose;
  wr::io::evaluate_pose(scene, scene.animations.empty() ? -1 : 0, 0.5f, pose);
  for (int node : wr::io::deformed_instances(scene)) {
    std::vector<std::string> warnings;
    const wr::io::InstanceMesh inst =
        wr::io::make_instance_mesh(scene, node, wr::io::BiasSource::attribute, warnings);
    if (inst.vertex_count() > 200000) continue;
    wr::Topology topo;
    if (!wr::build_topology(topo, inst.indices, inst.rest.data(), inst.vertex_count(), 0))
      std::abort();  // validated indices
    std::vector<std::vector<float>> per;
    wr::io::deform_instance(scene, node, pose, per);
    std::vector<float> deformed, weights(inst.vertex_count());
    wr::io::concatenate(per, deformed);
    if (deformed.size() != inst.rest.size()) std::abort();
    wr::WeightScratch scratch(topo, 1);
    wr::compute_weights(weights, {}, topo, deformed.data(), 0, {}, scratch);
    for (float w : weights)
      if (!(w >= -1.0f && w <= 1.0f)) std::abort();
  }
  return 0;
}
