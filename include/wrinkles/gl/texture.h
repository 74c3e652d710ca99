// Textures the renderer samples: normal maps (two-channel maps rebuild z), region masks and base
// colours, uploaded from decoded images (io/png.h, io/image.h).
#pragma once

// GL object names are plain unsigned ints (GLuint): no GL header here, the host keeps its loader.

#include <cstdint>

#include "wrinkles/io/png.h"
#include "wrinkles/status.h"

namespace wr::gl {

// A 2D texture (move-only).
class Texture {
 public:
  Texture() = default;
  Texture(Texture&& o) noexcept { *this = std::move(o); }
  Texture& operator=(Texture&& o) noexcept;
  ~Texture();
  unsigned id() const { return id_; }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  bool two_channel() const { return two_channel_; }
  // A normal map: 2 channels are (x, y) with z rebuilt; 3 or 4 are RGB. Mipmapped, linear, repeat.
  Status upload_normal_map(const io::Image& image);
  // A mask: channel c of the image is region channel c; channels it lacks read 0. Linear, clamped.
  Status upload_mask(const io::Image& image);
  // A base colour: sRGB-encoded RGB(A) (gray expands to RGB; 16-bit samples keep their top 8 bits),
  // sampled as linear colour. Mipmapped, linear, repeat.
  Status upload_color(const io::Image& image);
  // 1x1 (128, 128, 255): the flat normal.
  Status make_flat_normal();

 private:
  enum class Kind : uint8_t { normal_map, mask, color };
  Status upload(const io::Image& image, Kind kind);
  unsigned id_ = 0;
  uint32_t width_ = 0, height_ = 0;
  bool two_channel_ = false;
};

}  // namespace wr::gl
