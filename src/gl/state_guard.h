// The GL layer's side of a host's context (docs/gl-contract.md): every call that draws, dispatches,
// uploads, reads back or blits opens a StateGuard, which
//   1. saves every piece of context state that such work depends on,
//   2. puts that state to OpenGL's initial values (what a fresh context has), so the library's work
//      gives the same bytes whatever the host left set (its row lengths, pixel buffers, blending,
//      scissor, masks, clip control, samplers, ...); the call then sets what it needs on top,
//   3. restores all of it when it goes out of scope.
// The lists below are the one table of that state; docs/gl-contract.md is tested against them.
#pragma once

#include <epoxy/gl.h>

#include <array>
#include <cstddef>

#include "wrinkles/gl/wrinkles_gpu.h"

namespace wr::gl::detail {

// Capabilities and their initial values (glEnable / glDisable). GL_BLEND is per draw buffer: see
// kDrawBuffers.
// Each entry carries its GL name as text: tests/gl/gl_host_state_test.cpp checks that
// docs/gl-contract.md lists every one of them.
#define WR_GL_NAMED(e) e, #e
struct Capability {
  GLenum cap;
  const char* name;
  bool initially_on;
};
inline constexpr Capability kCapabilities[] = {
    {WR_GL_NAMED(GL_SCISSOR_TEST), false},
    {WR_GL_NAMED(GL_STENCIL_TEST), false},
    {WR_GL_NAMED(GL_DEPTH_TEST), false},
    {WR_GL_NAMED(GL_CULL_FACE), false},
    {WR_GL_NAMED(GL_RASTERIZER_DISCARD), false},
    {WR_GL_NAMED(GL_PRIMITIVE_RESTART), false},
    {WR_GL_NAMED(GL_PRIMITIVE_RESTART_FIXED_INDEX), false},
    {WR_GL_NAMED(GL_DEPTH_CLAMP), false},
    {WR_GL_NAMED(GL_POLYGON_OFFSET_FILL), false},
    {WR_GL_NAMED(GL_POLYGON_OFFSET_LINE), false},
    {WR_GL_NAMED(GL_POLYGON_OFFSET_POINT), false},
    {WR_GL_NAMED(GL_COLOR_LOGIC_OP), false},
    {WR_GL_NAMED(GL_FRAMEBUFFER_SRGB), false},
    {WR_GL_NAMED(GL_SAMPLE_ALPHA_TO_COVERAGE), false},
    {WR_GL_NAMED(GL_SAMPLE_ALPHA_TO_ONE), false},
    {WR_GL_NAMED(GL_SAMPLE_COVERAGE), false},
    {WR_GL_NAMED(GL_SAMPLE_MASK), false},
    {WR_GL_NAMED(GL_SAMPLE_SHADING), false},
    {WR_GL_NAMED(GL_PROGRAM_POINT_SIZE), false},
    {WR_GL_NAMED(GL_LINE_SMOOTH), false},
    {WR_GL_NAMED(GL_POLYGON_SMOOTH), false},
    {WR_GL_NAMED(GL_CLIP_DISTANCE0), false},
    {WR_GL_NAMED(GL_CLIP_DISTANCE1), false},
    {WR_GL_NAMED(GL_CLIP_DISTANCE2), false},
    {WR_GL_NAMED(GL_CLIP_DISTANCE3), false},
    {WR_GL_NAMED(GL_CLIP_DISTANCE4), false},
    {WR_GL_NAMED(GL_CLIP_DISTANCE5), false},
    {WR_GL_NAMED(GL_CLIP_DISTANCE6), false},
    {WR_GL_NAMED(GL_CLIP_DISTANCE7), false},
    {WR_GL_NAMED(GL_DITHER), true},
    {WR_GL_NAMED(GL_MULTISAMPLE), true},
};

// Pixel store parameters (glPixelStorei) and their initial values, for packing (read-backs) and
// unpacking (uploads).
struct PixelStore {
  GLenum name;
  const char* text;
  GLint initial;
};
inline constexpr PixelStore kPixelStore[] = {
    {WR_GL_NAMED(GL_PACK_SWAP_BYTES), 0},    {WR_GL_NAMED(GL_PACK_LSB_FIRST), 0},
    {WR_GL_NAMED(GL_PACK_ROW_LENGTH), 0},    {WR_GL_NAMED(GL_PACK_IMAGE_HEIGHT), 0},
    {WR_GL_NAMED(GL_PACK_SKIP_ROWS), 0},     {WR_GL_NAMED(GL_PACK_SKIP_PIXELS), 0},
    {WR_GL_NAMED(GL_PACK_SKIP_IMAGES), 0},   {WR_GL_NAMED(GL_PACK_ALIGNMENT), 4},
    {WR_GL_NAMED(GL_UNPACK_SWAP_BYTES), 0},  {WR_GL_NAMED(GL_UNPACK_LSB_FIRST), 0},
    {WR_GL_NAMED(GL_UNPACK_ROW_LENGTH), 0},  {WR_GL_NAMED(GL_UNPACK_IMAGE_HEIGHT), 0},
    {WR_GL_NAMED(GL_UNPACK_SKIP_ROWS), 0},   {WR_GL_NAMED(GL_UNPACK_SKIP_PIXELS), 0},
    {WR_GL_NAMED(GL_UNPACK_SKIP_IMAGES), 0}, {WR_GL_NAMED(GL_UNPACK_ALIGNMENT), 4},
};

// Generic buffer binding points (glBindBuffer): unbound on entry (a pixel pack or unpack buffer would
// turn the library's read-backs and uploads into buffer offsets; glBindBufferBase also moves the
// generic binding of its target), restored on exit.
struct BufferTarget {
  GLenum target;
  const char* name;
  GLenum binding;
};
inline constexpr BufferTarget kBufferTargets[] = {
    {WR_GL_NAMED(GL_PIXEL_PACK_BUFFER), GL_PIXEL_PACK_BUFFER_BINDING},
    {WR_GL_NAMED(GL_PIXEL_UNPACK_BUFFER), GL_PIXEL_UNPACK_BUFFER_BINDING},
    {WR_GL_NAMED(GL_SHADER_STORAGE_BUFFER), GL_SHADER_STORAGE_BUFFER_BINDING},
    {WR_GL_NAMED(GL_UNIFORM_BUFFER), GL_UNIFORM_BUFFER_BINDING},
    {WR_GL_NAMED(GL_ARRAY_BUFFER), GL_ARRAY_BUFFER_BINDING},
    {WR_GL_NAMED(GL_DISPATCH_INDIRECT_BUFFER), GL_DISPATCH_INDIRECT_BUFFER_BINDING},
    {WR_GL_NAMED(GL_DRAW_INDIRECT_BUFFER), GL_DRAW_INDIRECT_BUFFER_BINDING},
    {WR_GL_NAMED(GL_QUERY_BUFFER), GL_QUERY_BUFFER_BINDING},
    {WR_GL_NAMED(GL_COPY_READ_BUFFER), GL_COPY_READ_BUFFER_BINDING},
    {WR_GL_NAMED(GL_COPY_WRITE_BUFFER), GL_COPY_WRITE_BUFFER_BINDING},
};

// The texture units the library samples from (wrinkles_gpu.h): their sampler objects are unbound on
// entry (a host's sampler would override the library's filtering and wrapping) and restored on exit.
inline constexpr GLuint kTextureUnits[] = {
    WR_TEX_BASE,      WR_TEX_MAPS,         WR_TEX_MASKS,    WR_TEX_COLOR_LAYERS, WR_TEX_OCCLUSION_LAYERS,
    WR_TEX_OCCLUSION, WR_TEX_ACCUMULATION, WR_TEX_SMOOTHED, WR_TEX_SOURCE,       WR_TEX_ALBEDO};

// Per-draw-buffer state (blend enable, colour write mask) is saved for this many draw buffers.
inline constexpr GLuint kDrawBuffers = 8;

class StateGuard {
 public:
  // first_texture_unit: where the Renderer's texture units start (RendererOptions).
  explicit StateGuard(GLuint first_texture_unit = 0) : first_unit_(first_texture_unit) {
    save();
    set_initial();
  }
  ~StateGuard() { restore(); }
  StateGuard(const StateGuard&) = delete;
  StateGuard& operator=(const StateGuard&) = delete;

 private:
  void save();
  void set_initial() const;
  void restore() const;

  GLuint first_unit_ = 0;
  GLint program_ = 0, vao_ = 0, draw_fbo_ = 0, read_fbo_ = 0, viewport_[4] = {}, active_texture_ = 0;
  GLint depth_func_ = 0, blend_equation_rgb_ = 0, blend_equation_alpha_ = 0;
  GLint blend_src_rgb_ = 0, blend_dst_rgb_ = 0, blend_src_alpha_ = 0, blend_dst_alpha_ = 0;
  GLint polygon_mode_[2] = {}, front_face_ = 0, cull_face_mode_ = 0, clip_origin_ = 0, clip_depth_ = 0;
  GLint provoking_vertex_ = 0, clamp_read_color_ = 0;
  GLfloat depth_range_[2] = {}, point_size_ = 1.0f;
  GLboolean depth_mask_ = GL_TRUE;
  GLint stencil_mask_ = 0, stencil_back_mask_ = 0;
  GLuint draw_buffers_ = 1;
  std::array<GLboolean, std::size(kCapabilities)> capabilities_{};
  std::array<GLint, std::size(kPixelStore)> pixel_store_{};
  std::array<GLint, std::size(kBufferTargets)> buffers_{};
  std::array<GLint, std::size(kTextureUnits)> samplers_{};
  std::array<GLboolean, kDrawBuffers> blend_{};
  std::array<std::array<GLboolean, 4>, kDrawBuffers> color_mask_{};
};

}  // namespace wr::gl::detail
