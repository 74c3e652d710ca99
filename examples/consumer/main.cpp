// An engine's frame loop in miniature: cook the topology once (offline), load it at run time, and run
// each frame's weights as tasks on the engine's own threads (here: two std::threads).
#include <cstdio>
#include <thread>
#include <vector>

#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

int main() {
  // A unit square of two triangles; the frame squashes it to half its height.
  const std::vector<uint32_t> indices = {0, 1, 2, 0, 2, 3};
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  wr::Topology built, topology;
  if (wr::Status s = wr::build_topology(built, indices, rest.data(), 4, 0); !s) {
    std::printf("%s\n", s.message.c_str());
    return 1;
  }
  const std::vector<unsigned char> cooked = wr::save_topology(built);  // e.g. written by the asset pipeline
  if (wr::Status s = wr::load_topology(topology, cooked); !s) {
    std::printf("%s\n", s.message.c_str());
    return 1;
  }

  std::vector<float> deformed = rest, weights(4);
  for (size_t v = 0; v < 4; ++v) deformed[3 * v + 1] *= 0.5f;
  wr::WeightScratch scratch(topology, 2);
  const wr::WeightTasks tasks = wr::begin_weights(weights, {}, topology, deformed.data(), 0, {}, scratch);
  auto stage = [&](unsigned worker) {
    for (size_t i = worker; i < tasks.block_count(); i += 2) tasks.run_block(i, worker);
  };
  std::thread a(stage, 0u), b(stage, 1u);
  a.join();
  b.join();
  for (size_t i = 0; i < tasks.shared_count(); ++i) tasks.run_shared(i);
  tasks.finish();
  std::printf("compress weights: %g %g %g %g\n", weights[0], weights[1], weights[2], weights[3]);
  return weights[0] == 0.5f ? 0 : 1;  // area halved: s = (A - A') / A = 0.5 at every vertex
}
