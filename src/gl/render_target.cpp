// Off-screen targets, their read-back (rows flipped to top-first) and the blit to a window.
#include "wrinkles/gl/render_target.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "state_guard.h"

namespace wr::gl {

RenderTarget::~RenderTarget() {
  const GLuint fbos[] = {fbo_, resolve_fbo_};
  const GLuint rbs[] = {color_, depth_, resolve_color_};
  glDeleteFramebuffers(2, fbos);
  glDeleteRenderbuffers(3, rbs);
}

Status RenderTarget::create(uint32_t width, uint32_t height, uint32_t samples) {
  GLint max_size = 0, max_samples = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  if (width == 0 || height == 0 || width > uint32_t(max_size) || height > uint32_t(max_size))
    return Status::failure(Result::too_large, "image size " + std::to_string(width) + "x" +
                                                  std::to_string(height) + " is outside 1.." +
                                                  std::to_string(max_size));
  samples = std::min(samples, uint32_t(max_samples));
  if (samples == 1) samples = 0;
  width_ = width;
  height_ = height;
  samples_ = samples;
  glCreateFramebuffers(1, &fbo_);
  glCreateRenderbuffers(1, &color_);
  glCreateRenderbuffers(1, &depth_);
  glNamedRenderbufferStorageMultisample(color_, GLsizei(samples), GL_RGBA8, GLsizei(width), GLsizei(height));
  glNamedRenderbufferStorageMultisample(depth_, GLsizei(samples), GL_DEPTH_COMPONENT24, GLsizei(width),
                                        GLsizei(height));
  glNamedFramebufferRenderbuffer(fbo_, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  glNamedFramebufferRenderbuffer(fbo_, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (glCheckNamedFramebufferStatus(fbo_, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    // The usual cause: memory. Say how much the target needed (colour + depth, times the samples).
    while (glGetError() != GL_NO_ERROR) {
    }
    const double mib =
        double(width) * double(height) * 8.0 * double(std::max(samples, 1u)) / (1024.0 * 1024.0);
    char what[320];
    std::snprintf(
        what, sizeof what,
        "cannot create a %ux%u render target with %u samples (%.0f MiB of colour and depth; the GL refused it, "
        "usually for want of memory: a smaller size or fewer samples may fit)",
        width, height, std::max(samples, 1u), mib);
    return Status::failure(Result::gpu_error, what);
  }
  if (samples) {
    glCreateFramebuffers(1, &resolve_fbo_);
    glCreateRenderbuffers(1, &resolve_color_);
    glNamedRenderbufferStorage(resolve_color_, GL_RGBA8, GLsizei(width), GLsizei(height));
    glNamedFramebufferRenderbuffer(resolve_fbo_, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color_);
  }
  return {};
}

void RenderTarget::blit_to_default(int x, int y) {
  const detail::StateGuard guard;  // a blit honours the scissor test and sRGB conversion
  GLuint source = fbo_;
  if (samples_) {
    glBlitNamedFramebuffer(fbo_, resolve_fbo_, 0, 0, GLint(width_), GLint(height_), 0, 0, GLint(width_),
                           GLint(height_), GL_COLOR_BUFFER_BIT, GL_NEAREST);
    source = resolve_fbo_;
  }
  glBlitNamedFramebuffer(source, 0, 0, 0, GLint(width_), GLint(height_), x, y, x + GLint(width_),
                         y + GLint(height_), GL_COLOR_BUFFER_BIT, GL_NEAREST);
}

namespace {

// RGBA8 pixels of framebuffer `source` (`buffer`: its colour attachment or GL_BACK), rows top to
// bottom (GL's rows run bottom to top). The caller holds a StateGuard: with the pack state at its
// initial values and no pack buffer bound, glReadPixels writes exactly width * height * 4 bytes.
void read_top_down(GLuint source, GLenum buffer, uint32_t width, uint32_t height, std::vector<uint8_t>& out) {
  std::vector<uint8_t> bottom_up(size_t(width) * height * 4);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, source);
  GLint host_read_buffer = GL_BACK;
  if (source == 0) {
    glGetIntegerv(GL_READ_BUFFER, &host_read_buffer);
    glReadBuffer(buffer);
  }
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, GLsizei(width), GLsizei(height), GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  if (source == 0) glReadBuffer(GLenum(host_read_buffer));
  out.resize(bottom_up.size());
  const size_t row = size_t(width) * 4;
  for (uint32_t y = 0; y < height; ++y) std::memcpy(&out[y * row], &bottom_up[(height - 1 - y) * row], row);
}

}  // namespace

void RenderTarget::read_rgba8(std::vector<uint8_t>& out) {
  const detail::StateGuard guard;
  GLuint source = fbo_;
  if (samples_) {
    glBlitNamedFramebuffer(fbo_, resolve_fbo_, 0, 0, GLint(width_), GLint(height_), 0, 0, GLint(width_),
                           GLint(height_), GL_COLOR_BUFFER_BIT, GL_NEAREST);
    source = resolve_fbo_;
  }
  read_top_down(source, GL_COLOR_ATTACHMENT0, width_, height_, out);
}

void read_window_rgba8(uint32_t width, uint32_t height, std::vector<uint8_t>& out) {
  const detail::StateGuard guard;
  read_top_down(0, GL_BACK, width, height, out);
  for (size_t k = 3; k < out.size(); k += 4) out[k] = 255;
}

}  // namespace wr::gl
