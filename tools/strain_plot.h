// The demo's plots (beyond the talk), computed with the CPU core (strain.h) and drawn into RGBA8
// images with the contact sheet's font: one vertex's weight over time on a jittery bend, without and
// with temporal smoothing; and the weight along the inner elbow at full bend by option.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "label.h"
#include "wrinkles/strain.h"

namespace wr::tools {

struct StrainSeries {
  std::vector<float> times, raw, smoothed;  // one entry per frame
};

// The inner elbow of a generated sleeve bending 0 -> 100 -> 0 degrees over `seconds`, with +-jitter
// degrees of frame-to-frame noise (a fixed sequence) at `fps`; its weight without and with temporal
// smoothing of the given time constants.
StrainSeries jittery_elbow_series(float attack, float release, float seconds = 2.0f, float fps = 60.0f,
                                  float jitter = 9.0f);

// The series as a plot filling w x h of `rgba` (which is w x h, RGBA8): the weight axis [-0.2, 1]
// with its 0 line, the raw weight in light blue, the smoothed one in red, a legend; `font` may be
// unloaded (no text).
void draw_series(std::vector<uint8_t>& rgba, uint32_t w, uint32_t h, const StrainSeries& series,
                 const Font& font);

// A line plot: curves of y over x, axes with ticks and their labels (units in the labels), a legend.
struct PlotCurve {
  std::vector<float> ys;  // one per x
  uint8_t rgb[3];
  std::string name;
};
struct Plot {
  std::string title, x_label, y_label;
  std::vector<float> xs;  // increasing
  std::vector<PlotCurve> curves;
  float x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  std::vector<float> x_ticks, y_ticks;
};
void draw_plot(std::vector<uint8_t>& rgba, uint32_t w, uint32_t h, const Plot& plot, const Font& font);

// The weights along a line of vertices of a mesh (rest and deformed packed float3, triangles): the
// vertices whose rest position lies within `tolerance` of the half-plane x = 0, z < 0 (the generated
// sleeve's inner elbow, -Z), one per rest y (seam twins once), sorted by y; xs their rest y and one
// curve per option (gains 1, no bias: the measure's own value). Empty when no vertex lies there.
struct Profile {
  std::vector<float> xs;
  std::vector<std::vector<float>> ys;  // per option
};
Profile inner_elbow_profile(const std::vector<float>& rest, const std::vector<uint32_t>& indices,
                            const std::vector<float>& deformed, const std::vector<StrainOptions>& options,
                            float tolerance = 1e-4f);

}  // namespace wr::tools
