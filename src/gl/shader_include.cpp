#include "shader_include.h"

#include <sstream>

namespace wr::gl::detail {
namespace {

struct Expansion {
  const ShaderLookup& lookup;
  IncludeMarks marks;
  std::string& out;
  std::vector<std::string>& files;
  std::vector<std::string> included;
  std::string& error;
};

bool expand(Expansion& x, const std::string& name, const std::string& text, int depth) {
  const int index = int(x.files.size());
  x.files.push_back(name);
  const bool lines = x.marks == IncludeMarks::line_directives;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t p = line.find_first_not_of(" \t");
    if (p != std::string::npos && line.compare(p, 8, "#include") == 0) {
      const size_t open = line.find('"', p);
      const size_t close = open == std::string::npos ? open : line.find('"', open + 1);
      if (close == std::string::npos) {
        x.error = name + ":" + std::to_string(number) + ": malformed #include";
        return false;
      }
      const std::string file = line.substr(open + 1, close - open - 1);
      std::string body;
      if (depth > 16 || !x.lookup(file, body)) {
        x.error = name + ":" + std::to_string(number) + ": cannot include \"" + file + "\"";
        return false;
      }
      bool seen = false;
      for (const std::string& f : x.included) seen |= f == file;
      if (!seen) {
        x.included.push_back(file);
        x.out += lines ? "#line 1 " + std::to_string(x.files.size()) + "\n" : "// ---- " + file + "\n";
        if (!expand(x, file, body, depth + 1)) return false;
        if (!lines) x.out += "// ---- end of " + file + "\n";
      }
      if (lines) x.out += "#line " + std::to_string(number + 1) + " " + std::to_string(index) + "\n";
      continue;
    }
    x.out += line;
    x.out += '\n';
    // #version must come first; right after it, say which source string this is.
    if (lines && p != std::string::npos && line.compare(p, 8, "#version") == 0)
      x.out += "#line " + std::to_string(number + 1) + " " + std::to_string(index) + "\n";
  }
  return true;
}

}  // namespace

bool expand_shader_includes(const std::string& name, const std::string& text, const ShaderLookup& lookup,
                            IncludeMarks marks, std::string& out, std::vector<std::string>& files,
                            std::string& error) {
  out.clear();
  files.clear();
  Expansion x{lookup, marks, out, files, {}, error};
  return expand(x, name, text, 0);
}

}  // namespace wr::gl::detail
