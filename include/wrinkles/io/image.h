// One image reader for every map, mask and texture: PNG (8 or 16 bits, through
// libpng, io/png.h) and JPEG (baseline and progressive, 8 bits, through stb_image), told apart by their
// first bytes, not by the file name. Anything else is "not a PNG or JPEG file".
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "wrinkles/io/png.h"

namespace wr::io {

// Reads a PNG (as read_png does) or a JPEG (1 or 3 channels, 8 bits, as stored). Returns ok or a code and one
// line naming the file and the cause; images over max_pixels are refused before they are decoded.
Status read_image(const std::string& path, Image& out, uint64_t max_pixels = uint64_t(1) << 28);

// The decoded-size budget every image reader checks from the file's header, before decoding: at most
// max_pixels pixels (2^28 by default), at most kMaxDecodedBytes bytes decoded (1 GiB), and, past
// 64 MiB decoded, at most kMaxDecodeRatio decoded bytes per byte of the file (a PNG's deflate cannot
// exceed about 1032:1; a larger ratio is a truncated file or a decompression bomb). Ok, or too_large
// and "NAME: why", with the sizes and the limit.
inline constexpr uint64_t kMaxDecodedBytes = uint64_t(1) << 30;
inline constexpr uint64_t kMaxDecodeRatio = 2048;
Status check_decoded_size(const std::string& name, uint64_t width, uint64_t height, uint64_t channels,
                          uint64_t bytes_per_channel, uint64_t file_bytes, uint64_t max_pixels);
Status read_image_memory(std::span<const uint8_t> bytes, const std::string& name, Image& out,
                         uint64_t max_pixels = uint64_t(1) << 28);

// Writes an 8-bit image (1 to 4 channels; alpha is dropped, JPEG has none) as a baseline JPEG at
// `quality` (1..100) through stb_image_write, atomically (io/atomic_file.h). Ok or a code and "PATH: cause".
Status write_jpeg(const std::string& path, const ImageView& image, int quality = 95);

// The format a file name asks for by its extension (.png; .jpg or .jpeg; any case), or none.
enum class ImageFormat : uint8_t { none, png, jpeg };
ImageFormat image_format(const std::string& path);

// Writes `image` as PNG or JPEG by the extension of `path` (image_format); any other extension is an
// error naming the ones it takes.
Status write_image(const std::string& path, const ImageView& image);

// The whole file; ok or a code and "PATH: cause" (a folder: io_error, a missing file: file_not_found,
// a read error: io_error).
Status read_file_bytes(const std::string& path, std::vector<uint8_t>& bytes);

}  // namespace wr::io
