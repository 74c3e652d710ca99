// Small helpers shared by the core tests.
#pragma once

#include <gtest/gtest.h>

#include <vector>

#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace wr::test {

inline Topology build(const std::vector<uint32_t>& indices, const std::vector<float>& rest,
                      TopologyOptions options = {}) {
  Topology t;
  const Status status = build_topology(t, indices, rest.data(), rest.size() / 3, 0, options);
  EXPECT_TRUE(status) << status.message;
  return t;
}

struct Result {
  std::vector<float> vertex, face;
  FrameStats stats;
};

inline Result weigh(const Topology& t, const std::vector<float>& deformed, const WeightParams& params = {},
                    unsigned threads = 1, size_t stride = 0) {
  Result r;
  r.vertex.assign(t.vertex_count(), -7.0f);  // sentinel: every entry must be written
  r.face.assign(t.face_count(), -7.0f);
  ThreadPool pool(threads);
  WeightScratch scratch(t, pool.size());
  r.stats = compute_weights(r.vertex, r.face, t, deformed.data(), stride, params, scratch, &pool);
  return r;
}

inline std::vector<float> scaled(const std::vector<float>& p, float s) {
  std::vector<float> out(p);
  for (float& x : out) x *= s;
  return out;
}

// A flat n x n quad grid in the XY plane, cut along the column x = cut into two UV islands: the
// vertices on that column are duplicated (same position, different vertex index), so the triangles
// left of the cut use one copy and those right of it the other.
struct SeamGrid {
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  std::vector<std::pair<uint32_t, uint32_t>> twins;  // (left copy, right copy)
};

inline SeamGrid make_seam_grid(uint32_t n, uint32_t cut) {
  SeamGrid g;
  std::vector<std::vector<uint32_t>> left(n + 1, std::vector<uint32_t>(n + 1)), right = left;
  for (uint32_t y = 0; y <= n; ++y)
    for (uint32_t x = 0; x <= n; ++x) {
      const uint32_t v = uint32_t(g.positions.size() / 3);
      g.positions.insert(g.positions.end(), {float(x), float(y), 0.0f});
      left[y][x] = right[y][x] = v;
      if (x == cut) {
        g.positions.insert(g.positions.end(), {float(x), float(y), 0.0f});
        right[y][x] = v + 1;
        g.twins.push_back({v, v + 1});
      }
    }
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      auto& id = x < cut ? left : right;
      const uint32_t a = id[y][x], b = id[y][x + 1], c = id[y + 1][x], d = id[y + 1][x + 1];
      g.indices.insert(g.indices.end(), {a, b, c, c, b, d});
    }
  return g;
}

}  // namespace wr::test
