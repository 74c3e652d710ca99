// Point ids by rest position (docs/definition.md). The exact weld is meshoptimizer's
// meshopt_generateVertexRemap run on canonical keys; the tolerance weld is a hash grid plus
// union-find, written here because meshoptimizer has no tolerance weld.
#include "wrinkles/welding.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace wr {
namespace {

const float* position_at(const float* positions, size_t stride, size_t v) {
  return reinterpret_cast<const float*>(reinterpret_cast<const char*>(positions) + v * stride);
}

// 16-byte key whose bytes are equal iff the positions count as equal: -0 is folded to +0, and a
// position with a NaN carries its own vertex number so that it matches nothing else.
struct ExactKey {
  float x, y, z;
  uint32_t tag;
};
static_assert(sizeof(ExactKey) == 16);

size_t weld_exact(uint32_t* point_ids, const float* positions, size_t vertex_count, size_t stride) {
  std::vector<ExactKey> keys(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) {
    const float* p = position_at(positions, stride, v);
    const bool has_nan = std::isnan(p[0]) || std::isnan(p[1]) || std::isnan(p[2]);
    // x + 0.0f turns -0 into +0 and leaves every other value (and infinities) unchanged.
    keys[v] = {p[0] + 0.0f, p[1] + 0.0f, p[2] + 0.0f, has_nan ? uint32_t(v + 1) : 0u};
  }
  // Without an index buffer, meshopt numbers unique keys in order of first occurrence.
  return meshopt_generateVertexRemap(point_ids, nullptr, vertex_count, keys.data(), vertex_count,
                                     sizeof(ExactKey));
}

struct Cell {
  int64_t x, y, z;
  bool operator==(const Cell&) const = default;
};
struct CellHash {
  size_t operator()(const Cell& c) const {
    uint64_t h = uint64_t(c.x) * 0x9E3779B97F4A7C15ull;
    h ^= uint64_t(c.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= uint64_t(c.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return size_t(h);
  }
};

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];  // path halving
    v = parent[v];
  }
  return v;
}

size_t weld_tolerance(uint32_t* point_ids, const float* positions, size_t vertex_count, size_t stride,
                      float epsilon) {
  // Cells twice as wide as epsilon: two positions within epsilon differ by at most half a cell per
  // axis even after the rounding of x / cell, so they are in the same or adjacent cells.
  const double cell = 2.0 * double(epsilon);
  const double limit = 1099511627776.0;  // 2^40 cells: far positions share the last cell (still
                                         // compared exactly, only slower)
  auto cell_of = [&](const float* p) {
    auto axis = [&](float x) { return int64_t(std::floor(std::clamp(double(x) / cell, -limit, limit))); };
    return Cell{axis(p[0]), axis(p[1]), axis(p[2])};
  };
  auto finite = [](const float* p) {
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  };

  std::unordered_map<Cell, std::vector<uint32_t>, CellHash> grid;
  grid.reserve(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) {
    const float* p = position_at(positions, stride, v);
    if (finite(p)) grid[cell_of(p)].push_back(uint32_t(v));
  }

  std::vector<uint32_t> parent(vertex_count);
  std::iota(parent.begin(), parent.end(), 0u);
  const double eps2 = double(epsilon) * double(epsilon);
  for (size_t v = 0; v < vertex_count; ++v) {
    const float* p = position_at(positions, stride, v);
    if (!finite(p)) continue;
    const Cell c = cell_of(p);
    for (int64_t dz = -1; dz <= 1; ++dz)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dx = -1; dx <= 1; ++dx) {
          auto it = grid.find(Cell{c.x + dx, c.y + dy, c.z + dz});
          if (it == grid.end()) continue;
          for (uint32_t u : it->second) {
            if (u <= v) continue;  // each pair once
            const float* q = position_at(positions, stride, u);
            const double ex = double(p[0]) - q[0], ey = double(p[1]) - q[1], ez = double(p[2]) - q[2];
            if (ex * ex + ey * ey + ez * ez <= eps2) {
              const uint32_t a = find_root(parent, uint32_t(v)), b = find_root(parent, u);
              if (a != b) parent[std::max(a, b)] = std::min(a, b);  // root = smallest vertex
            }
          }
        }
  }

  // Number the sets in order of their first vertex.
  std::vector<uint32_t> id_of_root(vertex_count, ~0u);
  size_t count = 0;
  for (size_t v = 0; v < vertex_count; ++v) {
    const uint32_t r = find_root(parent, uint32_t(v));
    if (id_of_root[r] == ~0u) id_of_root[r] = uint32_t(count++);
    point_ids[v] = id_of_root[r];
  }
  return count;
}

}  // namespace

size_t weld_points(uint32_t* point_ids, const float* positions, size_t vertex_count, size_t stride,
                   float epsilon) {
  assert(epsilon >= 0.0f && std::isfinite(epsilon));
  if (stride == 0) stride = 3 * sizeof(float);
  if (vertex_count == 0) return 0;
  if (epsilon > 0.0f) return weld_tolerance(point_ids, positions, vertex_count, stride, epsilon);
  return weld_exact(point_ids, positions, vertex_count, stride);
}

}  // namespace wr
