#include "wrinkles/gl/context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>
#include <cstring>

namespace wr::gl {

struct Context::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  bool owned = false;
  // The debug output an adopted context had before {.debug = true} replaced it, put back on destruction.
  GLboolean host_debug_output = GL_FALSE, host_debug_synchronous = GL_FALSE;
  void* host_callback = nullptr;
  void* host_user_param = nullptr;
};

void debug_message(Context* self, unsigned type, unsigned severity, const char* text) {
  if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) return;
  const char* kind = type == GL_DEBUG_TYPE_ERROR         ? "error"
                     : type == GL_DEBUG_TYPE_PERFORMANCE ? "performance"
                     : type == GL_DEBUG_TYPE_DEPRECATED_BEHAVIOR || type == GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR
                         ? "warning"
                         : "note";
  if (type == GL_DEBUG_TYPE_ERROR) ++self->errors_;
  std::string line = std::string("GL ") + kind + ": " + text;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  if (self->echo_) std::fprintf(stderr, "%s\n", line.c_str());
  if (self->messages_.size() < 1000) self->messages_.push_back(std::move(line));
}

namespace {

void GLAPIENTRY on_debug_message(GLenum, GLenum type, GLuint, GLenum severity, GLsizei, const GLchar* text,
                                 const void* user) {
  debug_message(static_cast<Context*>(const_cast<void*>(user)), type, severity, text);
}

const char* egl_error_name(EGLint e) {
  switch (e) {
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default:
      return "EGL error";
  }
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == 0)) return true;
  return false;
}

// An initialised display: Mesa's surfaceless platform first, else the first EGL device that works.
EGLDisplay open_display(Status& error) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  EGLint major = 0, minor = 0;
  if (has_extension(client, "EGL_MESA_platform_surfaceless")) {
    EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor)) return d;
  }
  if (has_extension(client, "EGL_EXT_platform_device") &&
      has_extension(client, "EGL_EXT_device_enumeration")) {
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (eglQueryDevicesEXT(16, devices, &count))
      for (EGLint i = 0; i < count; ++i) {
        EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor)) return d;
      }
  }
  error = Status::failure(
      Result::gpu_error,
      std::string("no headless EGL display (tried EGL_MESA_platform_surfaceless and EGL devices: ") +
          egl_error_name(eglGetError()) + "); install libegl1 and libgl1-mesa-dri");
  return EGL_NO_DISPLAY;
}

}  // namespace

std::unique_ptr<Context> Context::create_headless(Status& error, const ContextOptions& options) {
  std::unique_ptr<Context> self(new Context);
  self->impl_ = std::make_unique<Impl>();
  Impl& impl = *self->impl_;
  impl.display = open_display(error);
  if (impl.display == EGL_NO_DISPLAY) return nullptr;
  if (!eglBindAPI(EGL_OPENGL_API)) {
    error = Status::failure(Result::gpu_error, "EGL cannot bind the OpenGL API");
    eglTerminate(impl.display);
    return nullptr;
  }
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               4,
                               EGL_CONTEXT_MINOR_VERSION,
                               5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_CONTEXT_OPENGL_DEBUG,
                               options.debug ? EGL_TRUE : EGL_FALSE,
                               EGL_NONE};
  impl.context = eglCreateContext(impl.display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (impl.context == EGL_NO_CONTEXT) {
    error = Status::failure(
        Result::gpu_error, std::string("no OpenGL 4.5 core context (") + egl_error_name(eglGetError()) + ")");
    eglTerminate(impl.display);
    return nullptr;
  }
  impl.owned = true;
  if (!eglMakeCurrent(impl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl.context)) {
    error = Status::failure(Result::gpu_error, std::string("cannot make the context current (") +
                                                   egl_error_name(eglGetError()) + ")");
    return nullptr;  // the destructor releases the context and display
  }
  if (!self->finish_setup(error, options)) return nullptr;
  return self;
}

std::unique_ptr<Context> Context::adopt_current(Status& error, const ContextOptions& options) {
  std::unique_ptr<Context> self(new Context);
  self->impl_ = std::make_unique<Impl>();
  if (!self->finish_setup(error, options)) return nullptr;
  return self;
}

bool Context::finish_setup(Status& error, const ContextOptions& options) {
  echo_ = options.echo_messages;
  if (epoxy_gl_version() < 45) {
    error = Status::failure(Result::gpu_error, "OpenGL 4.5 is needed, the context offers " +
                                                   std::to_string(epoxy_gl_version() / 10) + "." +
                                                   std::to_string(epoxy_gl_version() % 10));
    return false;
  }
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  renderer_ = r ? r : "?";
  version_ = v ? v : "?";
  if (options.debug) {
    Impl& impl = *impl_;
    impl.host_debug_output = glIsEnabled(GL_DEBUG_OUTPUT);
    impl.host_debug_synchronous = glIsEnabled(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glGetPointerv(GL_DEBUG_CALLBACK_FUNCTION, &impl.host_callback);
    glGetPointerv(GL_DEBUG_CALLBACK_USER_PARAM, &impl.host_user_param);
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(on_debug_message, this);
    debug_callback_ = true;
    // The message filter cannot be read back, so only a context of our own gets one (the callback
    // drops notifications either way).
    if (impl.owned)
      glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DEBUG_SEVERITY_NOTIFICATION, 0, nullptr, GL_FALSE);
  }
  return true;
}

Context::~Context() {
  if (debug_callback_) {
    // What the context had before: the host's own callback (or none) and its debug switches.
    const Impl& impl = *impl_;
    glDebugMessageCallback(reinterpret_cast<GLDEBUGPROC>(impl.host_callback), impl.host_user_param);
    impl.host_debug_output ? glEnable(GL_DEBUG_OUTPUT) : glDisable(GL_DEBUG_OUTPUT);
    impl.host_debug_synchronous ? glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS)
                                : glDisable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
  }
  if (impl_ && impl_->owned) {
    eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(impl_->display, impl_->context);
    // The display is not terminated: EGL displays are per process and eglTerminate would unload the
    // driver while it still holds allocations (LeakSanitizer then reports them from an unknown
    // module); the process's exit releases it.
    eglReleaseThread();
  }
}

std::vector<std::string> Context::take_messages() {
  std::vector<std::string> out;
  out.swap(messages_);
  return out;
}

bool Context::check_errors(const char* where) {
  bool ok = true;
  for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError()) {
    ok = false;
    ++errors_;
    char line[96];
    std::snprintf(line, sizeof line, "GL error 0x%04x after %s", unsigned(e), where);
    messages_.push_back(line);
  }
  return ok;
}

}  // namespace wr::gl
