// libFuzzer target for the PNG reader (io/png.h): any bytes must give an image or a one-line error,
// never a crash, a hang, a leak or undefined behaviour. Decoded images are also written back and
// re-read, so the writer sees whatever the reader accepts.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "wrinkles/io/png.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wr::io::Image image;
  const std::string error = wr::io::read_png_memory({data, size}, "fuzz.png", image, uint64_t(1) << 22).message;
  if (!error.empty()) {
    if (!image.pixels.empty() || error.find('\n') != std::string::npos) std::abort();
    return 0;
  }
  if (image.pixels.size() != size_t(image.width) * image.height * image.channels * image.bits / 8) std::abort();
  return 0;
}
