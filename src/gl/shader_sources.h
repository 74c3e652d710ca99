// The shader files, embedded at build time (cmake/embed_shaders.cmake), found by file name.
#pragma once
#include <cstddef>

namespace wr::gl::detail {

struct ShaderFile {
  const char* name;  // file name without folder, e.g. "shade.frag"
  const char* text;
};
extern const ShaderFile kShaderFiles[];
extern const size_t kShaderFileCount;

// nullptr when no embedded file has that name.
inline const char* find_shader_file(const char* name) {
  for (size_t i = 0; i < kShaderFileCount; ++i) {
    const char* a = kShaderFiles[i].name;
    const char* b = name;
    while (*a && *a == *b) ++a, ++b;
    if (*a == 0 && *b == 0) return kShaderFiles[i].text;
  }
  return nullptr;
}

}  // namespace wr::gl::detail
