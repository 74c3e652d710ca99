// A GLFW window with an OpenGL 4.5 core context (for the viewer), adopted as a wr::gl::Context so the
// Renderer runs in it exactly as it runs headless.
#pragma once

#include <memory>
#include <string>

#include "wrinkles/gl/context.h"

struct GLFWwindow;

namespace wr::gl {

class Window {
 public:
  // Opens a window (needs a display: X11 or Wayland; Xvfb works) and makes its context current.
  // nullptr and `error` (one line) when GLFW cannot start or the display offers no GL 4.5 core.
  static std::unique_ptr<Window> open(const std::string& title, int width, int height, Status& error,
                                      bool visible = true, const ContextOptions& options = {});
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  GLFWwindow* handle() const { return window_; }
  Context& context() { return *context_; }
  bool should_close() const;
  void swap_buffers();
  void poll_events();
  // The framebuffer's size in pixels.
  void framebuffer_size(int& width, int& height) const;

 private:
  Window() = default;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<Context> context_;
};

}  // namespace wr::gl
