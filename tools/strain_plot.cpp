#include "strain_plot.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "wrinkles/procedural.h"
#include "wrinkles/strain.h"

namespace wr::tools {

StrainSeries jittery_elbow_series(float attack, float release, float seconds, float fps, float jitter) {
  const TubeMesh tube = make_tube({.rings = 24, .segments = 16});
  Topology topology;
  if (!build_topology(topology, tube.indices, tube.positions.data(), tube.vertex_count(), 0)) return {};
  StrainTopology strain;
  if (!build_strain(strain, topology, tube.positions.data(), 0, nullptr, Measure::area)) return {};
  StrainScratch scratch(topology, strain, 1);
  TemporalState state;
  const uint32_t elbow = tube.vertex(tube.rings / 2, tube.segments * 7 / 8);  // the inner elbow (-Z)
  std::vector<float> deformed(tube.positions.size()), raw(tube.vertex_count()), smoothed(tube.vertex_count());
  StrainSeries out;
  uint32_t noise = 12345;
  const StrainOptions plain{}, smooth{.attack = attack, .release = release};
  const int frames = int(std::lround(seconds * fps));
  for (int f = 0; f <= frames; ++f) {
    const float t = float(f) / fps;
    noise = noise * 1664525u + 1013904223u;
    const float wobble = jitter * (float(noise >> 8) / float(1u << 24) * 2.0f - 1.0f);
    const float s = float(std::sin(std::numbers::pi * double(t) / double(seconds)));
    bend_tube(deformed.data(), tube, 100.0f * s * s + wobble);
    compute_strain(raw, topology, strain, deformed.data(), 0, {}, plain, scratch, nullptr, 0);
    compute_strain(smoothed, topology, strain, deformed.data(), 0, {}, smooth, scratch, &state, f ? 1.0f / fps : 0.0f);
    out.times.push_back(t);
    out.raw.push_back(raw[elbow]);
    out.smoothed.push_back(smoothed[elbow]);
  }
  return out;
}

namespace {

void put(std::vector<uint8_t>& rgba, uint32_t w, uint32_t h, int x, int y, const uint8_t c[3]) {
  if (x < 0 || y < 0 || uint32_t(x) >= w || uint32_t(y) >= h) return;
  uint8_t* p = &rgba[(size_t(y) * w + size_t(x)) * 4];
  p[0] = c[0], p[1] = c[1], p[2] = c[2], p[3] = 255;
}

// A line two pixels thick (steps of half a pixel).
void line(std::vector<uint8_t>& rgba, uint32_t w, uint32_t h, float x0, float y0, float x1, float y1, const uint8_t c[3]) {
  const int steps = int(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0)) * 2) + 1;
  for (int i = 0; i <= steps; ++i) {
    const float a = float(i) / float(steps), x = x0 + a * (x1 - x0), y = y0 + a * (y1 - y0);
    for (int dy = 0; dy < 2; ++dy) put(rgba, w, h, int(x), int(y) + dy, c);
  }
}

}  // namespace

void draw_series(std::vector<uint8_t>& rgba, uint32_t w, uint32_t h, const StrainSeries& s, const Font& font) {
  const uint8_t background[3] = {250, 250, 248}, axis[3] = {150, 150, 150}, blue[3] = {120, 170, 220}, red[3] = {200, 40, 40},
                ink[3] = {40, 40, 40};
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) put(rgba, w, h, int(x), int(y), background);
  if (s.times.size() < 2) return;
  const float left = 34, right = float(w) - 8, top = 30, bottom = float(h) - 22, lo = -0.2f, hi = 1.0f;
  auto X = [&](float t) { return left + (right - left) * t / s.times.back(); };
  auto Y = [&](float v) { return bottom - (bottom - top) * (std::clamp(v, lo, hi) - lo) / (hi - lo); };
  line(rgba, w, h, left, Y(0), right, Y(0), axis);
  line(rgba, w, h, left, top, left, bottom, axis);
  for (const auto* series : {&s.raw, &s.smoothed})
    for (size_t i = 1; i < s.times.size(); ++i)
      line(rgba, w, h, X(s.times[i - 1]), Y((*series)[i - 1]), X(s.times[i]), Y((*series)[i]), series == &s.raw ? blue : red);
  if (!font.loaded()) return;
  font.draw(rgba, w, h, 4, int(Y(0)) + 4, "0", 11, ink);
  font.draw(rgba, w, h, 4, int(Y(1)) + 4, "1", 11, ink);
  font.draw(rgba, w, h, int(left) + 4, 14, "inner elbow, jittery bend:", 12, ink);
  font.draw(rgba, w, h, int(left) + 4, 26, "raw", 12, blue);
  font.draw(rgba, w, h, int(left) + 34, 26, "temporal smoothing", 12, red);
  font.draw(rgba, w, h, int(right) - 30, int(bottom) + 16, "time", 11, ink);
}

}  // namespace wr::tools
