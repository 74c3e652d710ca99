// The blur's Poisson disc (src/gl/blur_taps.cpp): the centre first, every tap in the unit disc, no two
// closer than a dart-throwing disc of 12 points allows, and the same taps every run.
#include "blur_taps.h"

#include <gtest/gtest.h>

#include <cmath>

namespace wr::gl::detail {
namespace {

TEST(BlurTaps, CentreFirstInsideTheDiscWellSpacedAndFixed) {
  float taps[26], again[26];
  poisson_taps(taps);
  poisson_taps(again);
  EXPECT_EQ(taps[0], 0.0f);
  EXPECT_EQ(taps[1], 0.0f);
  float closest = 1e9f;
  for (int i = 0; i < 13; ++i) {
    EXPECT_LE(taps[2 * i] * taps[2 * i] + taps[2 * i + 1] * taps[2 * i + 1], 1.0f) << i;
    EXPECT_EQ(taps[2 * i], again[2 * i]);
    EXPECT_EQ(taps[2 * i + 1], again[2 * i + 1]);
    for (int j = 0; j < i; ++j)
      closest = std::min(closest, std::hypot(taps[2 * i] - taps[2 * j], taps[2 * i + 1] - taps[2 * j + 1]));
  }
  // 13 discs of radius d/2 inside a disc of radius 1 + d/2 cover at most its area: 13 d^2 <= (2 + d)^2,
  // so d <= 0.8; best-candidate sampling gets well over half of that (white noise would not).
  EXPECT_GT(closest, 0.3f);
  EXPECT_LE(closest, 0.8f);
}

}  // namespace
}  // namespace wr::gl::detail
