// Files embedded in a binary at build time: cmake/embed_files.cmake writes a source defining an array
// of these (the Vulkan pipeline's SPIR-V, the demo's face), and its user declares it.
#pragma once

#include <cstddef>

namespace wr::detail {

struct EmbeddedFile {
  const char* name;  // the file's name (less a suffix the build strips)
  const unsigned char* bytes;
  size_t size;
};

}  // namespace wr::detail
