// The one `#include "file"` expander of the project's GLSL: the GL layer runs it on every shader it
// compiles (files found among the embedded ones, parts marked with #line so that compile errors name
// the file), and the build runs it (wrinkles_expand_shader) to write each pipeline shader as one
// self-contained file for Vulkan, spirv-cross and an engine's own pipeline (parts marked with
// comments). Each file is included once per expansion; includes nest up to 16 deep.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace wr::gl::detail {

// The text of the file `name` names, or false when there is none.
using ShaderLookup = std::function<bool(const std::string& name, std::string& text)>;

enum class IncludeMarks {
  line_directives,  // "#line N K" around each part; files[K] names source string K
  comments          // "// ---- FILE" and "// ---- end of FILE" around each part
};

// Expands `text` (the file `name`) into `out`; `files` gets the names of the parts in the order
// numbered. False, with `error` = "NAME:LINE: cannot include "X"" (or "malformed #include"), when an
// include cannot be read.
bool expand_shader_includes(const std::string& name, const std::string& text, const ShaderLookup& lookup,
                            IncludeMarks marks, std::string& out, std::vector<std::string>& files,
                            std::string& error);

}  // namespace wr::gl::detail
