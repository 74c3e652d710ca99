// Facial-capture takes: ARKit's 52 blendshape coefficients over time, as Live Link
// Face records them (a CSV whose first column is a Timecode HH:MM:SS:FF[.fraction]) or as a plain CSV
// with a `time` column in seconds. Header names are matched to ARKit's case-insensitively; other
// columns (BlendShapeCount, head and eye rotations) are ignored. Rows are sampled linearly in time.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "wrinkles/status.h"

namespace wr::io {

// ARKit's blendshape names, as Apple spells them (ARFaceAnchor.BlendShapeLocation).
extern const std::array<const char*, 52> kArkitBlendshapes;
// The index of an ARKit blendshape named `name` in any case (browinnerup, BrowInnerUp), or -1.
int arkit_index(std::string_view name);

struct CaptureTake {
  std::string file;
  std::vector<int> arkit;     // per stored column: its ARKit index
  std::vector<float> times;   // seconds, non-decreasing; a timecode take starts at 0 (its first row)
  std::vector<float> values;  // times.size() x arkit.size(), row-major
  // Where each ARKit blendshape is stored (-1: the take has no such column).
  std::array<int, 52> column_of{};
  float duration() const { return times.empty() ? 0.0f : times.back(); }
  // ARKit blendshape `index` at time t: linear between rows, the first or last row outside them, 0
  // when the take has no such column.
  float sample(int index, float t) const;
};

// Reads a take. `fps` converts a timecode's frames (FF and its fraction) to seconds (a timecode is a
// time of day: HH < 24); a `time` column is already in seconds (|t| <= 3.2e7, a year). Errors name
// the file and the line: invalid_data for a row with too few fields, a value that is not a finite
// number or lies outside [-1e6, 1e6], a time that goes backwards, or a header without a Timecode or
// time column; data_too_short for a take without rows; file_not_found / io_error.
Status load_capture(const std::string& path, float fps, CaptureTake& out);

// A take's frame rate (`fps` above, a rig's capture.fps, `rig init --capture-fps`): one range for all.
inline constexpr float kMinCaptureFps = 0.001f, kMaxCaptureFps = 1000.0f;
Status parse_capture(std::string_view text, const std::string& name, float fps, CaptureTake& out);

}  // namespace wr::io
