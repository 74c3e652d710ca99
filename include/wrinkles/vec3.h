// A plain float3 for the per-texel math, mirroring GLSL's vec3 so the C++ and GLSL functions read
// alike (shaders/wrinkles.glsl).
#pragma once

#include <cmath>

namespace wr {

struct Vec3 {
  float x = 0.0f, y = 0.0f, z = 0.0f;
};

inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// v / |v|; a zero, denormal-tiny or non-finite vector gives +Z (the flat normal), never NaN.
inline Vec3 normalize_or_up(Vec3 v) {
  const float len2 = dot(v, v);
  const bool ok = (len2 > 1e-30f) & (len2 < 1e30f);  // false for NaN too
  // Written without branches so loops over texels vectorise; the same operations either way.
  const float inv = 1.0f / std::sqrt(ok ? len2 : 1.0f);
  return {ok ? v.x * inv : 0.0f, ok ? v.y * inv : 0.0f, ok ? v.z * inv : 1.0f};
}

}  // namespace wr
