// Small helpers for the subcommands' argument parsing: every failure is one line on stderr.
#pragma once

#include <sys/stat.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "wrinkles/io/gltf.h"
#include "wrinkles/names.h"
#include "wrinkles/strain.h"

namespace wr::tools {

// Prints "wrinkles COMMAND: MESSAGE" as one line on stderr and returns `code` (2: a bad command line,
// 1: a bad input file or a failed write).
inline int report(const char* command, const std::string& message, int code) {
  std::fprintf(stderr, "wrinkles %s: %s\n", command, message.c_str());
  return code;
}

// Parses a finite number; false if `s` is not one.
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

// Parses decimal digits at `s` (no sign, no space) as a whole number of at most `max`, advancing `s`
// past them; false when there is no digit or the number exceeds `max` (no wrap at any width).
inline bool parse_digits(const char*& s, uint64_t max, uint64_t& out) {
  if (*s < '0' || *s > '9') return false;
  uint64_t v = 0;
  for (; *s >= '0' && *s <= '9'; ++s) {
    v = v * 10 + uint64_t(*s - '0');
    if (v > max) return false;
  }
  out = v;
  return true;
}

// Parses "A<sep>B" (two whole numbers, each at most `max`, nothing else); false otherwise.
inline bool parse_pair(const char* s, char sep, uint64_t max, uint64_t& a, uint64_t& b) {
  return parse_digits(s, max, a) && *s++ == sep && parse_digits(s, max, b) && *s == '\0';
}

// Parses "WxH" with both sides in [lo, hi]; false otherwise.
inline bool parse_size(const char* s, uint32_t& w, uint32_t& h, unsigned lo, unsigned hi) {
  uint64_t a = 0, b = 0;
  if (!parse_pair(s, 'x', hi, a, b) || a < lo || b < lo) return false;
  w = uint32_t(a);
  h = uint32_t(b);
  return true;
}

// Parses "A:B" frame numbers with 0 <= A <= B <= A + 100000 and B < 2^31; false otherwise.
inline bool parse_frames(const char* s, int& first, int& last) {
  uint64_t a = 0, b = 0;
  if (!parse_pair(s, ':', 0x7fffffff, a, b) || b < a || b - a > 100000) return false;
  first = int(a);
  last = int(b);
  return true;
}

// --frames A:B for `command`: parse_frames, or one line saying which rule the value breaks (the
// syntax, or the count of frames) for exit code 2 (the caller's); returns false then.
inline bool frames_option(const char* command, const char* value, int& first, int& last) {
  if (parse_frames(value, first, last)) return true;
  uint64_t a = 0, b = 0;
  if (parse_pair(value, ':', 0x7fffffff, a, b) && b >= a)
    report(command,
           "--frames " + std::string(value) + " asks for " + std::to_string(b - a + 1) +
               " frames; at most 100001 (B <= A + 100000)",
           2);
  else
    report(
        command,
        "--frames must be A:B with 0 <= A <= B (whole numbers below 2^31), got '" + std::string(value) + "'",
        2);
  return false;
}

// An option's number in [lo, hi]; on failure reports "OPTION must be a number in [lo, hi], got 'V'"
// for `command` (exit code 2 is the caller's) and returns false.
inline bool number_option(const char* command, const std::string& option, const char* value, float& dst,
                          float lo, float hi) {
  if (parse_float(value, dst) && dst >= lo && dst <= hi) return true;
  char range[64];
  std::snprintf(range, sizeof range, "[%g, %g]", double(lo), double(hi));
  report(command, option + " must be a number in " + range + ", got '" + value + "'", 2);
  return false;
}

// An option naming an enum value (its one table, names.h); on failure reports "OPTION must be a, b or
// c, got 'V'" for `command` (exit code 2 is the caller's) and returns false.
template <NamedEnum E>
bool enum_option(const char* command, const std::string& option, const char* value, E& out) {
  if (parse_name(value, out)) return true;
  report(command, option + " must be " + name_list<E>(" or ") + ", got '" + value + "'", 2);
  return false;
}

// For a step that cannot fail on input that was validated before it (a mesh loaded and checked):
// a failure there is a bug in wrinkles, reported as such (exit 70, EX_SOFTWARE) rather than ignored.
inline void expect_valid(const Status& status) {
  if (status) return;
  std::fprintf(stderr, "wrinkles: internal error (please report it): %s\n", status.message.c_str());
  std::exit(70);
}

// The beyond-the-talk options (strain.h), shared by the subcommands that take them: --measure, --iterations,
// --power, --temporal-attack, --temporal-release, --step. True when `option` is one of them (`ok`
// false and the message printed when its value is bad); false for any other option.
inline constexpr const char* kStrainOptions[] = {"--measure",         "--iterations",       "--power",
                                                 "--temporal-attack", "--temporal-release", "--step"};
inline bool strain_option(const char* command, const std::string& option, const char* value, StrainOptions& o,
                          float& step, bool& ok) {
  ok = true;
  float f = 0;
  if (option == "--measure")
    ok = enum_option(command, option, value, o.measure);
  else if (option == "--iterations") {
    ok = parse_float(value, f) && f >= 0 && f <= float(kMaxIterations) && f == std::floor(f);
    if (ok)
      o.iterations = uint32_t(f);
    else
      report(command,
             "--iterations must be a whole number in [0, " + std::to_string(kMaxIterations) + "], got '" +
                 value + "'",
             2);
  } else if (option == "--power") {
    ok = parse_float(value, f) && f > 0 && f <= 100;
    if (ok)
      o.power = f;
    else
      report(command, "--power must be a number in (0, 100], got '" + std::string(value) + "'", 2);
  } else if (option == "--temporal-attack")
    ok = number_option(command, option, value, o.attack, 0, 1e4f);
  else if (option == "--temporal-release")
    ok = number_option(command, option, value, o.release, 0, 1e4f);
  else if (option == "--step") {
    ok = parse_float(value, f) && f >= 1e-4f && f <= 10;
    if (ok)
      step = f;
    else
      report(command, "--step must be a number of seconds in [0.0001, 10], got '" + std::string(value) + "'",
             2);
  } else
    return false;
  return true;
}

// The temporal simulation's cost is its work, steps x vertices: at most this many vertex-steps (a few
// seconds on a 2-core machine). On failure reports why for `command` and returns false.
inline constexpr uint64_t kMaxSimulationWork = uint64_t(1) << 27;
inline bool simulation_fits(const char* command, double time, double step, uint64_t vertices) {
  const uint64_t steps = uint64_t(std::ceil(time / step)), work = steps * vertices;
  if (work <= kMaxSimulationWork) return true;
  report(command,
         "--time / --step is " + std::to_string(steps) + " steps of temporal simulation on " +
             std::to_string(vertices) + " vertices (" + std::to_string(work) + " vertex-steps); at most " +
             std::to_string(kMaxSimulationWork) + ": raise --step or lower --time",
         2);
  return false;
}

// The limits every subcommand shares (docs/conventions.md, "Limits").
inline constexpr float kMaxTime = 1e6f;           // --time in seconds: [0, kMaxTime]
inline constexpr unsigned kMinImageSide = 16;     // --size WxH, each side in [kMinImageSide, kMaxImageSide]
inline constexpr unsigned kMaxImageSide = 16384;  // (and at most the GL's GL_MAX_RENDERBUFFER_SIZE)
inline bool size_option(const char* command, const char* value, uint32_t& w, uint32_t& h) {
  if (parse_size(value, w, h, kMinImageSide, kMaxImageSide)) return true;
  report(command,
         "--size must be WxH with each side in " + std::to_string(kMinImageSide) + ".." +
             std::to_string(kMaxImageSide) + ", got '" + value + "'",
         2);
  return false;
}

// Whether `path` ends in `extension` (".csv"), in any case.
inline bool has_extension(const std::string& path, const std::string& extension) {
  if (path.size() <= extension.size()) return false;
  for (size_t i = 0; i < extension.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(path[path.size() - extension.size() + i])) != extension[i])
      return false;
  return true;
}

// Whether `path` may take an output of the format `extension` names: a name ending in it, or a
// device or FIFO that is there already (/dev/null, /dev/stdout, a named pipe: written in place).
inline bool output_named_as(const std::string& path, const std::string& extension) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode)) return true;
  return has_extension(path, extension);
}

// The animation named `name`, or numbered by it ("0", "1"...); -1 if there is none.
inline int find_animation(const io::Scene& scene, const std::string& name) {
  for (size_t i = 0; i < scene.animations.size(); ++i)
    if (scene.animations[i].name == name) return int(i);
  float index;
  if (parse_float(name.c_str(), index) && index >= 0 && index == float(int(index)) &&
      size_t(index) < scene.animations.size())
    return int(index);
  return -1;
}

}  // namespace wr::tools
