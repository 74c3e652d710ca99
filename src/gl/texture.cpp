// Texture uploads: every image layout expanded to RGBA (texture.h).
#include "wrinkles/gl/texture.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "state_guard.h"

namespace wr::gl {

Texture& Texture::operator=(Texture&& o) noexcept {
  if (this != &o) {
    if (id_) glDeleteTextures(1, &id_);
    id_ = o.id_, width_ = o.width_, height_ = o.height_, two_channel_ = o.two_channel_;
    o.id_ = 0;
  }
  return *this;
}

Texture::~Texture() {
  if (id_) glDeleteTextures(1, &id_);
}

Status Texture::upload(const io::Image& image, Kind kind) {
  const bool normal_map = kind == Kind::normal_map, color = kind == Kind::color, mipmaps = kind != Kind::mask;
  if (image.width == 0 || image.height == 0 || image.channels < 1 || image.channels > 4) return Status::failure(Result::invalid_argument, "not an image");
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (image.width > uint32_t(max_size) || image.height > uint32_t(max_size))
    return Status::failure(Result::too_large, std::to_string(image.width) + "x" + std::to_string(image.height) + " is over this GL's texture size limit (" +
           std::to_string(max_size) + ")");
  // Expanded to RGBA by channel index (missing channels 0, as the CPU composite reads them). Rows go
  // up top row first, so GL's t = 0 is the image's top row: exactly glTF's UV convention ((0, 0) is
  // the image's top-left corner), with no flip.
  const size_t W = image.width, H = image.height, C = image.channels, bytes = color ? 1 : image.bits / 8, in_bytes = image.bits / 8;
  std::vector<uint8_t> rgba(W * H * 4 * bytes, 0);
  for (size_t y = 0; y < H; ++y) {
    const uint8_t* src = image.pixels.data() + y * W * C * bytes;
    uint8_t* dst = rgba.data() + y * W * 4 * bytes;
    for (size_t x = 0; x < W; ++x)
      for (size_t c = 0; c < C; ++c) {
        // Colour keeps 8 bits (the top byte of a native 16-bit sample); gray (and gray + alpha)
        // spreads to RGB, and a colour without alpha is opaque.
        const uint8_t* s = src + (C * x + c) * in_bytes;
        if (!color) std::memcpy(dst + (4 * x + c) * bytes, s, bytes);
        else {
          uint16_t wide = 0;
          if (in_bytes == 2) std::memcpy(&wide, s, 2);
          const uint8_t v = in_bytes == 2 ? uint8_t(wide >> 8) : s[0];
          const bool gray = C <= 2;
          if (gray && c == 0) dst[4 * x] = dst[4 * x + 1] = dst[4 * x + 2] = v;
          else if (gray) dst[4 * x + 3] = v;
          else dst[4 * x + c] = v;
        }
      }
    if (color && (C == 1 || C == 3))
      for (size_t x = 0; x < W; ++x) dst[4 * x + 3] = 0xff;
    if (normal_map && C == 2)
      for (size_t x = 0; x < W; ++x) std::memset(dst + (4 * x + 2) * bytes, 0xff, bytes);
  }
  const detail::StateGuard guard;
  if (id_) glDeleteTextures(1, &id_);
  glCreateTextures(GL_TEXTURE_2D, 1, &id_);
  const GLsizei levels = mipmaps ? GLsizei(1 + std::floor(std::log2(double(std::max(W, H))))) : 1;
  glTextureStorage2D(id_, levels, color ? GL_SRGB8_ALPHA8 : image.bits == 16 ? GL_RGBA16 : GL_RGBA8, GLsizei(W), GLsizei(H));
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTextureSubImage2D(id_, 0, 0, 0, GLsizei(W), GLsizei(H), GL_RGBA, bytes == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_BYTE,
                      rgba.data());
  if (mipmaps) glGenerateTextureMipmap(id_);
  glTextureParameteri(id_, GL_TEXTURE_MIN_FILTER, mipmaps ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
  glTextureParameteri(id_, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  const GLint wrap = mipmaps ? GL_REPEAT : GL_CLAMP_TO_EDGE;
  glTextureParameteri(id_, GL_TEXTURE_WRAP_S, wrap);
  glTextureParameteri(id_, GL_TEXTURE_WRAP_T, wrap);
  width_ = image.width, height_ = image.height;
  two_channel_ = normal_map && C == 2;
  return {};
}

Status Texture::upload_normal_map(const io::Image& image) { return upload(image, Kind::normal_map); }
Status Texture::upload_mask(const io::Image& image) { return upload(image, Kind::mask); }
Status Texture::upload_color(const io::Image& image) { return upload(image, Kind::color); }

Status Texture::make_flat_normal() {
  io::Image flat;
  flat.width = flat.height = 1, flat.channels = 3, flat.bits = 8, flat.pixels = {128, 128, 255};
  return upload(flat, Kind::normal_map);
}

}  // namespace wr::gl
