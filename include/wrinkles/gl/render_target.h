// Where the renderer draws off screen (the tool's images, the tests' read-backs), and the copy to a
// window's default framebuffer.
#pragma once

// GL object names are plain unsigned ints (GLuint): no GL header here, the host keeps its loader.

#include <cstdint>
#include <vector>

#include "wrinkles/status.h"

namespace wr::gl {

// An off-screen colour + depth target (RGBA8 holding sRGB-encoded colour), multisampled if asked.
class RenderTarget {
 public:
  RenderTarget() = default;
  ~RenderTarget();
  RenderTarget(const RenderTarget&) = delete;
  RenderTarget& operator=(const RenderTarget&) = delete;
  Status create(uint32_t width, uint32_t height, uint32_t samples = 4);
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  // The image, rows top to bottom, RGBA8.
  void read_rgba8(std::vector<uint8_t>& out);
  // Copies the image into the default framebuffer (a window), at the same size, with its bottom-left
  // corner at the window's pixel (x, y) (GL's window coordinates: y up from the bottom).
  void blit_to_default(int x = 0, int y = 0);
  unsigned framebuffer() const { return fbo_; }

 private:
  unsigned fbo_ = 0, color_ = 0, depth_ = 0, resolve_fbo_ = 0, resolve_color_ = 0;
  uint32_t width_ = 0, height_ = 0, samples_ = 0;
};

// The current context's window as it will be shown (its back buffer, before the swap), rows top to
// bottom, RGBA8 with alpha 255.
void read_window_rgba8(uint32_t width, uint32_t height, std::vector<uint8_t>& out);

}  // namespace wr::gl
