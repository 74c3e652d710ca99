// The demo's temporal-smoothing plot (tools/strain_plot.cpp): the smoothed series follows the raw one
// with far less frame-to-frame jitter, both taus 0 is the raw series, and the plot draws both.
#include "../../tools/strain_plot.h"

#include <gtest/gtest.h>

#include <cmath>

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
  for (size_t i = 0; i < rgba.size(); i += 4) red += rgba[i] == 200 && rgba[i + 1] == 40, blue += rgba[i] == 120 && rgba[i + 2] == 220;
  EXPECT_GT(red, 100u);
  EXPECT_GT(blue, 100u);
}

}  // namespace
}  // namespace wr::tools
