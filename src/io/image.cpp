#include "wrinkles/io/image.h"

#include <stb_image.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

namespace wr::io {

namespace {

bool is_jpeg(std::span<const uint8_t> b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }
bool is_png(std::span<const uint8_t> b) { return b.size() >= 8 && std::memcmp(b.data(), "\x89PNG\r\n\x1a\n", 8) == 0; }

std::string read_jpeg_memory(std::span<const uint8_t> bytes, const std::string& name, Image& out, uint64_t max_pixels) {
  if (bytes.size() > 0x7fffffff) return name + ": file too large";
  int width = 0, height = 0, channels = 0;
  if (!stbi_info_from_memory(bytes.data(), int(bytes.size()), &width, &height, &channels))
    return name + ": not a readable JPEG file (" + std::string(stbi_failure_reason() ? stbi_failure_reason() : "unknown error") + ")";
  if (width <= 0 || height <= 0 || uint64_t(width) * uint64_t(height) > max_pixels) return name + ": image too large";
  int w = 0, h = 0, c = 0;
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &c, 0), stbi_image_free);
  if (!pixels) return name + ": JPEG " + std::string(stbi_failure_reason() ? stbi_failure_reason() : "decoding failed");
  out.width = uint32_t(w), out.height = uint32_t(h), out.channels = uint32_t(c), out.bits = 8;
  out.pixels.assign(pixels.get(), pixels.get() + size_t(w) * size_t(h) * size_t(c));
  return "";
}

}  // namespace

std::string read_file_bytes(const std::string& path, std::vector<uint8_t>& bytes) {
  bytes.clear();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return path + ": is a folder, not a file";
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!file) return path + ": cannot open (" + std::strerror(errno) + ")";
  uint8_t chunk[65536];
  for (size_t got; (got = std::fread(chunk, 1, sizeof chunk, file.get())) > 0;) bytes.insert(bytes.end(), chunk, chunk + got);
  if (std::ferror(file.get())) return path + ": read error (" + std::strerror(errno) + ")";
  return "";
}

std::string read_image_memory(std::span<const uint8_t> bytes, const std::string& name, Image& out, uint64_t max_pixels) {
  out = Image{};
  if (bytes.empty()) return name + ": empty file";
  if (is_png(bytes)) return read_png_memory(bytes, name, out, max_pixels);
  if (is_jpeg(bytes)) {
    std::string error = read_jpeg_memory(bytes, name, out, max_pixels);
    if (!error.empty()) out = Image{};
    return error;
  }
  return name + ": not a PNG or JPEG file";
}

std::string read_image(const std::string& path, Image& out, uint64_t max_pixels) {
  out = Image{};
  std::vector<uint8_t> bytes;
  if (std::string error = read_file_bytes(path, bytes); !error.empty()) return error;
  return read_image_memory(bytes, path, out, max_pixels);
}

}  // namespace wr::io
