// |cross(b - a, c - a)| (twice the triangle's area) as the per-frame kernel computes it, shared by
// the preprocessing so that a rest pose gives s_f = (A - A') / A = 0 exactly, bit for bit.
#pragma once

#include <cfloat>
#include <cmath>

namespace wr::detail {

// Float math where it is exact enough: |cross|^2 a normal float. Otherwise (overflow, underflow,
// a collapsed triangle, or a non-finite input) the double formula rounded to float; returns false
// if an input is not finite.
inline bool twice_area_slow(const float* a, const float* b, const float* c, float& out) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(a[i]) || !std::isfinite(b[i]) || !std::isfinite(c[i])) return false;
  const double e1[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
  const double e2[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
  const double x = e1[1] * e2[2] - e1[2] * e2[1], y = e1[2] * e2[0] - e1[0] * e2[2],
               z = e1[0] * e2[1] - e1[1] * e2[0];
  out = float(std::sqrt(x * x + y * y + z * z));
  return true;
}

// The fast part; returns |cross|^2 in float, and `len` when it is in the normal range.
inline float twice_area_squared(const float* a, const float* b, const float* c) {
  const float e1x = b[0] - a[0], e1y = b[1] - a[1], e1z = b[2] - a[2];
  const float e2x = c[0] - a[0], e2y = c[1] - a[1], e2z = c[2] - a[2];
  const float cx = e1y * e2z - e1z * e2y, cy = e1z * e2x - e1x * e2z, cz = e1x * e2y - e1y * e2x;
  return cx * cx + cy * cy + cz * cz;
}

inline bool in_fast_range(float len2) { return len2 >= FLT_MIN && len2 <= FLT_MAX; }

// Both together: false if an input is not finite.
inline bool twice_area(const float* a, const float* b, const float* c, float& out) {
  const float len2 = twice_area_squared(a, b, c);
  if (in_fast_range(len2)) {
    out = std::sqrt(len2);
    return true;
  }
  return twice_area_slow(a, b, c, out);
}

}  // namespace wr::detail
