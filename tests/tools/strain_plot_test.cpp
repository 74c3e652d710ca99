// The demo's temporal-smoothing plot (tools/strain_plot.cpp): the smoothed series follows the raw one
// with far less frame-to-frame jitter, both taus 0 is the raw series, and the plot draws both.
#include "../../tools/strain_plot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "wrinkles/procedural.h"

namespace wr::tools {
namespace {

float total_variation(const std::vector<float>& v) {
  float sum = 0;
  for (size_t i = 1; i < v.size(); ++i) sum += std::fabs(v[i] - v[i - 1]);
  return sum;
}

TEST(StrainPlot, SmoothingRemovesTheJitterAndTheRawSeriesBends) {
  const StrainSeries s = jittery_elbow_series(0.08f, 0.25f);
  ASSERT_EQ(s.times.size(), 121u);  // 2 s at 60 fps, both ends
  ASSERT_EQ(s.raw.size(), s.times.size());
  // The bend compresses the inner elbow in the middle of the take, not at its ends.
  EXPECT_GT(s.raw[60], 0.3f);
  EXPECT_LT(std::fabs(s.raw[0]), 0.1f);
  // Jitter: the raw series goes up and down every frame; the smoothed one far less.
  EXPECT_LT(total_variation(s.smoothed), 0.5f * total_variation(s.raw));
  const StrainSeries off = jittery_elbow_series(0.0f, 0.0f);
  EXPECT_EQ(off.smoothed, off.raw);
}

TEST(StrainPlot, DrawsBothSeries) {
  const uint32_t w = 200, h = 120;
  std::vector<uint8_t> rgba(size_t(w) * h * 4);
  draw_series(rgba, w, h, jittery_elbow_series(0.08f, 0.25f), Font{});
  size_t red = 0, blue = 0;
  for (size_t i = 0; i < rgba.size(); i += 4) {
    red += rgba[i] == 200 && rgba[i + 1] == 40;
    blue += rgba[i] == 120 && rgba[i + 2] == 220;
  }
  EXPECT_GT(red, 100u);
  EXPECT_GT(blue, 100u);
}

// The beyond-the-talk sheet's profile: the generated sleeve bent 100 degrees, its inner elbow (-Z) by
// option. Expected on paper: every curve peaks at the elbow (half the length); for small strains the
// area measure is about twice the edge measure (1 - k^2 against 1 - k); smoothing iterations lower the
// peak; power 0.5 raises every |s| < 1 (sqrt(s) > s).
TEST(StrainPlot, InnerElbowProfileByOption) {
  const TubeMesh tube = make_tube({.rings = 33, .segments = 16});
  std::vector<float> deformed(tube.positions.size());
  bend_tube(deformed.data(), tube, 100.0f);
  const std::vector<StrainOptions> options = {
      {}, {.measure = Measure::edge}, {.iterations = 4}, {.power = 0.5f}};
  const Profile p = inner_elbow_profile(tube.positions, tube.indices, deformed, options);
  ASSERT_EQ(p.xs.size(), 33u);  // one vertex per ring on the -Z line
  ASSERT_EQ(p.ys.size(), options.size());
  for (size_t i = 1; i < p.xs.size(); ++i) EXPECT_LT(p.xs[i - 1], p.xs[i]);
  auto peak = [&](size_t k) {
    return size_t(std::max_element(p.ys[k].begin(), p.ys[k].end()) - p.ys[k].begin());
  };
  for (size_t k = 0; k < options.size(); ++k) EXPECT_NEAR(p.xs[peak(k)], 0.5f, 0.1f) << k;
  const float area = p.ys[0][peak(0)], edge = p.ys[1][peak(1)];
  EXPECT_GT(area, 1.3f * edge);
  EXPECT_LT(p.ys[2][peak(2)], area);
  EXPECT_GT(p.ys[3][peak(3)], area);
  EXPECT_NEAR(p.ys[3][peak(0)], std::sqrt(area), 1e-5f);
}

TEST(StrainPlot, PlotDrawsEveryCurveInItsColour) {
  const uint32_t w = 300, h = 150;
  std::vector<uint8_t> rgba(size_t(w) * h * 4);
  Plot plot;
  plot.xs = {0, 1, 2, 3};
  plot.curves = {{{0, 1, 0, 1}, {200, 40, 40}, "a"}, {{1, 0, 1, 0}, {40, 110, 200}, "b"}};
  plot.x_max = 3;
  plot.x_ticks = {0, 1, 2, 3};
  plot.y_ticks = {0, 1};
  draw_plot(rgba, w, h, plot, Font{});
  size_t a = 0, b = 0;
  for (size_t i = 0; i < rgba.size(); i += 4) {
    a += rgba[i] == 200 && rgba[i + 1] == 40;
    b += rgba[i] == 40 && rgba[i + 2] == 200;
  }
  EXPECT_GT(a, 200u);
  EXPECT_GT(b, 200u);
}

}  // namespace
}  // namespace wr::tools
