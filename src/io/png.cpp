// PNG through libpng's classic API. libpng reports errors by longjmp; each function that calls it keeps
// every object with a destructor outside the setjmp scope (declared before setjmp), so the jump skips
// nothing but C frames.
#include "wrinkles/io/png.h"

#include <png.h>

#include <bit>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>

#include "wrinkles/io/atomic_file.h"
#include "wrinkles/io/image.h"

namespace wr::io {
namespace {

struct ErrorState {
  char message[256] = {};
  Result code = Result::invalid_data;  // what a libpng error means, unless a check below says otherwise
};

[[noreturn]] void on_error(png_structp png, png_const_charp message) {
  auto* state = static_cast<ErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", message ? message : "unknown error");
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}  // warnings (e.g. a bad sRGB chunk) are not errors

struct Reader {
  const uint8_t* data;
  size_t size, at;
};
void read_bytes(png_structp png, png_bytep data, size_t length) {
  auto* r = static_cast<Reader*>(png_get_io_ptr(png));
  if (length > r->size - r->at) {
    static_cast<ErrorState*>(png_get_error_ptr(png))->code = Result::data_too_short;
    png_error(png, "truncated (file ends early)");
  }
  std::memcpy(data, r->data + r->at, length);
  r->at += length;
}

// Reads the whole image after the 8 signature bytes; returns false with state.message set on a
// libpng error.
bool read_png_bytes(const uint8_t* bytes, size_t size, Image& out, uint64_t max_pixels, ErrorState& state,
                    std::vector<png_bytep>& rows) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, on_error, on_warning);
  if (!png) {
    std::snprintf(state.message, sizeof state.message, "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  Reader reader{bytes, size, 8};
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    if (!state.message[0]) std::snprintf(state.message, sizeof state.message, "out of memory");
    return false;
  }
  png_set_read_fn(png, &reader, read_bytes);
  png_set_sig_bytes(png, 8);
  png_set_user_limits(png, 0x7fffffff, 0x7fffffff);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info), height = png_get_image_height(png, info);
  const int color = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
  char too_large[256] = {};
  {
    // Decoded as 8 or 16 bits, with alpha where tRNS or the colour type has it (what is read below).
    const uint64_t channels =
        (color & PNG_COLOR_MASK_COLOR ? 3 : 1) +
        ((color & PNG_COLOR_MASK_ALPHA) || png_get_valid(png, info, PNG_INFO_tRNS) ? 1 : 0);
    const Status e = check_decoded_size("", width, height, channels, depth == 16 ? 2 : 1, size, max_pixels);
    if (!e)
      std::snprintf(too_large, sizeof too_large, "%s",
                    e.message.c_str() + 2);  // without the empty name's ": "
  }                                          // (no C++ object may live across png_error's longjmp)
  if (too_large[0]) state.code = Result::too_large, png_error(png, too_large);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (depth == 16 && std::endian::native == std::endian::little) png_set_swap(png);  // PNG is big-endian
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  out.width = width;
  out.height = height;
  out.channels = png_get_channels(png, info);
  out.bits = png_get_bit_depth(png, info);
  const size_t row_bytes = png_get_rowbytes(png, info);
  if (out.bits != 8 && out.bits != 16) png_error(png, "unsupported bit depth");
  out.pixels.resize(row_bytes * height);
  rows.resize(height);
  for (png_uint_32 y = 0; y < height; ++y) rows[y] = out.pixels.data() + y * row_bytes;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

struct Writer {
  FILE* file;
  bool failed;
};
void write_bytes(png_structp png, png_bytep data, size_t length) {
  auto* w = static_cast<Writer*>(png_get_io_ptr(png));
  if (std::fwrite(data, 1, length, w->file) != length) {
    w->failed = true;
    char reason[160];
    std::snprintf(reason, sizeof reason, "write failed (%s)", std::strerror(errno ? errno : EIO));
    png_error(png, reason);
  }
}
void flush_bytes(png_structp png) { std::fflush(static_cast<Writer*>(png_get_io_ptr(png))->file); }

bool write_png_file(FILE* file, const ImageView& image, ErrorState& state, std::vector<png_bytep>& rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, on_error, on_warning);
  if (!png) {
    std::snprintf(state.message, sizeof state.message, "out of memory");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  Writer writer{file, false};
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    if (!state.message[0]) std::snprintf(state.message, sizeof state.message, "out of memory");
    return false;
  }
  png_set_write_fn(png, &writer, write_bytes, flush_bytes);
  static const int color_types[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                    PNG_COLOR_TYPE_RGBA};
  png_set_IHDR(png, info, image.width, image.height, int(image.bits), color_types[image.channels - 1],
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  if (image.bits == 16 && std::endian::native == std::endian::little) png_set_swap(png);
  const size_t row_bytes =
      image.row_bytes ? image.row_bytes : size_t(image.width) * image.channels * image.bits / 8;
  rows.resize(image.height);
  for (uint32_t y = 0; y < image.height; ++y)
    rows[y] = const_cast<png_bytep>(static_cast<const uint8_t*>(image.pixels) + y * row_bytes);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

Status read_png_memory(std::span<const uint8_t> bytes, const std::string& name, Image& out,
                       uint64_t max_pixels) {
  out = Image{};
  if (bytes.empty()) return Status::failure(Result::data_too_short, name + ": empty file");
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0)
    return Status::failure(Result::unknown_format, name + ": not a PNG file");
  ErrorState state;
  std::vector<png_bytep> rows;
  if (!read_png_bytes(bytes.data(), bytes.size(), out, max_pixels, state, rows)) {
    out = Image{};
    return Status::failure(state.code, name + ": " + state.message);
  }
  return {};
}

Status read_png(const std::string& path, Image& out, uint64_t max_pixels) {
  out = Image{};
  std::vector<uint8_t> bytes;
  if (Status error = read_file_bytes(path, bytes); !error) return error;
  return read_png_memory(bytes, path, out, max_pixels);
}

Status write_png(const std::string& path, const ImageView& image) {
  if (!image.pixels || image.width == 0 || image.height == 0 || image.channels < 1 || image.channels > 4 ||
      (image.bits != 8 && image.bits != 16))
    return Status::failure(Result::invalid_argument,
                           path + ": nothing to write (empty or unsupported image)");
  AtomicFile out(path);
  if (!out.ok()) return out.error();
  ErrorState state;
  std::vector<png_bytep> rows;
  if (!write_png_file(out.file(), image, state, rows))
    return Status::failure(Result::io_error, path + ": " + state.message);
  return out.commit();
}

}  // namespace wr::io
