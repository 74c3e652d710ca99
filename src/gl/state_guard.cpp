#include "state_guard.h"

#include <algorithm>

namespace wr::gl::detail {

namespace {

void set_capability(GLenum cap, bool on) { on ? glEnable(cap) : glDisable(cap); }

GLuint draw_buffer_count() {
  GLint n = 1;
  glGetIntegerv(GL_MAX_DRAW_BUFFERS, &n);
  return std::clamp(GLuint(n), 1u, kDrawBuffers);
}

}  // namespace

void StateGuard::save() {
  glGetIntegerv(GL_CURRENT_PROGRAM, &program_);
  glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao_);
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &draw_fbo_);
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_fbo_);
  glGetIntegerv(GL_VIEWPORT, viewport_);
  glGetIntegerv(GL_ACTIVE_TEXTURE, &active_texture_);
  glGetIntegerv(GL_DEPTH_FUNC, &depth_func_);
  glGetIntegerv(GL_BLEND_EQUATION_RGB, &blend_equation_rgb_);
  glGetIntegerv(GL_BLEND_EQUATION_ALPHA, &blend_equation_alpha_);
  glGetIntegerv(GL_BLEND_SRC_RGB, &blend_src_rgb_);
  glGetIntegerv(GL_BLEND_DST_RGB, &blend_dst_rgb_);
  glGetIntegerv(GL_BLEND_SRC_ALPHA, &blend_src_alpha_);
  glGetIntegerv(GL_BLEND_DST_ALPHA, &blend_dst_alpha_);
  glGetIntegerv(GL_POLYGON_MODE, polygon_mode_);
  glGetIntegerv(GL_FRONT_FACE, &front_face_);
  glGetIntegerv(GL_CULL_FACE_MODE, &cull_face_mode_);
  glGetIntegerv(GL_CLIP_ORIGIN, &clip_origin_);
  glGetIntegerv(GL_CLIP_DEPTH_MODE, &clip_depth_);
  glGetIntegerv(GL_PROVOKING_VERTEX, &provoking_vertex_);
  glGetIntegerv(GL_CLAMP_READ_COLOR, &clamp_read_color_);
  glGetFloatv(GL_DEPTH_RANGE, depth_range_);
  glGetFloatv(GL_POINT_SIZE, &point_size_);
  glGetBooleanv(GL_DEPTH_WRITEMASK, &depth_mask_);
  glGetIntegerv(GL_STENCIL_WRITEMASK, &stencil_mask_);
  glGetIntegerv(GL_STENCIL_BACK_WRITEMASK, &stencil_back_mask_);
  for (size_t i = 0; i < std::size(kCapabilities); ++i) capabilities_[i] = glIsEnabled(kCapabilities[i].cap);
  for (size_t i = 0; i < std::size(kPixelStore); ++i) glGetIntegerv(kPixelStore[i].name, &pixel_store_[i]);
  for (size_t i = 0; i < std::size(kBufferTargets); ++i)
    glGetIntegerv(kBufferTargets[i].binding, &buffers_[i]);
  for (size_t i = 0; i < std::size(kTextureUnits); ++i) {
    glActiveTexture(GL_TEXTURE0 + first_unit_ + kTextureUnits[i]);
    glGetIntegerv(GL_SAMPLER_BINDING, &samplers_[i]);
  }
  draw_buffers_ = draw_buffer_count();
  for (GLuint i = 0; i < draw_buffers_; ++i) {
    blend_[i] = glIsEnabledi(GL_BLEND, i);
    glGetBooleani_v(GL_COLOR_WRITEMASK, i, color_mask_[i].data());
  }
}

void StateGuard::set_initial() const {
  for (const Capability& c : kCapabilities) set_capability(c.cap, c.initially_on);
  for (const PixelStore& p : kPixelStore) glPixelStorei(p.name, p.initial);
  for (const BufferTarget& b : kBufferTargets) glBindBuffer(b.target, 0);
  for (GLuint unit : kTextureUnits) glBindSampler(first_unit_ + unit, 0);
  glDisable(GL_BLEND);  // every draw buffer
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glStencilMask(~0u);
  glDepthFunc(GL_LESS);
  glBlendEquation(GL_FUNC_ADD);
  glBlendFunc(GL_ONE, GL_ZERO);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  glFrontFace(GL_CCW);
  glCullFace(GL_BACK);
  glClipControl(GL_LOWER_LEFT, GL_NEGATIVE_ONE_TO_ONE);
  glProvokingVertex(GL_LAST_VERTEX_CONVENTION);
  glClampColor(GL_CLAMP_READ_COLOR, GL_FIXED_ONLY);
  glDepthRange(0.0, 1.0);
  glPointSize(1.0f);
}

void StateGuard::restore() const {
  glUseProgram(GLuint(program_));
  glBindVertexArray(GLuint(vao_));
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(draw_fbo_));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(read_fbo_));
  glViewport(viewport_[0], viewport_[1], viewport_[2], viewport_[3]);
  for (size_t i = 0; i < std::size(kCapabilities); ++i)
    set_capability(kCapabilities[i].cap, capabilities_[i]);
  for (size_t i = 0; i < std::size(kPixelStore); ++i) glPixelStorei(kPixelStore[i].name, pixel_store_[i]);
  for (size_t i = 0; i < std::size(kBufferTargets); ++i)
    glBindBuffer(kBufferTargets[i].target, GLuint(buffers_[i]));
  for (size_t i = 0; i < std::size(kTextureUnits); ++i)
    glBindSampler(first_unit_ + kTextureUnits[i], GLuint(samplers_[i]));
  for (GLuint i = 0; i < draw_buffers_; ++i) {
    blend_[i] ? glEnablei(GL_BLEND, i) : glDisablei(GL_BLEND, i);
    glColorMaski(i, color_mask_[i][0], color_mask_[i][1], color_mask_[i][2], color_mask_[i][3]);
  }
  glDepthMask(depth_mask_);
  glStencilMaskSeparate(GL_FRONT, GLuint(stencil_mask_));
  glStencilMaskSeparate(GL_BACK, GLuint(stencil_back_mask_));
  glDepthFunc(GLenum(depth_func_));
  glBlendEquationSeparate(GLenum(blend_equation_rgb_), GLenum(blend_equation_alpha_));
  glBlendFuncSeparate(GLenum(blend_src_rgb_), GLenum(blend_dst_rgb_), GLenum(blend_src_alpha_),
                      GLenum(blend_dst_alpha_));
  glPolygonMode(GL_FRONT_AND_BACK, GLenum(polygon_mode_[0]));
  glFrontFace(GLenum(front_face_));
  glCullFace(GLenum(cull_face_mode_));
  glClipControl(GLenum(clip_origin_), GLenum(clip_depth_));
  glProvokingVertex(GLenum(provoking_vertex_));
  glClampColor(GL_CLAMP_READ_COLOR, GLenum(clamp_read_color_));
  glDepthRange(depth_range_[0], depth_range_[1]);
  glPointSize(point_size_);
  glActiveTexture(GLenum(active_texture_));
}

}  // namespace wr::gl::detail
