#include "wrinkles/gl/window.h"

#include <epoxy/gl.h>

#include <GLFW/glfw3.h>

namespace wr::gl {

namespace {

std::string last_glfw_error() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}

}  // namespace

std::unique_ptr<Window> Window::open(const std::string& title, int width, int height, Status& error,
                                     bool visible, const ContextOptions& options) {
  static bool initialised = false;
  if (!initialised && !glfwInit()) {
    error = Status::failure(Result::gpu_error, "cannot start GLFW: " + last_glfw_error());
    return nullptr;
  }
  initialised = true;
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, options.debug ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SAMPLES, 4);
  std::unique_ptr<Window> self(new Window);
  self->window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!self->window_) {
    error =
        Status::failure(Result::gpu_error, "cannot open a window with OpenGL 4.5 core: " + last_glfw_error());
    return nullptr;
  }
  glfwMakeContextCurrent(self->window_);
  glfwSwapInterval(1);
  self->context_ = Context::adopt_current(error, options);
  if (!self->context_) return nullptr;
  return self;
}

Window::~Window() {
  context_.reset();
  // GLFW stays initialised until the process ends: glfwTerminate would unload the GL driver while it
  // still holds allocations (LeakSanitizer reports them from an unloaded module), as eglTerminate
  // would (context.cpp).
  if (window_) glfwDestroyWindow(window_);
}

bool Window::should_close() const { return glfwWindowShouldClose(window_); }
void Window::swap_buffers() { glfwSwapBuffers(window_); }
void Window::poll_events() { glfwPollEvents(); }
void Window::framebuffer_size(int& width, int& height) const {
  glfwGetFramebufferSize(window_, &width, &height);
}

}  // namespace wr::gl
