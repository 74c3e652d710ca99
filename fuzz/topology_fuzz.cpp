// libFuzzer target: wr::load_topology on arbitrary bytes must return an error or a topology that
// the per-frame kernel can run on (checked by running one frame on it). A version 2 input gets its
// checksum recomputed first, so that mutations reach the validation behind it (without that, nearly
// every mutation would stop at the checksum); the input as it came is tried too.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "layout.h"  // detail::crc32c
#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace {

void run(const std::vector<unsigned char>& bytes, bool expect_same_bytes) {
  wr::Topology topology;
  if (!wr::load_topology(topology, bytes)) return;
  // Accepted: one frame must run without touching memory it does not own (ASan watches), at
  // arbitrary positions (a ramp, so faces have areas).
  if (topology.vertex_count() > (1u << 20)) return;
  std::vector<float> positions(3 * topology.vertex_count());
  for (size_t i = 0; i < positions.size(); ++i) positions[i] = float(i % 7) * 0.25f + float(i % 3);
  std::vector<float> weights(topology.vertex_count()), faces(topology.face_count());
  wr::WeightScratch scratch(topology, 2);
  const wr::WeightTasks tasks = wr::begin_weights(weights, faces, topology, positions.data(), 0, {}, scratch);
  for (size_t b = 0; b < tasks.block_count(); ++b) tasks.run_block(b, unsigned(b % 2));
  for (size_t c = 0; c < tasks.shared_count(); ++c) tasks.run_shared(c);
  (void)tasks.finish();
  // A version 2 blob saves back to the same bytes (version 1 is written as version 2).
  if (expect_same_bytes && wr::save_topology(topology) != bytes) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<unsigned char> bytes(data, data + size);
  uint32_t version = 0;
  if (size >= 12) std::memcpy(&version, data + 8, 4);
  run(bytes, version == 2);
  if (version == 2 && size >= 20) {
    const uint32_t crc = wr::detail::crc32c(std::span(bytes).first(size - 4));
    std::memcpy(bytes.data() + size - 4, &crc, 4);
    run(bytes, true);
  }
  return 0;
}
