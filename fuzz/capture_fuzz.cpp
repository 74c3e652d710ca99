// libFuzzer target for facial-capture takes (io/capture.h): any bytes give a take or one line naming
// the file (and the line), and sampling a take anywhere stays finite.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "wrinkles/io/capture.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wr::io::CaptureTake take;
  const wr::Status s =
      wr::io::parse_capture({reinterpret_cast<const char*>(data), size}, "take.csv", 30.0f, take);
  if (!s) {
    if (s.message.find('\n') != std::string::npos || s.message.rfind("take.csv", 0) != 0 ||
        !take.times.empty())
      std::abort();
    return 0;
  }
  if (take.times.empty() || take.values.size() != take.times.size() * take.arkit.size()) std::abort();
  for (size_t i = 1; i < take.times.size(); ++i)
    if (!(take.times[i] >= take.times[i - 1])) std::abort();
  for (int k = 0; k < 52; ++k)
    for (float t : {-1.0f, 0.0f, 0.37f, take.duration(), take.duration() + 1.0f})
      if (!std::isfinite(take.sample(k, t))) std::abort();
  return 0;
}
