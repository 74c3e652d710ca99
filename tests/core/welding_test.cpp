#include "wrinkles/welding.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace wr {
namespace {

std::vector<uint32_t> weld(const std::vector<float>& p, float eps = 0.0f, size_t* count = nullptr) {
  std::vector<uint32_t> ids(p.size() / 3);
  const size_t n = weld_points(ids.data(), p.data(), ids.size(), 0, eps);
  if (count) *count = n;
  return ids;
}

TEST(Welding, ExactNumbersPointsInOrderOfFirstVertex) {
  size_t count = 0;
  const auto ids = weld({1, 2, 3, 4, 5, 6, 1, 2, 3, 7, 8, 9, 4, 5, 6}, 0.0f, &count);
  EXPECT_EQ(count, 3u);
  EXPECT_EQ(ids, (std::vector<uint32_t>{0, 1, 0, 2, 1}));
}

TEST(Welding, ExactTreatsNegativeZeroAsZero) {
  const auto ids = weld({0.0f, -0.0f, 1.0f, -0.0f, 0.0f, 1.0f});
  EXPECT_EQ(ids[0], ids[1]);
}

TEST(Welding, ExactNeverMatchesNaNNotEvenItsOwnBits) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  size_t count = 0;
  const auto ids = weld({nan, 0, 0, nan, 0, 0, 1, 1, 1, 1, 1, 1}, 0.0f, &count);
  EXPECT_NE(ids[0], ids[1]);
  EXPECT_EQ(ids[2], ids[3]);
  EXPECT_EQ(count, 3u);
}

TEST(Welding, ExactMatchesEqualInfinities) {
  const float inf = std::numeric_limits<float>::infinity();
  const auto ids = weld({inf, 0, 0, inf, 0, 0, -inf, 0, 0});
  EXPECT_EQ(ids[0], ids[1]);
  EXPECT_NE(ids[0], ids[2]);
}

TEST(Welding, ExactDistinguishesNeighbouringFloats) {
  const float a = 1.0f, b = std::nextafter(1.0f, 2.0f);
  const auto ids = weld({a, 0, 0, b, 0, 0});
  EXPECT_NE(ids[0], ids[1]);
}

TEST(Welding, StridedEqualsPacked) {
  // Interleaved position + uv (5 floats a vertex) gives the same ids as packed positions.
  const std::vector<float> packed = {0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0};
  std::vector<float> interleaved;
  for (size_t v = 0; v < 4; ++v)
    interleaved.insert(interleaved.end(),
                       {packed[3 * v], packed[3 * v + 1], packed[3 * v + 2], 0.5f, float(v)});
  std::vector<uint32_t> ids(4);
  weld_points(ids.data(), interleaved.data(), 4, 5 * sizeof(float));
  EXPECT_EQ(ids, weld(packed));
  weld_points(ids.data(), interleaved.data(), 4, 5 * sizeof(float), 0.01f);
  EXPECT_EQ(ids, weld(packed, 0.01f));
}

// Cells are 2 * eps wide with boundaries at multiples of 2 * eps = 0.5 here: 0.45 and 0.55 lie in
// different cells but only 0.1 apart, so they must weld.
TEST(Welding, ToleranceFindsPairsStraddlingACellBoundary) {
  const float eps = 0.25f;
  const auto ids = weld({0.45f, 0.49f, 0.5f, 0.55f, 0.51f, 0.5f}, eps);
  EXPECT_EQ(ids[0], ids[1]);
  // Straddling on every axis at once (the corner of eight cells).
  const auto corner = weld({0.49f, 0.49f, 0.49f, 0.51f, 0.51f, 0.51f}, 0.05f);
  EXPECT_EQ(corner[0], corner[1]);
  // Negative side of zero: cells at -0.5 and 0.
  const auto neg = weld({-0.01f, 0, 0, 0.01f, 0, 0}, 0.05f);
  EXPECT_EQ(neg[0], neg[1]);
}

TEST(Welding, ToleranceKeepsFartherPairsApart) {
  const auto ids = weld({0, 0, 0, 0.3f, 0, 0, 0.2f, 0.2f, 0.2f}, 0.25f);  // 0.3 and sqrt(0.12)=0.346
  EXPECT_NE(ids[0], ids[1]);
  EXPECT_NE(ids[0], ids[2]);
}

TEST(Welding, ToleranceIsTransitive) {
  // 0 - 0.2 - 0.4: each neighbour within 0.25, the ends 0.4 apart; one chain, one point.
  size_t count = 0;
  const auto ids = weld({0.4f, 0, 0, 0, 0, 0, 0.2f, 0, 0}, 0.25f, &count);
  EXPECT_EQ(count, 1u);
  EXPECT_EQ(ids, (std::vector<uint32_t>{0, 0, 0}));
}

TEST(Welding, ToleranceNeverWeldsNonFinite) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  size_t count = 0;
  weld({nan, 0, 0, nan, 0, 0, inf, 0, 0, inf, 0, 0}, 1.0f, &count);
  EXPECT_EQ(count, 4u);
}

TEST(Welding, ToleranceHandlesHugeCoordinates) {
  // Far beyond the grid's clamp (2^40 cells): still compared exactly, no overflow.
  const auto ids = weld({3e38f, 0, 0, 3e38f, 0, 0, -3e38f, 0, 0, 1, 1, 1}, 1e-6f);
  EXPECT_EQ(ids[0], ids[1]);
  EXPECT_NE(ids[0], ids[2]);
}

// Brute force: all pairs within eps, transitive closure, numbered by first vertex.
std::vector<uint32_t> brute_force(const std::vector<float>& p, float eps) {
  const size_t n = p.size() / 3;
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto root = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v];
    return v;
  };
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const double dx = double(p[3 * i]) - p[3 * j], dy = double(p[3 * i + 1]) - p[3 * j + 1],
                   dz = double(p[3 * i + 2]) - p[3 * j + 2];
      if (dx * dx + dy * dy + dz * dz <= double(eps) * eps) {
        const uint32_t a = root(uint32_t(i)), b = root(uint32_t(j));
        parent[std::max(a, b)] = std::min(a, b);
      }
    }
  std::vector<uint32_t> id(n, ~0u), out(n);
  uint32_t next = 0;
  for (size_t v = 0; v < n; ++v) {
    const uint32_t r = root(uint32_t(v));
    if (id[r] == ~0u) id[r] = next++;
    out[v] = id[r];
  }
  return out;
}

TEST(Welding, ToleranceMatchesBruteForceOnRandomClusters) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> centre(-2.0f, 2.0f), jitter(-0.02f, 0.02f);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<float> p;
    for (int c = 0; c < 60; ++c) {
      const float x = centre(rng), y = centre(rng), z = centre(rng);
      for (int k = 0; k < 4; ++k) p.insert(p.end(), {x + jitter(rng), y + jitter(rng), z + jitter(rng)});
    }
    EXPECT_EQ(weld(p, 0.03f), brute_force(p, 0.03f)) << "trial " << trial;
  }
}

}  // namespace
}  // namespace wr
