#include "wrinkles/gl/program.h"

#include <epoxy/gl.h>

#include <cstring>
#include <sstream>

#include "shader_include.h"
#include "shader_sources.h"

namespace wr::gl {

void Program::reset() {
  if (id_) glDeleteProgram(id_);
  id_ = 0;
}

namespace {

GLenum stage_of(const char* file) {
  const char* dot = std::strrchr(file, '.');
  if (!dot) return 0;
  if (!std::strcmp(dot, ".vert")) return GL_VERTEX_SHADER;
  if (!std::strcmp(dot, ".geom")) return GL_GEOMETRY_SHADER;
  if (!std::strcmp(dot, ".frag")) return GL_FRAGMENT_SHADER;
  if (!std::strcmp(dot, ".comp")) return GL_COMPUTE_SHADER;
  return 0;
}

std::string compile(GLuint& shader, GLenum stage, const std::string& name, const std::string& text) {
  std::string source;
  std::vector<std::string> files;
  if (Status error = expand_includes(name, text, source, files); !error) return error.message;
  shader = glCreateShader(stage);
  const char* s = source.c_str();
  glShaderSource(shader, 1, &s, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok) return "";
  GLint length = 0;
  glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
  std::string log(size_t(length > 0 ? length : 1), '\0');
  glGetShaderInfoLog(shader, GLsizei(log.size()), nullptr, log.data());
  log.resize(std::strlen(log.c_str()));
  const std::string message = translate_log(log, files);
  return message.empty() ? name + ": does not compile" : message;
}

}  // namespace

Status expand_includes(const std::string& name, const std::string& text, std::string& out,
                       std::vector<std::string>& files) {
  const detail::ShaderLookup embedded = [](const std::string& file, std::string& body) {
    const char* found = detail::find_shader_file(file.c_str());
    if (found) body = found;
    return found != nullptr;
  };
  std::string error;
  if (!detail::expand_shader_includes(name, text, embedded, detail::IncludeMarks::line_directives, out, files,
                                      error))
    return Status::failure(Result::invalid_data, error);
  return {};
}

namespace {

// Reads digits at s[i]; false if there are none.
bool digits(const std::string& s, size_t& i, std::string& out) {
  const size_t start = i;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
  out = s.substr(start, i - start);
  return i > start && out.size() < 9;
}

// "S:L(C):", "S:L:", "S(L) :" after an optional "ERROR: " / "WARNING: "; sets the source string,
// the line, the tag ("error: ") and where the message starts.
bool parse_location(const std::string& line, std::string& source, std::string& number, std::string& tag,
                    size_t& rest) {
  size_t i = line.find_first_not_of(" \t");
  if (i == std::string::npos) return false;
  tag.clear();
  for (const char* prefix : {"ERROR: ", "WARNING: "})
    if (line.compare(i, std::strlen(prefix), prefix) == 0) {
      tag = prefix[0] == 'E' ? "error: " : "warning: ";
      i += std::strlen(prefix);
    }
  if (!digits(line, i, source) || i >= line.size()) return false;
  if (line[i] == ':') {
    ++i;
    if (!digits(line, i, number)) return false;
    if (i < line.size() && line[i] == '(') {
      const size_t close = line.find(')', i);
      if (close == std::string::npos) return false;
      i = close + 1;
    }
  } else if (line[i] == '(') {
    ++i;
    if (!digits(line, i, number) || i >= line.size() || line[i] != ')') return false;
    ++i;
  } else {
    return false;
  }
  while (i < line.size() && (line[i] == ' ' || line[i] == ':')) ++i;
  rest = i;
  return true;
}

}  // namespace

std::string translate_log(const std::string& log, const std::vector<std::string>& files) {
  std::istringstream in(log);
  std::string line, out, source, number, tag;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    size_t rest = 0;
    std::string text = line;
    if (parse_location(line, source, number, tag, rest)) {
      const size_t index = size_t(std::stoul(source));
      const std::string file = index < files.size() ? files[index] : "source " + source;
      text = file + ":" + number + ": " + tag + line.substr(rest);
    }
    if (!out.empty()) out += "; ";
    out += text;
  }
  return out;
}

Status build_program_from_source(Program& out, const std::vector<ShaderSource>& sources) {
  const GLuint program = glCreateProgram();
  std::vector<GLuint> shaders;
  std::string error;
  for (const ShaderSource& s : sources) {
    GLuint shader = 0;
    error = compile(shader, s.stage, s.name, s.text);
    if (shader) shaders.push_back(shader);
    if (!error.empty()) break;
    glAttachShader(program, shader);
  }
  if (error.empty()) {
    glLinkProgram(program);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      GLint length = 0;
      glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
      std::string log(size_t(length > 0 ? length : 1), '\0');
      glGetProgramInfoLog(program, GLsizei(log.size()), nullptr, log.data());
      log.resize(std::strlen(log.c_str()));
      std::string names;
      for (const ShaderSource& s : sources) names += (names.empty() ? "" : " + ") + s.name;
      std::string flat;
      for (char c : log) flat += c == '\n' ? ' ' : c;
      error = names + ": link failed: " + flat;
    }
  }
  for (GLuint s : shaders) glDeleteShader(s);
  if (!error.empty()) {
    glDeleteProgram(program);
    return Status::failure(Result::gpu_error, error);
  }
  out = Program(program);
  return {};
}

Status build_program(Program& out, std::initializer_list<const char*> files) {
  std::vector<ShaderSource> sources;
  for (const char* f : files) {
    const char* text = detail::find_shader_file(f);
    if (!text) return Status::failure(Result::gpu_error, std::string(f) + ": no such embedded shader");
    sources.push_back({stage_of(f), f, text});
  }
  return build_program_from_source(out, sources);
}

}  // namespace wr::gl
