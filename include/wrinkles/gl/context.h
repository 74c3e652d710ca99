// An OpenGL 4.5 core context: headless through EGL on Mesa's surfaceless platform
// (llvmpipe, how CI and the tests run), or an EGL device (a GPU driver without that platform), or
// whatever context a window library (GLFW) made current. Functions come from libepoxy.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "wrinkles/status.h"

namespace wr::gl {

struct ContextOptions {
  bool debug = true;           // a debug context with synchronous KHR_debug output, collected (for an
                               // adopted context: a debug callback installed on it, off by default)
  bool echo_messages = false;  // also print each debug message to stderr as it arrives
};

class Context {
 public:
  // Creates a headless context and makes it current on this thread. nullptr and `error` set
  // (Result::gpu_error, one line) when no EGL display or no GL 4.5 core context is available.
  static std::unique_ptr<Context> create_headless(Status& error, const ContextOptions& options = {});
  // Takes the context current on this thread (made by GLFW, or by an engine); it must be GL 4.5 core
  // or later. The Context does not own it, and by default changes nothing in it: no debug output, no
  // callback (pass {.debug = true} to collect the context's debug messages; the callback is removed
  // again when the Context is destroyed). docs/gl-contract.md says what the renderer changes.
  static std::unique_ptr<Context> adopt_current(Status& error,
                                                const ContextOptions& options = {.debug = false});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const std::string& renderer() const { return renderer_; }  // GL_RENDERER, e.g. "llvmpipe (LLVM 15...)"
  const std::string& version() const { return version_; }    // GL_VERSION
  // Debug messages (errors, warnings, performance notes) collected since the last call.
  std::vector<std::string> take_messages();
  // Debug messages of type error (and GL errors found by check_errors) since creation.
  size_t error_count() const { return errors_; }
  // Polls glGetError; each error is added to the messages with `where`. Returns false if any.
  bool check_errors(const char* where);

  struct Impl;

 private:
  Context() = default;
  bool finish_setup(Status& error, const ContextOptions& options);
  std::unique_ptr<Impl> impl_;
  std::string renderer_, version_;
  std::vector<std::string> messages_;
  size_t errors_ = 0;
  bool echo_ = false;
  bool debug_callback_ = false;
  friend void debug_message(Context*, unsigned type, unsigned severity, const char* text);
};

}  // namespace wr::gl
