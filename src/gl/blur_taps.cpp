#include "blur_taps.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace wr::gl::detail {

void poisson_taps(float taps[26]) {
  uint32_t state = 0x9e3779b9u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 24);
  };
  taps[0] = taps[1] = 0;
  for (int i = 1; i < 13; ++i) {
    float best = -1, bx = 0, by = 0;
    for (int c = 0; c < 64; ++c) {
      const float r = std::sqrt(next()), a = 2 * std::numbers::pi_v<float> * next();
      const float x = r * std::cos(a), y = r * std::sin(a);
      float d = 1e9f;
      for (int j = 0; j < i; ++j)
        d = std::min(d,
                     (x - taps[2 * j]) * (x - taps[2 * j]) + (y - taps[2 * j + 1]) * (y - taps[2 * j + 1]));
      if (d > best) {
        best = d;
        bx = x;
        by = y;
      }
    }
    taps[2 * i] = bx;
    taps[2 * i + 1] = by;
  }
}

}  // namespace wr::gl::detail
