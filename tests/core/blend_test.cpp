#include "wrinkles/blend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace wr {
namespace {

static_assert(int(Blend::whiteout) == WR_BLEND_WHITEOUT && int(Blend::rnm) == WR_BLEND_RNM &&
              int(Blend::udn) == WR_BLEND_UDN &&
              int(Blend::partial_derivative) == WR_BLEND_PARTIAL_DERIVATIVE &&
              int(Blend::linear) == WR_BLEND_LINEAR);

constexpr Blend kAll[] = {Blend::whiteout, Blend::rnm, Blend::udn, Blend::partial_derivative, Blend::linear};

// Random unit normals of the upper hemisphere, tilted up to ~70 degrees (tangent-space normals).
std::vector<Vec3> random_normals(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.95f, 0.95f);
  std::vector<Vec3> out;
  while (out.size() < n) {
    const float x = u(rng), y = u(rng);
    if (x * x + y * y > 0.9f) continue;
    out.push_back(normalize_or_up({x, y, std::sqrt(1.0f - x * x - y * y)}));
  }
  return out;
}

void expect_near(Vec3 a, Vec3 b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Blend, WhiteoutFlatWrinkleReturnsTheBaseAndFlatBaseReturnsTheWrinkle) {
  // normalize(n.xy + 0, n.z * 1) = n for a unit n, to float rounding.
  for (Vec3 n : random_normals(200, 1)) {
    expect_near(blend_whiteout(n, {0, 0, 1}), n, 2e-7f);
    expect_near(blend_whiteout({0, 0, 1}, n), n, 2e-7f);
  }
}

TEST(Blend, EveryBlendOfFlatWithFlatIsFlatAndResultsAreUnit) {
  for (Blend b : kAll) {
    const Vec3 up = blend(b, {0, 0, 1}, {0, 0, 1});
    EXPECT_FLOAT_EQ(up.z, 1.0f) << to_string(b);
    const auto bases = random_normals(100, 2), details = random_normals(100, 3);
    for (size_t i = 0; i < bases.size(); ++i)
      EXPECT_NEAR(dot(blend(b, bases[i], details[i]), blend(b, bases[i], details[i])), 1.0f, 1e-6f);
  }
}

// Height fields h1 = 0.3 sin(2x) cos(y), h2 = 0.2 cos(3x + y). A height field's normal is
// normalize(-dh/dx, -dh/dy, 1); the normal of h1 + h2 is normalize(-(g1 + g2), 1), which the
// partial-derivative blend must reproduce exactly (up to float rounding).
TEST(Blend, PartialDerivativeIsTheNormalOfTheSumOfHeightFields) {
  for (double x = -2.0; x <= 2.0; x += 0.37)
    for (double y = -2.0; y <= 2.0; y += 0.41) {
      const double g1x = 0.6 * std::cos(2 * x) * std::cos(y), g1y = -0.3 * std::sin(2 * x) * std::sin(y);
      const double g2x = -0.6 * std::sin(3 * x + y), g2y = -0.2 * std::sin(3 * x + y);
      auto normal = [](double gx, double gy) { return normalize_or_up({float(-gx), float(-gy), 1.0f}); };
      expect_near(blend_partial_derivative(normal(g1x, g1y), normal(g2x, g2y)), normal(g1x + g2x, g1y + g2y),
                  1e-6f);
    }
}

// Rodrigues rotation (double) of d by the shortest arc taking +Z to n.
Vec3 rotate_by_arc_from_z(Vec3 n, Vec3 d) {
  const double ax = -double(n.y), ay = double(n.x);  // (0,0,1) x n
  const double s = std::sqrt(ax * ax + ay * ay), c = n.z;
  if (s < 1e-12) return d;
  const double kx = ax / s, ky = ay / s;  // unit axis (kz = 0)
  const double kd = kx * d.x + ky * d.y;
  const double cx = ky * d.z, cy = -kx * d.z, cz = kx * d.y - ky * d.x;  // k x d
  return {float(d.x * c + cx * s + kx * kd * (1 - c)), float(d.y * c + cy * s + ky * kd * (1 - c)),
          float(d.z * c + cz * s)};
}

TEST(Blend, RnmRotatesTheDetailByTheShortestArcFromZToTheBase) {
  const auto bases = random_normals(300, 4), details = random_normals(300, 5);
  for (size_t i = 0; i < bases.size(); ++i)
    expect_near(blend_rnm(bases[i], details[i]), rotate_by_arc_from_z(bases[i], details[i]), 2e-6f);
}

TEST(Blend, UdnAndLinearFollowTheirFormulas) {
  const Vec3 n = normalize_or_up({0.3f, -0.2f, 0.9f}), w = normalize_or_up({-0.1f, 0.4f, 0.8f});
  expect_near(blend_udn(n, w), normalize_or_up({n.x + w.x, n.y + w.y, n.z}), 1e-7f);
  expect_near(blend_linear(n, w), normalize_or_up(n + w), 1e-7f);
}

TEST(Blend, DegenerateInputsNeverGiveNaN) {
  for (Blend b : kAll) {
    const Vec3 r1 = blend(b, {0, 0, -1}, {0, 0, 1});
    const Vec3 r2 = blend(b, {1, 0, 0}, {-1, 0, 0});
    for (float c : {r1.x, r1.y, r1.z, r2.x, r2.y, r2.z}) EXPECT_FALSE(std::isnan(c)) << to_string(b);
  }
}

}  // namespace
}  // namespace wr
