// PNG files in and out (libpng), 8 or 16 bits per channel, 1 to 4 channels. Untrusted input is checked
// here: every failure is one line naming the file and the cause.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "wrinkles/composite.h"

namespace wr::io {

struct Image {
  uint32_t width = 0, height = 0;
  uint32_t channels = 0;        // 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA
  uint32_t bits = 8;            // 8 or 16 (16-bit samples in native byte order)
  std::vector<uint8_t> pixels;  // packed rows

  ImageView view() const { return {pixels.data(), width, height, channels, bits, 0}; }
};

// Reads a PNG as it is stored: palette images become RGB or RGBA, gray below 8 bits becomes 8-bit,
// a tRNS chunk becomes an alpha channel; 8- and 16-bit depths are kept. Returns ok, else a code and
// the message (status.h), e.g. "maps/base.png: not a PNG file" or "maps/base.png: truncated (file ends early)".
// Images over max_pixels are refused before any large allocation.
Status read_png(const std::string& path, Image& out, uint64_t max_pixels = uint64_t(1) << 28);

// The same from bytes in memory (an image embedded in another file); `name` is what messages call it.
Status read_png_memory(std::span<const uint8_t> bytes, const std::string& name, Image& out,
                       uint64_t max_pixels = uint64_t(1) << 28);

// Writes `image` atomically: to a temporary file beside `path`, then renamed over it, so an
// interrupted or failed write never leaves a partial file. Returns ok or a code and the message.
Status write_png(const std::string& path, const ImageView& image);

}  // namespace wr::io
