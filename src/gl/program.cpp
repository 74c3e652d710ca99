#include "wrinkles/gl/program.h"

#include <cstring>
#include <regex>
#include <sstream>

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

bool expand(const std::string& name, const std::string& text, std::string& out, std::vector<std::string>& files,
            std::vector<std::string>& included, std::string& error, int depth) {
  const int index = int(files.size());
  files.push_back(name);
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    size_t p = line.find_first_not_of(" \t");
    if (p != std::string::npos && line.compare(p, 8, "#include") == 0) {
      const size_t open = line.find('"', p), close = open == std::string::npos ? open : line.find('"', open + 1);
      if (close == std::string::npos) {
        error = name + ":" + std::to_string(number) + ": malformed #include";
        return false;
      }
      const std::string file = line.substr(open + 1, close - open - 1);
      const char* body = detail::find_shader_file(file.c_str());
      if (!body || depth > 16) {
        error = name + ":" + std::to_string(number) + ": cannot include \"" + file + "\"";
        return false;
      }
      bool seen = false;
      for (const std::string& f : included) seen |= f == file;
      if (!seen) {
        included.push_back(file);
        out += "#line 1 " + std::to_string(files.size()) + "\n";
        if (!expand(file, body, out, files, included, error, depth + 1)) return false;
      }
      out += "#line " + std::to_string(number + 1) + " " + std::to_string(index) + "\n";
      continue;
    }
    out += line;
    out += '\n';
    // #version must come first; right after it, say which source string this is.
    if (p != std::string::npos && line.compare(p, 8, "#version") == 0)
      out += "#line " + std::to_string(number + 1) + " " + std::to_string(index) + "\n";
  }
  return true;
}

std::string compile(GLuint& shader, GLenum stage, const std::string& name, const std::string& text) {
  std::string source;
  std::vector<std::string> files;
  if (std::string error = expand_includes(name, text, source, files); !error.empty()) return error;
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

std::string expand_includes(const std::string& name, const std::string& text, std::string& out,
                            std::vector<std::string>& files) {
  std::vector<std::string> included;
  std::string error;
  out.clear();
  files.clear();
  if (!expand(name, text, out, files, included, error, 0)) return error;
  return "";
}

std::string translate_log(const std::string& log, const std::vector<std::string>& files) {
  // source-string:line in the three common spellings
  static const std::regex pattern(R"(^\s*(ERROR: |WARNING: )?(\d+)(?::(\d+)(?:\(\d+\))?|\((\d+)\))\s*:?\s*)");
  std::istringstream in(log);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    while (!line.empty() && line.back() == '\r') line.pop_back();
    std::smatch m;
    std::string text = line;
    if (std::regex_search(line, m, pattern)) {
      const size_t index = size_t(std::stoul(m[2].str()));
      const std::string number = m[3].matched ? m[3].str() : m[4].str();
      const std::string file = index < files.size() ? files[index] : "source " + m[2].str();
      std::string rest = m.suffix().str();
      if (m[1].matched) {
        std::string tag = m[1].str();
        for (char& c : tag) c = char(std::tolower(static_cast<unsigned char>(c)));
        rest = tag + rest;  // "error: ..."
      }
      text = file + ":" + number + ": " + rest;
    }
    if (!out.empty()) out += "; ";
    out += text;
  }
  return out;
}

std::string build_program_from_source(Program& out, const std::vector<ShaderSource>& sources) {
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
    return error;
  }
  out = Program(program);
  return "";
}

std::string build_program(Program& out, std::initializer_list<const char*> files) {
  std::vector<ShaderSource> sources;
  for (const char* f : files) {
    const char* text = detail::find_shader_file(f);
    if (!text) return std::string(f) + ": no such embedded shader";
    sources.push_back({stage_of(f), f, text});
  }
  return build_program_from_source(out, sources);
}

}  // namespace wr::gl
