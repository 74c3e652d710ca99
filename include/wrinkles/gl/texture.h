// Textures the renderer samples: normal maps (two-channel maps rebuild z), region masks and base
// colours, uploaded from decoded images given as ImageViews (composite.h: caller-owned pixels, 8 or
// 16 bits, 1 to 4 channels; io::Image::view() gives one).
#pragma once

// GL object names are plain unsigned ints (GLuint): no GL header here, the host keeps its loader.

#include <cstdint>
#include <span>

#include "wrinkles/composite.h"  // ImageView
#include "wrinkles/status.h"

namespace wr::gl {

// A 2D texture, or a 2D array texture (one layer per image; move-only).
class Texture {
 public:
  Texture() = default;
  Texture(Texture&& o) noexcept { *this = std::move(o); }
  Texture& operator=(Texture&& o) noexcept;
  ~Texture();
  unsigned id() const { return id_; }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  uint32_t layers() const { return layers_; }  // 0 for a 2D texture
  bool two_channel() const { return two_channel_ & 1u; }
  // Bit k: layer k is a two-channel normal map (z rebuilt).
  uint32_t two_channel_layers() const { return two_channel_; }
  // A normal map: 2 channels are (x, y) with z rebuilt; 3 or 4 are RGB. Mipmapped, linear, repeat.
  Status upload_normal_map(const ImageView& image);
  // A mask: channel c of the image is region channel c; channels it lacks read 0. Linear, clamped.
  Status upload_mask(const ImageView& image);
  // A base colour: sRGB-encoded RGB(A) (gray expands to RGB; 16-bit samples keep their top 8 bits),
  // sampled as linear colour. Mipmapped, linear, repeat.
  Status upload_color(const ImageView& image);
  // A data texture (glTF's occlusion: its red channel): stored values as UNORM, 8 bits, gray spread to
  // RGB. Mipmapped, linear, repeat.
  Status upload_data(const ImageView& image);
  // 1x1 (128, 128, 255): the flat normal.
  Status make_flat_normal();

  // Array textures, one layer per image (GL_TEXTURE_2D_ARRAY), laid out as the 2D uploads above.
  // Layers share one size: images of another size are resampled to it bilinearly at texel centres
  // (clamp to edge), which is how the CPU bake samples them (composite.h), so at texel centres the
  // two agree. A null image is a flat normal, a zero mask, a zero layer.
  // Normal maps (the wrinkle maps; the largest size; 16 bits when any is 16-bit):
  Status upload_normal_maps(std::span<const ImageView* const> images);
  // Masks (the largest size):
  Status upload_masks(std::span<const ImageView* const> images);
  // Colour or occlusion layers, stored values as UNORM (not sRGB: the shader blends the stored values,
  // as the bake does, then decodes), 8 bits, gray spread to RGB; the size of images[0] (the base layer).
  Status upload_layers(std::span<const ImageView* const> images);

 private:
  enum class Kind : uint8_t { normal_map, mask, color, layer };
  Status upload(std::span<const ImageView* const> images, Kind kind, bool array);
  unsigned id_ = 0;
  uint32_t width_ = 0, height_ = 0, layers_ = 0;
  uint32_t two_channel_ = 0;
};

}  // namespace wr::gl
