#include "strain_plot.h"

#include <algorithm>
#include <cstdio>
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
    compute_strain(smoothed, topology, strain, deformed.data(), 0, {}, smooth, scratch, &state,
                   f ? 1.0f / fps : 0.0f);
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
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
  p[3] = 255;
}

// A line two pixels thick (steps of half a pixel).
void line(std::vector<uint8_t>& rgba, uint32_t w, uint32_t h, float x0, float y0, float x1, float y1,
          const uint8_t c[3]) {
  const int steps = int(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0)) * 2) + 1;
  for (int i = 0; i <= steps; ++i) {
    const float a = float(i) / float(steps), x = x0 + a * (x1 - x0), y = y0 + a * (y1 - y0);
    for (int dy = 0; dy < 2; ++dy) put(rgba, w, h, int(x), int(y) + dy, c);
  }
}

}  // namespace

void draw_series(std::vector<uint8_t>& rgba, uint32_t w, uint32_t h, const StrainSeries& s,
                 const Font& font) {
  Plot plot;
  plot.title = "inner elbow, jittery bend:";
  plot.x_label = "time (s)";
  plot.y_label = "weight";
  plot.xs = s.times;
  plot.curves = {{s.raw, {120, 170, 220}, "raw"}, {s.smoothed, {200, 40, 40}, "temporal smoothing"}};
  plot.x_min = 0;
  plot.x_max = s.times.empty() ? 1 : s.times.back();
  plot.y_min = -0.2f;
  plot.y_max = 1.0f;
  for (float t = 0; t <= plot.x_max + 1e-6f; t += 0.5f) plot.x_ticks.push_back(t);
  plot.y_ticks = {0.0f, 0.5f, 1.0f};
  draw_plot(rgba, w, h, plot, font);
}

namespace {

std::string tick_text(float v) {
  char text[16];
  std::snprintf(text, sizeof text, "%g", double(v));
  return text;
}

}  // namespace

void draw_plot(std::vector<uint8_t>& rgba, uint32_t w, uint32_t h, const Plot& plot, const Font& font) {
  const uint8_t background[3] = {250, 250, 248}, axis[3] = {150, 150, 150}, grid[3] = {225, 225, 222},
                ink[3] = {40, 40, 40};
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) put(rgba, w, h, int(x), int(y), background);
  if (plot.xs.size() < 2) return;
  const float left = 40, right = float(w) - 10, top = 32, bottom = float(h) - 30;
  auto X = [&](float x) {
    return left +
           (right - left) * (std::clamp(x, plot.x_min, plot.x_max) - plot.x_min) / (plot.x_max - plot.x_min);
  };
  auto Y = [&](float v) {
    return bottom -
           (bottom - top) * (std::clamp(v, plot.y_min, plot.y_max) - plot.y_min) / (plot.y_max - plot.y_min);
  };
  for (float t : plot.y_ticks) line(rgba, w, h, left, Y(t), right, Y(t), t == 0.0f ? axis : grid);
  line(rgba, w, h, left, top, left, bottom, axis);
  line(rgba, w, h, left, bottom + 1, right, bottom + 1, axis);
  for (float t : plot.x_ticks) line(rgba, w, h, X(t), bottom - 2, X(t), bottom + 4, axis);
  for (const PlotCurve& c : plot.curves)
    for (size_t i = 1; i < plot.xs.size() && i < c.ys.size(); ++i)
      line(rgba, w, h, X(plot.xs[i - 1]), Y(c.ys[i - 1]), X(plot.xs[i]), Y(c.ys[i]), c.rgb);
  if (!font.loaded()) return;
  for (float t : plot.y_ticks) {
    const std::string text = tick_text(t);
    font.draw(rgba, w, h, int(left - 6 - font.width(text, 11)), int(Y(t)) + 4, text, 11, ink);
  }
  for (float t : plot.x_ticks) {
    const std::string text = tick_text(t);
    font.draw(rgba, w, h, int(X(t) - font.width(text, 11) / 2), int(bottom) + 16, text, 11, ink);
  }
  font.draw(rgba, w, h, int(right - font.width(plot.x_label, 11)), int(bottom) + 27, plot.x_label, 11, ink);
  font.draw(rgba, w, h, 4, int(top) - 6, plot.y_label, 11, ink);
  // Title and legend along the top, wrapping to a second line where the panel is narrow.
  float x = left + 4, y = 13;
  font.draw(rgba, w, h, int(x), int(y), plot.title, 12, ink);
  x += font.width(plot.title, 12) + 8;
  for (const PlotCurve& c : plot.curves) {
    const float width = font.width(c.name, 12);
    if (x + width > right) {
      x = left + 4;
      y += 12;
    }
    font.draw(rgba, w, h, int(x), int(y), c.name, 12, c.rgb);
    x += width + 10;
  }
}

Profile inner_elbow_profile(const std::vector<float>& rest, const std::vector<uint32_t>& indices,
                            const std::vector<float>& deformed, const std::vector<StrainOptions>& options,
                            float tolerance) {
  Profile out;
  const size_t n = rest.size() / 3;
  std::vector<std::pair<float, uint32_t>> line;  // (rest y, vertex)
  for (size_t v = 0; v < n; ++v)
    if (std::fabs(rest[3 * v]) <= tolerance && rest[3 * v + 2] < 0)
      line.push_back({rest[3 * v + 1], uint32_t(v)});
  std::sort(line.begin(), line.end());
  line.erase(
      std::unique(line.begin(), line.end(), [](const auto& a, const auto& b) { return a.first == b.first; }),
      line.end());
  if (line.empty()) return out;
  Topology topology;
  if (!build_topology(topology, indices, rest.data(), n, 0)) return out;
  for (const auto& [y, v] : line) out.xs.push_back(y);
  for (const StrainOptions& o : options) {
    StrainTopology strain;
    if (!build_strain(strain, topology, rest.data(), 0, nullptr, o.measure)) return {};
    StrainScratch scratch(topology, strain, 1);
    std::vector<float> w(n);
    compute_strain(w, topology, strain, deformed.data(), 0, {}, o, scratch, nullptr, 0);
    out.ys.emplace_back();
    for (const auto& [y, v] : line) out.ys.back().push_back(w[v]);
  }
  return out;
}

}  // namespace wr::tools
