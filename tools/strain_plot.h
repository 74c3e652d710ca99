// The demo's plot of temporal smoothing (beyond the talk): one vertex's weight over time on a jittery bend,
// without and with temporal smoothing, computed with the CPU core (strain.h) and drawn into an RGBA8
// image with the contact sheet's font.
#pragma once

#include <cstdint>
#include <vector>

#include "label.h"

namespace wr::tools {

struct StrainSeries {
  std::vector<float> times, raw, smoothed;  // one entry per frame
};

// The inner elbow of a generated sleeve bending 0 -> 100 -> 0 degrees over `seconds`, with +-jitter
// degrees of frame-to-frame noise (a fixed sequence) at `fps`; its weight without and with temporal
// smoothing of the given time constants.
StrainSeries jittery_elbow_series(float attack, float release, float seconds = 2.0f, float fps = 60.0f, float jitter = 9.0f);

// The series as a plot filling w x h of `rgba` (which is w x h, RGBA8): the weight axis [-0.2, 1]
// with its 0 line, the raw weight in light blue, the smoothed one in red, a legend; `font` may be
// unloaded (no text).
void draw_series(std::vector<uint8_t>& rgba, uint32_t w, uint32_t h, const StrainSeries& series, const Font& font);

}  // namespace wr::tools
