#include <algorithm>
// libFuzzer target: wr::load_topology on arbitrary bytes must return an error or a topology that
// the per-frame kernel can run on (checked by running one frame on it).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wr::Topology topology;
  if (!wr::load_topology(topology, {data, size})) return 0;
  // Accepted: one frame must run without touching memory it does not own (ASan watches), at
  // arbitrary positions (a ramp, so faces have areas).
  if (topology.vertex_count() > (1u << 20)) return 0;
  std::vector<float> positions(3 * topology.vertex_count());
  for (size_t i = 0; i < positions.size(); ++i) positions[i] = float(i % 7) * 0.25f + float(i % 3);
  std::vector<float> weights(topology.vertex_count()), faces(topology.face_count());
  wr::WeightScratch scratch(topology, 2);
  const wr::WeightTasks tasks = wr::begin_weights(weights, faces, topology, positions.data(), 0, {}, scratch);
  for (size_t b = 0; b < tasks.block_count(); ++b) tasks.run_block(b, unsigned(b % 2));
  for (size_t c = 0; c < tasks.shared_count(); ++c) tasks.run_shared(c);
  (void)tasks.finish();
  // And it saves back to the same bytes.
  const std::vector<unsigned char> again = wr::save_topology(topology);
  if (again.size() != size || !std::equal(again.begin(), again.end(), data)) __builtin_trap();
  return 0;
}
