// The core's check without GoogleTest (the embedding contract: the core builds and tests with CMake, a
// C++20 compiler and meshoptimizer only). Expected values on paper: a unit right triangle scaled
// by k in the plane has area k^2 / 2, so s_f = 1 - k^2 and, with one face, every vertex gets s_f.
#include <cassert>
#include <cmath>
#include <cstdio>
#include <vector>

#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

int main() {
  const std::vector<uint32_t> indices = {0, 1, 2};
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  wr::Topology topology;
  if (!wr::build_topology(topology, indices, rest.data(), 3, 0)) {
    std::puts("build_topology failed");
    return 1;
  }
  wr::WeightScratch scratch(topology, 1);
  std::vector<float> weights(3);
  int failures = 0;
  for (float k : {0.5f, 1.0f, 1.25f}) {
    std::vector<float> deformed = rest;
    for (float& x : deformed) x *= k;
    wr::compute_weights(weights, {}, topology, deformed.data(), 0, {}, scratch);
    const float expected = std::fmax(-1.0f, 1.0f - k * k);
    for (float w : weights)
      if (std::fabs(w - expected) > 1e-6f) {
        std::printf("k = %g: weight %g, expected %g\n", double(k), double(w), double(expected));
        ++failures;
      }
  }
  // The cooked round trip gives the same bits.
  wr::Topology loaded;
  if (!wr::load_topology(loaded, wr::save_topology(topology))) {
    std::puts("load_topology failed");
    return 1;
  }
  std::vector<float> again(3);
  wr::compute_weights(again, {}, loaded, rest.data(), 0, {}, scratch);
  wr::compute_weights(weights, {}, topology, rest.data(), 0, {}, scratch);
  failures += again != weights;
  std::puts(failures ? "core smoke test FAILED" : "core smoke test passed");
  return failures != 0;
}
