// GLSL programs built from the embedded shader files (shaders/, shaders/gl/), with `#include "name"`
// resolved by file name. Compile and link errors name the shader file and line where the driver
// reported them, e.g. "shade.frag:42: error: `foo' undeclared".
#pragma once

// GL object names are plain unsigned ints (GLuint): no GL header here, the host keeps its loader.

#include <initializer_list>
#include <string>
#include <vector>

#include "wrinkles/status.h"

namespace wr::gl {

// A GL object name that deletes itself (move-only).
class Program {
 public:
  Program() = default;
  explicit Program(unsigned id) : id_(id) {}
  Program(Program&& o) noexcept : id_(o.id_) { o.id_ = 0; }
  Program& operator=(Program&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = 0;
    }
    return *this;
  }
  ~Program() { reset(); }
  unsigned id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset();

 private:
  unsigned id_ = 0;
};

struct ShaderSource {
  unsigned stage;    // GL_VERTEX_SHADER, GL_GEOMETRY_SHADER, GL_FRAGMENT_SHADER, GL_COMPUTE_SHADER
  std::string name;  // what messages call it; for build_program, the embedded file's name
  std::string text;  // for build_program_from_source; ignored by build_program
};

// Expands the `#include "file"` lines of `text` (embedded files, each included once per source
// string) into `out`, marking each part with `#line N K`; files[K] is the name of source string K.
// Returns ok or Result::invalid_data and "NAME:LINE: cannot include "X"".
Status expand_includes(const std::string& name, const std::string& text, std::string& out,
                       std::vector<std::string>& files);

// Rewrites a driver's info log so that "0:12(5): error" (Mesa), "0(12) : error" (NVIDIA) and
// "ERROR: 0:12:" (others) read "FILE:12: error", and joins its lines with "; ".
std::string translate_log(const std::string& log, const std::vector<std::string>& files);

// Builds a program from embedded shader files (by name). Returns ok or Result::gpu_error and one line
// naming the file.
Status build_program(Program& out, std::initializer_list<const char*> files);
// The same from given texts (tests, users' own shaders); includes still resolve to embedded files.
Status build_program_from_source(Program& out, const std::vector<ShaderSource>& sources);

}  // namespace wr::gl
