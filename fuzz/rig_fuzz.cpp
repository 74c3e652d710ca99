// libFuzzer target for the rig file reader (io/rig.h): any text gives a rig or one line with a JSON
// path, and evaluating a loaded rig's weights stays within [-1, 1].
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "wrinkles/io/rig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wr::io::Rig rig;
  // Files resolve against the seed folder's stand-ins (fuzz/corpus/rig/files), when run from the
  // repository root; elsewhere they are missing, which is an error path worth fuzzing too.
  const std::string error = wr::io::load_rig_text({reinterpret_cast<const char*>(data), size}, "fuzz.json",
                                                  "fuzz/corpus/rig/files", rig)
                                .message;
  if (!error.empty()) {
    if (error.find('\n') != std::string::npos || error.rfind("fuzz.json: ", 0) != 0) std::abort();
    return 0;
  }
  const std::vector<std::string> names = {"a", "b"};
  const std::vector<float> weights = {0.5f, 1.0f};
  wr::io::CaptureTake take;
  if (!wr::io::parse_capture("time,jawOpen,browInnerUp\n0,0,1\n1,1,0\n", "take.csv", 30.0f, take))
    std::abort();
  const wr::io::SourceInputs inputs{&names, &weights, &take};
  for (const wr::io::Region& r : rig.regions) {
    const float w = wr::io::evaluate(r.weight, 0.7f, inputs);
    if (!(w >= -1.0f && w <= 1.0f)) std::abort();
  }
  for (float a : wr::io::map_weights_at(rig, 0.7f, inputs, rig.top_k))
    if (!(a >= 0.0f && a <= 1.0f)) std::abort();
  return 0;
}
