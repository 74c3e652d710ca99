#include "wrinkles/io/image.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include "wrinkles/io/atomic_file.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

namespace wr::io {

namespace {

bool is_jpeg(std::span<const uint8_t> b) {
  return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
}
bool is_png(std::span<const uint8_t> b) {
  return b.size() >= 8 && std::memcmp(b.data(), "\x89PNG\r\n\x1a\n", 8) == 0;
}

Status read_jpeg_memory(std::span<const uint8_t> bytes, const std::string& name, Image& out,
                        uint64_t max_pixels) {
  if (bytes.size() > 0x7fffffff) return Status::failure(Result::too_large, name + ": file too large");
  int width = 0, height = 0, channels = 0;
  if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &width, &height, &channels))
    return Status::failure(Result::invalid_data,
                           name + ": not a readable JPEG file (" +
                               std::string(stbi_failure_reason() ? stbi_failure_reason() : "unknown error") +
                               ")");
  if (width <= 0 || height <= 0) return Status::failure(Result::invalid_data, name + ": a JPEG of no pixels");
  if (Status e = check_decoded_size(name, uint64_t(width), uint64_t(height), uint64_t(channels), 1,
                                    bytes.size(), max_pixels);
      !e)
    return e;
  int w = 0, h = 0, c = 0;
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &c, 0), stbi_image_free);
  if (!pixels)
    return Status::failure(
        Result::invalid_data,
        name + ": JPEG " + std::string(stbi_failure_reason() ? stbi_failure_reason() : "decoding failed"));
  out.width = uint32_t(w);
  out.height = uint32_t(h);
  out.channels = uint32_t(c);
  out.bits = 8;
  out.pixels.assign(pixels.get(), pixels.get() + size_t(w) * size_t(h) * size_t(c));
  return {};
}

}  // namespace

Status check_decoded_size(const std::string& name, uint64_t width, uint64_t height, uint64_t channels,
                          uint64_t bytes_per_channel, uint64_t file_bytes, uint64_t max_pixels) {
  const uint64_t pixels = width * height, decoded = pixels * channels * bytes_per_channel;
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (pixels > max_pixels)
    return Status::failure(Result::too_large, name + ": image too large (" + size + " is " +
                                                  std::to_string(pixels) + " pixels; the limit is " +
                                                  std::to_string(max_pixels) + ")");
  if (decoded > kMaxDecodedBytes)
    return Status::failure(Result::too_large, name + ": image too large (" + size + " decodes to " +
                                                  std::to_string(decoded) + " bytes; the limit is " +
                                                  std::to_string(kMaxDecodedBytes) + ")");
  if (decoded > (uint64_t(64) << 20) && decoded > kMaxDecodeRatio * std::max<uint64_t>(file_bytes, 1))
    return Status::failure(Result::too_large,
                           name + ": its header claims " + size + " (" + std::to_string(decoded) +
                               " bytes decoded) from a file of " + std::to_string(file_bytes) +
                               " bytes, more than " + std::to_string(kMaxDecodeRatio) +
                               " to 1: a truncated file or a decompression bomb");
  return {};
}

Status read_file_bytes(const std::string& path, std::vector<uint8_t>& bytes) {
  bytes.clear();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return Status::failure(Result::io_error, path + ": is a folder, not a file");
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!file)
    return Status::failure(Result::file_not_found, path + ": cannot open (" + std::strerror(errno) + ")");
  uint8_t chunk[65536];
  for (size_t got; (got = std::fread(chunk, 1, sizeof chunk, file.get())) > 0;)
    bytes.insert(bytes.end(), chunk, chunk + got);
  if (std::ferror(file.get()))
    return Status::failure(Result::io_error, path + ": read error (" + std::strerror(errno) + ")");
  return {};
}

Status read_image_memory(std::span<const uint8_t> bytes, const std::string& name, Image& out,
                         uint64_t max_pixels) {
  out = Image{};
  if (bytes.empty()) return Status::failure(Result::data_too_short, name + ": empty file");
  if (is_png(bytes)) return read_png_memory(bytes, name, out, max_pixels);
  if (is_jpeg(bytes)) {
    Status error = read_jpeg_memory(bytes, name, out, max_pixels);
    if (!error) out = Image{};
    return error;
  }
  return Status::failure(Result::unknown_format, name + ": not a PNG or JPEG file");
}

Status write_jpeg(const std::string& path, const ImageView& image, int quality) {
  if (!image.pixels || image.width == 0 || image.height == 0 || image.channels < 1 || image.channels > 4 ||
      image.bits != 8)
    return Status::failure(Result::invalid_argument, path + ": nothing to write (JPEG takes 8-bit images)");
  // stb writes 1 (gray) or 3 (RGB) channels; alpha is dropped, gray + alpha keeps the gray.
  const size_t W = image.width, H = image.height, C = image.channels;
  const size_t row = image.row_bytes ? image.row_bytes : W * C;
  const int out_channels = C <= 2 ? 1 : 3;
  std::vector<uint8_t> packed(W * H * size_t(out_channels));
  for (size_t y = 0; y < H; ++y)
    for (size_t x = 0; x < W; ++x)
      for (int c = 0; c < out_channels; ++c)
        packed[(y * W + x) * size_t(out_channels) + size_t(c)] =
            static_cast<const uint8_t*>(image.pixels)[y * row + x * C + size_t(c)];
  AtomicFile out(path);
  if (!out.ok()) return out.error();
  const int ok = stbi_write_jpg_to_func(
      [](void* ctx, void* data, int size) { std::fwrite(data, 1, size_t(size), static_cast<FILE*>(ctx)); },
      out.file(), int(W), int(H), out_channels, packed.data(), std::clamp(quality, 1, 100));
  if (!ok) return Status::failure(Result::io_error, path + ": JPEG encoding failed");
  return out.commit();
}

ImageFormat image_format(const std::string& path) {
  const size_t dot = path.find_last_of('.'), slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return ImageFormat::none;
  std::string ext = path.substr(dot);
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  if (ext == ".png") return ImageFormat::png;
  if (ext == ".jpg" || ext == ".jpeg") return ImageFormat::jpeg;
  return ImageFormat::none;
}

Status write_image(const std::string& path, const ImageView& image) {
  switch (image_format(path)) {
    case ImageFormat::png:
      return write_png(path, image);
    case ImageFormat::jpeg:
      return write_jpeg(path, image);
    case ImageFormat::none:
      break;
  }
  return Status::failure(Result::unknown_format,
                         path + ": the name must end in .png, .jpg or .jpeg (the format is chosen by it)");
}

Status read_image(const std::string& path, Image& out, uint64_t max_pixels) {
  out = Image{};
  std::vector<uint8_t> bytes;
  if (Status error = read_file_bytes(path, bytes); !error) return error;
  return read_image_memory(bytes, path, out, max_pixels);
}

}  // namespace wr::io
