// The one include expander (src/gl/shader_include.h) in its two forms: the GL layer's (#line marks)
// and the build's (comment marks) give the same code, each file once, and name what they cannot
// include.
#include "shader_include.h"

#include <gtest/gtest.h>

#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace wr::gl::detail {
namespace {

// a.glsl includes b.glsl twice and c.glsl; c.glsl includes b.glsl again.
const std::map<std::string, std::string> kFiles = {
    {"b.glsl", "float b() { return 1.0; }\n"},
    {"c.glsl", "#include \"b.glsl\"\nfloat c() { return b(); }\n"},
};
const ShaderLookup kLookup = [](const std::string& name, std::string& text) {
  const auto it = kFiles.find(name);
  if (it == kFiles.end()) return false;
  text = it->second;
  return true;
};
const std::string kMain =
    "#version 450\n#include \"b.glsl\"\n  #include \"b.glsl\"\n#include \"c.glsl\"\nvoid main() {}\n";

// The lines that are code: neither #line nor "// ----" marks.
std::vector<std::string> code(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("#line ", 0) != 0 && line.rfind("// ---- ", 0) != 0) out.push_back(line);
  return out;
}

TEST(ShaderInclude, BothMarksGiveTheSameCodeWithEachFileOnce) {
  std::string lines, comments, error;
  std::vector<std::string> files_l, files_c;
  ASSERT_TRUE(
      expand_shader_includes("a.comp", kMain, kLookup, IncludeMarks::line_directives, lines, files_l, error))
      << error;
  ASSERT_TRUE(
      expand_shader_includes("a.comp", kMain, kLookup, IncludeMarks::comments, comments, files_c, error))
      << error;
  const std::vector<std::string> want = {"#version 450", "float b() { return 1.0; }",
                                         "float c() { return b(); }", "void main() {}"};
  EXPECT_EQ(code(lines), want);
  EXPECT_EQ(code(comments), want);
  EXPECT_EQ(files_l, (std::vector<std::string>{"a.comp", "b.glsl", "c.glsl"}));
  EXPECT_EQ(files_c, files_l);
  // The GL form: source string 1 (b.glsl) starts at its line 1; back in a.comp at line 3.
  EXPECT_NE(lines.find("#version 450\n#line 2 0\n#line 1 1\nfloat b()"), std::string::npos) << lines;
  EXPECT_NE(comments.find("// ---- b.glsl\nfloat b() { return 1.0; }\n// ---- end of b.glsl\n"),
            std::string::npos)
      << comments;
}

TEST(ShaderInclude, AFileItCannotIncludeIsNamedWithItsLine) {
  std::string out, error;
  std::vector<std::string> files;
  EXPECT_FALSE(expand_shader_includes("a.comp", "#version 450\n\n#include \"gone.glsl\"\n", kLookup,
                                      IncludeMarks::comments, out, files, error));
  EXPECT_EQ(error, "a.comp:3: cannot include \"gone.glsl\"");
  EXPECT_FALSE(expand_shader_includes("a.comp", "#include <b.glsl>\n", kLookup, IncludeMarks::line_directives,
                                      out, files, error));
  EXPECT_EQ(error, "a.comp:1: malformed #include");
}

}  // namespace
}  // namespace wr::gl::detail
