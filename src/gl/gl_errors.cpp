#include "gl_errors.h"

#include <cstdio>

namespace wr::gl::detail {

namespace {
// A lost context may report an error on every call: reading the flags stops after this many.
constexpr int kMaxFlags = 16;
}  // namespace

std::string gl_error_name(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    case GL_STACK_OVERFLOW:
      return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW:
      return "GL_STACK_UNDERFLOW";
    case GL_CONTEXT_LOST:
      return "GL_CONTEXT_LOST";
    default: {
      char text[16];
      std::snprintf(text, sizeof text, "0x%04x", unsigned(error));
      return text;
    }
  }
}

ErrorScope::ErrorScope() {
  for (int i = 0; i < kMaxFlags && glGetError() != GL_NO_ERROR; ++i) {
  }
}

Status ErrorScope::check(const std::string& what) const {
  std::string names;
  bool memory = false;
  for (int i = 0; i < kMaxFlags; ++i) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) break;
    memory = memory || e == GL_OUT_OF_MEMORY;
    names += (names.empty() ? "" : ", ") + gl_error_name(e);
  }
  if (names.empty()) return {};
  return Status::failure(Result::gpu_error, "the GL reported " + names + " while " + what +
                                                (memory ? " (out of GPU memory)" : ""));
}

}  // namespace wr::gl::detail
