// GL errors raised during one of the library's uploads, returned as a Status (gpu_error) instead of
// being left for the host to find. The GL keeps one flag per kind of error with no record of who
// raised it, so an upload first clears the flags a host left set (it could not tell them from its own
// afterwards; docs/gl-contract.md says so), then reads them when its calls are done.
#pragma once

#include <epoxy/gl.h>

#include <string>

#include "wrinkles/status.h"

namespace wr::gl::detail {

// The GL's name for an error code ("GL_OUT_OF_MEMORY"), or its number.
std::string gl_error_name(GLenum error);

class ErrorScope {
 public:
  ErrorScope();
  // Ok, or gpu_error: "the GL reported GL_OUT_OF_MEMORY while `what` (out of GPU memory)".
  Status check(const std::string& what) const;
};

}  // namespace wr::gl::detail
