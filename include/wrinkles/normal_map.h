// Tangent-space normal map texels: stored as c = n * 0.5 + 0.5 per channel,
// c = code / max (max = 255 or 65535). Decoding is n = normalize(2c - 1); two-channel maps carry x and
// y only, and z = sqrt(max(0, 1 - x^2 - y^2)). The default green convention is OpenGL / glTF (+Y up);
// DirectX-style maps store -Y.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "wrinkles/names.h"
#include "wrinkles/vec3.h"

namespace wr {

enum class Green : uint8_t {
  opengl,   // +Y (glTF, Blender, Maya): the default
  directx,  // -Y (3ds Max, Unreal, Substance "DirectX" export)
};
inline constexpr NamedValue<Green> kGreenNames[] = {{Green::opengl, "opengl"},
                                                    {Green::directx, "directx"}};  // names.h
constexpr std::span<const NamedValue<Green>> name_table(Green) { return kGreenNames; }

// c: channel values in [0, 1] (code / max, possibly filtered).
inline Vec3 decode_normal(float r, float g, float b, Green green = Green::opengl) {
  Vec3 n = normalize_or_up({2.0f * r - 1.0f, 2.0f * g - 1.0f, 2.0f * b - 1.0f});
  if (green == Green::directx) n.y = -n.y;
  return n;
}

inline Vec3 decode_normal_xy(float r, float g, Green green = Green::opengl) {
  const float x = 2.0f * r - 1.0f, y = 2.0f * g - 1.0f;
  const float zz = 1.0f - x * x - y * y;
  const float z = std::sqrt(zz > 0.0f ? zz : 0.0f);  // max(0, .): a NaN gives 0 too
  Vec3 n = normalize_or_up({x, y, z});
  if (green == Green::directx) n.y = -n.y;
  return n;
}

// round((n * 0.5 + 0.5) * max), clamped to [0, max]; n is flipped to the map's green convention first.
inline uint32_t encode_channel(float n, uint32_t max) {
  const float c = (n * 0.5f + 0.5f) * float(max) + 0.5f;          // + 0.5 then truncation = round half up
  const float clamped = std::max(0.0f, std::min(c, float(max)));  // a NaN gives 0
  return uint32_t(int32_t(clamped));
}
inline void encode_normal(Vec3 n, uint32_t max, uint32_t out[3], Green green = Green::opengl) {
  out[0] = encode_channel(n.x, max);
  out[1] = encode_channel(green == Green::directx ? -n.y : n.y, max);
  out[2] = encode_channel(n.z, max);
}

}  // namespace wr
