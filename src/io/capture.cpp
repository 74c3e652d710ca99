// Facial-capture takes: Live Link Face's CSV and plain CSV with a time column (capture.h).
#include "wrinkles/io/capture.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include "text.h"
#include "wrinkles/io/image.h"  // read_file_bytes

namespace wr::io {

const std::array<const char*, 52> kArkitBlendshapes = {
    "eyeBlinkLeft",      "eyeLookDownLeft",    "eyeLookInLeft",
    "eyeLookOutLeft",    "eyeLookUpLeft",      "eyeSquintLeft",
    "eyeWideLeft",       "eyeBlinkRight",      "eyeLookDownRight",
    "eyeLookInRight",    "eyeLookOutRight",    "eyeLookUpRight",
    "eyeSquintRight",    "eyeWideRight",       "jawForward",
    "jawLeft",           "jawRight",           "jawOpen",
    "mouthClose",        "mouthFunnel",        "mouthPucker",
    "mouthLeft",         "mouthRight",         "mouthSmileLeft",
    "mouthSmileRight",   "mouthFrownLeft",     "mouthFrownRight",
    "mouthDimpleLeft",   "mouthDimpleRight",   "mouthStretchLeft",
    "mouthStretchRight", "mouthRollLower",     "mouthRollUpper",
    "mouthShrugLower",   "mouthShrugUpper",    "mouthPressLeft",
    "mouthPressRight",   "mouthLowerDownLeft", "mouthLowerDownRight",
    "mouthUpperUpLeft",  "mouthUpperUpRight",  "browDownLeft",
    "browDownRight",     "browInnerUp",        "browOuterUpLeft",
    "browOuterUpRight",  "cheekPuff",          "cheekSquintLeft",
    "cheekSquintRight",  "noseSneerLeft",      "noseSneerRight",
    "tongueOut"};

namespace {

// Blendshape coefficients are in [0, 1]; anything beyond a million is not a coefficient (and a float
// interpolating between two such values could overflow). Times: a year of seconds.
constexpr double kMaxValue = 1e6, kMaxSeconds = 3.2e7;

bool same_letters(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  for (size_t start = 0;;) {
    const size_t comma = line.find(',', start);
    out.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

// A finite decimal number filling the whole field.
bool number(std::string_view s, double& out) {
  if (s.empty()) return false;
  const std::string text(s);
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(out);
}

// HH:MM:SS:FF[.fraction] in seconds at `fps`.
bool timecode(std::string_view s, float fps, double& out) {
  double part[4];
  for (int k = 0; k < 4; ++k) {
    const size_t colon = k < 3 ? s.find(':') : std::string_view::npos;
    if (k < 3 && colon == std::string_view::npos) return false;
    if (!number(s.substr(0, colon), part[k]) || part[k] < 0) return false;
    if (k < 3 && part[k] != std::floor(part[k])) return false;  // only the frames may have a fraction
    s = k < 3 ? s.substr(colon + 1) : std::string_view();
  }
  if (part[0] >= 24 || part[1] >= 60 || part[2] >= 60 || part[3] >= double(fps) + 1)
    return false;  // a time of day
  out = part[0] * 3600 + part[1] * 60 + part[2] + part[3] / double(fps);
  return true;
}

}  // namespace

int arkit_index(std::string_view name) {
  for (size_t i = 0; i < kArkitBlendshapes.size(); ++i)
    if (same_letters(name, kArkitBlendshapes[i])) return int(i);
  return -1;
}

float CaptureTake::sample(int index, float t) const {
  if (index < 0 || index >= 52 || column_of[size_t(index)] < 0 || times.empty()) return 0.0f;
  const size_t c = size_t(column_of[size_t(index)]), n = arkit.size();
  if (!(t > times.front())) return values[c];
  if (t >= times.back()) return values[(times.size() - 1) * n + c];
  const size_t i = size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const float dt = times[i + 1] - times[i], u = dt > 0 ? (t - times[i]) / dt : 0.0f;
  const float a = values[i * n + c], b = values[(i + 1) * n + c];
  return a + (b - a) * u;
}

Status parse_capture(std::string_view text, const std::string& name, float fps, CaptureTake& out) {
  out = CaptureTake{};
  out.file = name;
  out.column_of.fill(-1);
  auto bad = [&](size_t line, const std::string& why) {
    out = CaptureTake{};
    return Status::failure(Result::invalid_data,
                           name + ":" + std::to_string(line) + ": " + detail::printable(why));
  };
  if (!(fps >= kMinCaptureFps) || !(fps <= kMaxCaptureFps))
    return Status::failure(Result::invalid_argument, name + ": fps must be in [0.001, 1000]");
  size_t line_number = 0, at = 0;
  auto next_line = [&](std::string_view& line) {
    if (at >= text.size()) return false;
    const size_t end = text.find('\n', at);
    line = text.substr(at, end == std::string_view::npos ? std::string_view::npos : end - at);
    at = end == std::string_view::npos ? text.size() : end + 1;
    ++line_number;
    return true;
  };
  if (text.substr(0, 3) == "\xEF\xBB\xBF")
    at = 3;  // a UTF-8 byte order mark (Excel writes one) is not part of the header
  std::string_view line;
  if (!next_line(line)) return Status::failure(Result::data_too_short, name + ": empty file");
  const std::vector<std::string_view> header = fields(line);
  int time_column = -1;
  bool is_timecode = false;
  std::vector<std::pair<size_t, int>> kept;  // (field, ARKit index)
  for (size_t f = 0; f < header.size(); ++f) {
    if (time_column < 0 && (same_letters(header[f], "timecode") || same_letters(header[f], "time"))) {
      time_column = int(f);
      is_timecode = same_letters(header[f], "timecode");
      continue;
    }
    const int k = arkit_index(header[f]);
    if (k >= 0 && out.column_of[size_t(k)] < 0) {
      out.column_of[size_t(k)] = int(kept.size());
      kept.push_back({f, k});
      out.arkit.push_back(k);
    }
  }
  if (time_column < 0) return bad(1, "no Timecode or time column in the header");
  double first = 0;
  while (next_line(line)) {
    if (trim(line).empty()) continue;
    const std::vector<std::string_view> row = fields(line);
    if (row.size() < header.size())
      return bad(line_number,
                 std::to_string(row.size()) + " fields, the header has " + std::to_string(header.size()));
    double t;
    const std::string_view tf = row[size_t(time_column)];
    // Seconds within a year, so that a float holds them and their differences.
    if (!(is_timecode ? timecode(tf, fps, t) : number(tf, t) && std::fabs(t) <= kMaxSeconds)) {
      std::string why = "\"";
      why.append(tf).append(is_timecode ? "\" is not a timecode HH:MM:SS:FF[.fraction]"
                                        : "\" is not a time in seconds");
      return bad(line_number, why);
    }
    if (out.times.empty()) first = is_timecode ? t : 0.0;
    const float seconds = float(t - first);
    if (!out.times.empty() && seconds < out.times.back()) return bad(line_number, "the time goes backwards");
    out.times.push_back(seconds);
    for (const auto& [f, k] : kept) {
      double v;
      if (!number(row[f], v) || std::fabs(v) > kMaxValue) {
        std::string why = kArkitBlendshapes[size_t(k)];
        why.append(": \"").append(row[f]).append(std::fabs(v) > kMaxValue ? "\" is outside [-1e6, 1e6]"
                                                                          : "\" is not a number");
        return bad(line_number, why);
      }
      out.values.push_back(float(v));
    }
  }
  if (out.times.empty()) {
    out = CaptureTake{};
    return Status::failure(Result::data_too_short, name + ": no rows after the header");
  }
  return {};
}

Status load_capture(const std::string& path, float fps, CaptureTake& out) {
  std::vector<uint8_t> bytes;
  if (Status s = read_file_bytes(path, bytes); !s) return s;
  return parse_capture(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path, fps,
                       out);
}

}  // namespace wr::io
