// wrinkles_expand_shader IN OUT DIR...: writes the shader IN as one self-contained file OUT, its
// #include lines replaced by the files they name (found by name in the DIRs, in order), with the GL
// layer's own expander (shader_include.h). Run by the build (cmake/shaders.cmake) for the shaders it
// exports; OUT is rewritten only when its text changes, so what depends on it is not rebuilt for nothing.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "shader_include.h"

namespace {

bool read(const std::filesystem::path& path, std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  text.assign(std::istreambuf_iterator<char>(in), {});
  return !in.bad();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: wrinkles_expand_shader IN OUT DIR...\n");
    return 2;
  }
  const std::filesystem::path in = argv[1], out = argv[2];
  const std::vector<std::filesystem::path> dirs(argv + 3, argv + argc);
  std::string text;
  if (!read(in, text)) {
    std::fprintf(stderr, "wrinkles_expand_shader: %s: cannot read\n", in.c_str());
    return 1;
  }
  const wr::gl::detail::ShaderLookup lookup = [&dirs](const std::string& name, std::string& body) {
    for (const std::filesystem::path& dir : dirs)
      if (std::filesystem::is_regular_file(dir / name)) return read(dir / name, body);
    return false;
  };
  std::string expanded, error;
  std::vector<std::string> files;
  if (!wr::gl::detail::expand_shader_includes(in.filename().string(), text, lookup,
                                              wr::gl::detail::IncludeMarks::comments, expanded, files,
                                              error)) {
    std::fprintf(stderr, "wrinkles_expand_shader: %s\n", error.c_str());
    return 1;
  }
  expanded = "// Generated from shaders/gl/" + in.filename().string() +
             " by wrinkles_expand_shader (includes expanded): do not edit.\n" + expanded;
  std::string old;
  if (read(out, old) && old == expanded) return 0;
  std::filesystem::create_directories(out.parent_path());
  const std::filesystem::path tmp = out.string() + ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary);
    o << expanded;
    if (!o.flush()) {
      std::fprintf(stderr, "wrinkles_expand_shader: %s: cannot write\n", tmp.c_str());
      return 1;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::fprintf(stderr, "wrinkles_expand_shader: %s: %s\n", out.c_str(), ec.message().c_str());
    return 1;
  }
  return 0;
}
