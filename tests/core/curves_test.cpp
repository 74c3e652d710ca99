#include "wrinkles/curves.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace wr {
namespace {

Channel make(Interpolation interp, std::vector<std::pair<float, float>> keys) {
  Channel c;
  c.interpolation = interp;
  for (auto [t, v] : keys) c.keys.push_back({.time = t, .value = v});
  return c;
}

TEST(Curves, StepHoldsTheLastKey) {
  const Channel c = make(Interpolation::step, {{0, 0.0f}, {1, 0.5f}, {2, -0.5f}});
  EXPECT_EQ(sample(c, -1.0f), 0.0f);
  EXPECT_EQ(sample(c, 0.99f), 0.0f);
  EXPECT_EQ(sample(c, 1.0f), 0.5f);
  EXPECT_EQ(sample(c, 1.5f), 0.5f);
  EXPECT_EQ(sample(c, 2.0f), -0.5f);
  EXPECT_EQ(sample(c, 9.0f), -0.5f);
}

TEST(Curves, LinearInterpolates) {
  const Channel c = make(Interpolation::linear, {{0, 0.0f}, {2, 1.0f}, {3, -1.0f}});
  EXPECT_FLOAT_EQ(sample(c, 0.5f), 0.25f);
  EXPECT_FLOAT_EQ(sample(c, 2.5f), 0.0f);
  EXPECT_FLOAT_EQ(sample(c, 2.75f), -0.5f);
}

TEST(Curves, CubicPassesThroughKeysAndReproducesLines) {
  // Catmull-Rom tangents of points on a line are the line's slope: the Hermite cubic is that line.
  const Channel line = make(Interpolation::cubic, {{0, -0.6f}, {1, -0.2f}, {3, 0.6f}, {4, 1.0f}});
  for (float t = 0.0f; t <= 4.0f; t += 0.125f) EXPECT_NEAR(sample(line, t), -0.6f + 0.4f * t, 1e-6f) << t;
  const Channel wave = make(Interpolation::cubic, {{0, 0.0f}, {1, 0.8f}, {2, -0.3f}});
  EXPECT_FLOAT_EQ(sample(wave, 1.0f), 0.8f);
  // Mid-segment with tangents m0 = 0.8 (one-sided), m1 = (-0.3 - 0)/2 = -0.15, dt = 1, u = 0.5:
  // h00 = 0.5, h10 = 0.125, h01 = 0.5, h11 = -0.125 -> 0.1 + 0.4 + 0.01875 = 0.51875.
  EXPECT_NEAR(sample(wave, 0.5f), 0.5f * 0.0f + 0.125f * 0.8f + 0.5f * 0.8f - 0.125f * -0.15f, 1e-6f);
}

TEST(Curves, CubicUsesGivenTangents) {
  Channel c = make(Interpolation::cubic, {{0, 0.0f}, {1, 0.0f}});
  c.keys[0].has_tangents = c.keys[1].has_tangents = true;
  c.keys[0].out_tangent = 1.0f;
  c.keys[1].in_tangent = 1.0f;
  // h10(0.5) * 1 + h11(0.5) * 1 = 0.125 - 0.125 = 0
  EXPECT_NEAR(sample(c, 0.5f), 0.0f, 1e-7f);
  // u = 0.25: h10 = 0.140625, h11 = -0.046875 -> 0.09375
  EXPECT_NEAR(sample(c, 0.25f), 0.09375f, 1e-6f);
}

TEST(Curves, SamplesAreClampedToTheWeightRange) {
  Channel c = make(Interpolation::cubic, {{0, 0.0f}, {1, 1.0f}, {2, 0.0f}});
  c.keys[1].has_tangents = true;
  c.keys[1].in_tangent = 5.0f;  // overshoots before t = 1
  for (float t = 0.0f; t <= 2.0f; t += 0.05f) {
    EXPECT_LE(sample(c, t), 1.0f);
    EXPECT_GE(sample(c, t), -1.0f);
  }
  EXPECT_EQ(sample(make(Interpolation::linear, {{0, 3.0f}}), 0.0f), 1.0f);
}

TEST(Curves, ValidateNamesTheProblem) {
  EXPECT_TRUE(validate(make(Interpolation::linear, {{0, 0}, {1, 1}})).ok());
  EXPECT_EQ(validate(Channel{}).message, "keys: none");
  const Status repeated = validate(make(Interpolation::linear, {{0, 0}, {1, 0}, {1, 1}}));
  EXPECT_EQ(repeated.code, Result::invalid_argument);
  EXPECT_EQ(repeated.message, "keys[2]: key times must increase");
  EXPECT_EQ(validate(make(Interpolation::linear, {{0, std::numeric_limits<float>::quiet_NaN()}})).message,
            "keys[0]: not finite");
}

TEST(Curves, NaNTimeGivesTheFirstValue) {
  EXPECT_EQ(
      sample(make(Interpolation::linear, {{0, 0.25f}, {1, 1}}), std::numeric_limits<float>::quiet_NaN()),
      0.25f);
}

}  // namespace
}  // namespace wr
