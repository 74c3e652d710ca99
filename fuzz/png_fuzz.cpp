// libFuzzer target for the image readers (io/image.h: PNG through libpng, JPEG through stb_image):
// any bytes must give an image or a one-line error, never a crash, a hang, a leak or undefined
// behaviour, and an image that is read keeps the decoded-size budget (the pixel limit given here, at
// most kMaxDecodedBytes, and past 64 MiB at most kMaxDecodeRatio bytes per input byte).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "wrinkles/io/image.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wr::io::Image image;
  const uint64_t max_pixels = uint64_t(1) << 22;
  const std::string error = wr::io::read_image_memory({data, size}, "fuzz.img", image, max_pixels).message;
  if (!error.empty()) {
    if (!image.pixels.empty() || error.find('\n') != std::string::npos || error.size() > 400) std::abort();
    return 0;
  }
  const uint64_t decoded = image.pixels.size();
  if (decoded != uint64_t(image.width) * image.height * image.channels * image.bits / 8) std::abort();
  if (uint64_t(image.width) * image.height > max_pixels || decoded > wr::io::kMaxDecodedBytes) std::abort();
  if (decoded > (uint64_t(64) << 20) && decoded > wr::io::kMaxDecodeRatio * size) std::abort();
  return 0;
}
