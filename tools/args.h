// Small helpers for the subcommands' argument parsing: every failure is one line on stderr.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "wrinkles/io/gltf.h"

namespace wr::tools {

// Parses a finite number; false if `s` is not one.
// Prints "wrinkles COMMAND: MESSAGE" as one line on stderr and returns `code` (2: a bad command line,
// 1: a bad input file or a failed write).
inline int report(const char* command, const std::string& message, int code) {
  std::fprintf(stderr, "wrinkles %s: %s\n", command, message.c_str());
  return code;
}

inline bool parse_float(const char* s, float& out) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !std::isfinite(v)) return false;
  out = float(v);
  return true;
}

// Parses "a,b,c" into numbers; false on an empty item or a non-number.
inline bool parse_float_list(const std::string& s, std::vector<float>& out) {
  out.clear();
  size_t start = 0;
  for (;;) {
    const size_t comma = s.find(',', start);
    const std::string item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    float v;
    if (item.empty() || !parse_float(item.c_str(), v)) return false;
    out.push_back(v);
    if (comma == std::string::npos) return true;
    start = comma + 1;
  }
}

// The animation named `name`, or numbered by it ("0", "1"...); -1 if there is none.
inline int find_animation(const io::Scene& scene, const std::string& name) {
  for (size_t i = 0; i < scene.animations.size(); ++i)
    if (scene.animations[i].name == name) return int(i);
  float index;
  if (parse_float(name.c_str(), index) && index >= 0 && index == float(int(index)) && size_t(index) < scene.animations.size())
    return int(index);
  return -1;
}

}  // namespace wr::tools
