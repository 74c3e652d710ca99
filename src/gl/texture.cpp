// Texture uploads: every image layout expanded to RGBA (texture.h).
#include "wrinkles/gl/texture.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "gl_errors.h"
#include "state_guard.h"

namespace wr::gl {

Texture& Texture::operator=(Texture&& o) noexcept {
  if (this != &o) {
    if (id_) glDeleteTextures(1, &id_);
    id_ = o.id_;
    width_ = o.width_;
    height_ = o.height_;
    layers_ = o.layers_;
    two_channel_ = o.two_channel_;
    o.id_ = 0;
  }
  return *this;
}

Texture::~Texture() {
  if (id_) glDeleteTextures(1, &id_);
}

namespace {

// One image as RGBA rows (top row first), `bytes` per channel: channels by index (missing ones 0, as
// the CPU composite reads them); colours and layers keep 8 bits (the top byte of a 16-bit sample),
// gray (and gray + alpha) spreads to RGB, and a colour without alpha is opaque; a two-channel normal
// map gets z = 1 (rebuilt in the shader).
std::vector<uint8_t> expand_rgba(const ImageView& image, bool normal_map, bool color, size_t bytes) {
  const size_t W = image.width, H = image.height, C = image.channels, in_bytes = image.bits / 8;
  const size_t row = image.row_bytes ? image.row_bytes : W * C * in_bytes;
  std::vector<uint8_t> rgba(W * H * 4 * bytes, 0);
  for (size_t y = 0; y < H; ++y) {
    const uint8_t* src = static_cast<const uint8_t*>(image.pixels) + y * row;
    uint8_t* dst = rgba.data() + y * W * 4 * bytes;
    for (size_t x = 0; x < W; ++x)
      for (size_t c = 0; c < C; ++c) {
        const uint8_t* s = src + (C * x + c) * in_bytes;
        if (!color) {
          if (bytes == in_bytes)
            std::memcpy(dst + (4 * x + c) * bytes, s, bytes);
          else {  // an 8-bit image in a 16-bit array: code * 257 is the same value
            const uint16_t wide = uint16_t(s[0] * 257u);
            std::memcpy(dst + (4 * x + c) * 2, &wide, 2);
          }
          continue;
        }
        uint16_t wide = 0;
        if (in_bytes == 2) std::memcpy(&wide, s, 2);
        const uint8_t v = in_bytes == 2 ? uint8_t(wide >> 8) : s[0];
        const bool gray = C <= 2;
        if (gray && c == 0)
          dst[4 * x] = dst[4 * x + 1] = dst[4 * x + 2] = v;
        else if (gray)
          dst[4 * x + 3] = v;
        else
          dst[4 * x + c] = v;
      }
    if (color && (C == 1 || C == 3))
      for (size_t x = 0; x < W; ++x) dst[4 * x + 3] = 0xff;
    if (normal_map && C == 2)
      for (size_t x = 0; x < W; ++x) std::memset(dst + (4 * x + 2) * bytes, 0xff, bytes);
  }
  return rgba;
}

// RGBA texels of W x H resampled to w x h: bilinear at the output texel centres, u = (x + 0.5) / w,
// clamp to edge (composite.h's sampling), rounded to the nearest code.
template <typename T>
std::vector<uint8_t> resample(const std::vector<uint8_t>& in, size_t W, size_t H, size_t w, size_t h) {
  std::vector<uint8_t> out(w * h * 4 * sizeof(T));
  auto at = [&](size_t x, size_t y, size_t c) {
    T v;
    std::memcpy(&v, &in[((y * W + x) * 4 + c) * sizeof(T)], sizeof(T));
    return double(v);
  };
  auto axis = [](size_t i, size_t n, size_t N, size_t& i0, size_t& i1, double& f) {
    const double p = std::clamp((double(i) + 0.5) / double(n) * double(N) - 0.5, 0.0, double(N - 1));
    i0 = size_t(p);
    i1 = std::min(i0 + 1, N - 1);
    f = p - double(i0);
  };
  for (size_t y = 0; y < h; ++y) {
    size_t y0, y1;
    double fy;
    axis(y, h, H, y0, y1, fy);
    for (size_t x = 0; x < w; ++x) {
      size_t x0, x1;
      double fx;
      axis(x, w, W, x0, x1, fx);
      for (size_t c = 0; c < 4; ++c) {
        const double top = at(x0, y0, c) + fx * (at(x1, y0, c) - at(x0, y0, c));
        const double bottom = at(x0, y1, c) + fx * (at(x1, y1, c) - at(x0, y1, c));
        const T v = T(std::lround(top + fy * (bottom - top)));
        std::memcpy(&out[((y * w + x) * 4 + c) * sizeof(T)], &v, sizeof(T));
      }
    }
  }
  return out;
}

}  // namespace

Status Texture::upload(std::span<const ImageView* const> images, Kind kind, bool array) {
  const bool normal_map = kind == Kind::normal_map, color = kind == Kind::color || kind == Kind::layer;
  const bool mipmaps = kind != Kind::mask;
  if (images.empty()) return Status::failure(Result::invalid_argument, "no image");
  GLint max_size = 0, max_layers = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &max_layers);
  if (array && images.size() > size_t(max_layers))
    return Status::failure(Result::too_large, std::to_string(images.size()) +
                                                  " layers are over this GL's limit (" +
                                                  std::to_string(max_layers) + ")");
  size_t W = 0, H = 0, bytes = 1;
  for (size_t i = 0; i < images.size(); ++i) {
    const ImageView* image = images[i];
    if (!image) continue;
    if (image->width == 0 || image->height == 0 || image->channels < 1 || image->channels > 4 ||
        !image->pixels || (image->bits != 8 && image->bits != 16))
      return Status::failure(Result::invalid_argument,
                             array ? "layer " + std::to_string(i) + ": not an image" : "not an image");
    if (image->width > uint32_t(max_size) || image->height > uint32_t(max_size))
      return Status::failure(Result::too_large,
                             std::to_string(image->width) + "x" + std::to_string(image->height) +
                                 " is over this GL's texture size limit (" + std::to_string(max_size) + ")");
    if (kind == Kind::layer ? W == 0 : size_t(image->width) * image->height > W * H) {
      W = image->width;
      H = image->height;
    }
    if (!color && image->bits == 16) bytes = 2;
  }
  if (W == 0) W = H = 1;  // every layer null
  // Rows go up top row first, so GL's t = 0 is the image's top row: exactly glTF's UV convention
  // ((0, 0) is the image's top-left corner), with no flip.
  std::vector<uint8_t> texels;
  uint32_t two_channel = 0;
  const uint8_t flat[4] = {128, 128, 255, 0};
  for (size_t i = 0; i < images.size(); ++i) {
    const ImageView* image = images[i];
    std::vector<uint8_t> rgba;
    if (!image) {
      rgba.assign(W * H * 4 * bytes, 0);
      if (normal_map)
        for (size_t t = 0; t < W * H * 4; ++t) {
          const uint16_t wide = uint16_t(flat[t % 4] * 257u);
          if (bytes == 2)
            std::memcpy(&rgba[2 * t], &wide, 2);
          else
            rgba[t] = flat[t % 4];
        }
    } else {
      rgba = expand_rgba(*image, normal_map, color, bytes);
      if (image->width != W || image->height != H)
        rgba = bytes == 2 ? resample<uint16_t>(rgba, image->width, image->height, W, H)
                          : resample<uint8_t>(rgba, image->width, image->height, W, H);
      if (normal_map && image->channels == 2 && i < 32) two_channel |= 1u << i;
    }
    texels.insert(texels.end(), rgba.begin(), rgba.end());
  }
  const detail::StateGuard guard;
  const detail::ErrorScope errors;
  if (id_) glDeleteTextures(1, &id_);
  const GLenum target = array ? GL_TEXTURE_2D_ARRAY : GL_TEXTURE_2D;
  glCreateTextures(target, 1, &id_);
  const GLsizei levels = mipmaps ? GLsizei(1 + std::floor(std::log2(double(std::max(W, H))))) : 1;
  const GLenum format = kind == Kind::color ? GL_SRGB8_ALPHA8 : bytes == 2 ? GL_RGBA16 : GL_RGBA8;
  const GLenum type = bytes == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_BYTE;
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  if (array) {
    glTextureStorage3D(id_, levels, format, GLsizei(W), GLsizei(H), GLsizei(images.size()));
    glTextureSubImage3D(id_, 0, 0, 0, 0, GLsizei(W), GLsizei(H), GLsizei(images.size()), GL_RGBA, type,
                        texels.data());
  } else {
    glTextureStorage2D(id_, levels, format, GLsizei(W), GLsizei(H));
    glTextureSubImage2D(id_, 0, 0, 0, GLsizei(W), GLsizei(H), GL_RGBA, type, texels.data());
  }
  if (mipmaps) glGenerateTextureMipmap(id_);
  glTextureParameteri(id_, GL_TEXTURE_MIN_FILTER, mipmaps ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
  glTextureParameteri(id_, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  const GLint wrap = mipmaps ? GL_REPEAT : GL_CLAMP_TO_EDGE;
  glTextureParameteri(id_, GL_TEXTURE_WRAP_S, wrap);
  glTextureParameteri(id_, GL_TEXTURE_WRAP_T, wrap);
  char what[128];
  std::snprintf(what, sizeof what, "uploading a %zux%zu %s texture%s", W, H, bytes == 2 ? "16-bit" : "8-bit",
                array ? (" of " + std::to_string(images.size()) + " layers").c_str() : "");
  if (Status error = errors.check(what); !error) {
    glDeleteTextures(1, &id_);
    id_ = 0;
    width_ = height_ = layers_ = 0;
    return error;
  }
  width_ = uint32_t(W);
  height_ = uint32_t(H);
  layers_ = array ? uint32_t(images.size()) : 0;
  two_channel_ = two_channel;
  return {};
}

Status Texture::upload_normal_map(const ImageView& image) {
  const ImageView* one[] = {&image};
  return upload(one, Kind::normal_map, false);
}
Status Texture::upload_mask(const ImageView& image) {
  const ImageView* one[] = {&image};
  return upload(one, Kind::mask, false);
}
Status Texture::upload_color(const ImageView& image) {
  const ImageView* one[] = {&image};
  return upload(one, Kind::color, false);
}
Status Texture::upload_data(const ImageView& image) {
  const ImageView* one[] = {&image};
  return upload(one, Kind::layer, false);
}
Status Texture::upload_normal_maps(std::span<const ImageView* const> images) {
  return upload(images, Kind::normal_map, true);
}
Status Texture::upload_masks(std::span<const ImageView* const> images) {
  return upload(images, Kind::mask, true);
}
Status Texture::upload_layers(std::span<const ImageView* const> images) {
  return upload(images, Kind::layer, true);
}

Status Texture::make_flat_normal() {
  static const uint8_t flat[3] = {128, 128, 255};
  return upload_normal_map({flat, 1, 1, 3, 8, 0});
}

}  // namespace wr::gl
