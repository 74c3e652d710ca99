// Node transforms (src/io/transform.cpp), with expected matrices written out by hand.
#include "wrinkles/io/transform.h"

#include <gtest/gtest.h>

#include <cmath>

namespace wr::io {
namespace {

TEST(Transform, IdentityAndProductOnPaper) {
  const Mat4 id = identity4();
  for (int k = 0; k < 16; ++k) EXPECT_EQ(id[size_t(k)], k % 5 == 0 ? 1.0f : 0.0f);
  // Column-major: a translation by (1, 2, 3) has it in elements 12..14.
  const Mat4 t = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 2, 3, 1};
  const Mat4 s = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1};
  // T * S scales, then translates: diagonal 2, translation (1, 2, 3). S * T scales the translation.
  const Mat4 ts = multiply(t, s), st = multiply(s, t);
  const Mat4 ts_expected = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1};
  const Mat4 st_expected = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 2, 4, 6, 1};
  EXPECT_EQ(ts, ts_expected);
  EXPECT_EQ(st, st_expected);
  EXPECT_EQ(multiply(id, t), t);
}

TEST(Transform, TrsIsTranslationTimesRotationTimesScale) {
  // 90 degrees about +Z: q = (0, 0, sin 45, cos 45). R takes +X to +Y and +Y to -X.
  const float h = std::sqrt(0.5f);
  const float t[3] = {5, 6, 7}, q[4] = {0, 0, h, h}, s[3] = {2, 3, 4};
  const Mat4 m = compose_trs(t, q, s);
  // Column 0 = R * (sx, 0, 0) = (0, 2, 0); column 1 = R * (0, sy, 0) = (-3, 0, 0); column 2 = (0, 0, 4).
  const float expected[16] = {0, 2, 0, 0, -3, 0, 0, 0, 0, 0, 4, 0, 5, 6, 7, 1};
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(m[size_t(k)], expected[k], 1e-6f) << k;
  // The identity rotation gives exact zeros and ones.
  const float none[4] = {0, 0, 0, 1}, one[3] = {1, 1, 1}, zero[3] = {0, 0, 0};
  EXPECT_EQ(compose_trs(zero, none, one), identity4());
}

}  // namespace
}  // namespace wr::io
