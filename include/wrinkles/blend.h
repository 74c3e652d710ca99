// Combining a base normal with a wrinkle (detail) normal, both unit tangent-space vectors
// (docs/definition.md, "Blends"). Formulas from Barre-Brisebois and Hill, "Blending in Detail" (2012); the default is the
// talk's own, which that article named "Whiteout". Each function has the same signature, and the same
// name and math in GLSL (shaders/wrinkles.glsl: wr_blend_whiteout, ...). Results are unit vectors
// (never NaN: a degenerate sum gives +Z).
#pragma once

#include <cstdint>

#include "wrinkles/names.h"
#include "wrinkles/wrinkles_shared.h"  // shared with GLSL
#include "wrinkles/vec3.h"

namespace wr {

enum class Blend : uint8_t {
  whiteout = WR_BLEND_WHITEOUT,                      // default
  rnm = WR_BLEND_RNM,                                // reoriented normal mapping
  udn = WR_BLEND_UDN,                                // UDN
  partial_derivative = WR_BLEND_PARTIAL_DERIVATIVE,  // partial-derivative sum
  linear = WR_BLEND_LINEAR,                          // normalize(base + wrinkle)
};
// Every value, in order, and its name: the one table the command line, the rig file and the viewer
// read (names.h).
inline constexpr NamedValue<Blend> kBlendNames[] = {{Blend::whiteout, "whiteout"},
                                                    {Blend::rnm, "rnm"},
                                                    {Blend::udn, "udn"},
                                                    {Blend::partial_derivative, "partial-derivative"},
                                                    {Blend::linear, "linear"}};
constexpr std::span<const NamedValue<Blend>> name_table(Blend) { return kBlendNames; }

// The talk: normalize(float3(w.xy + n.xy, w.z * n.z)). Keeps the base's bumps on the wrinkle's slopes;
// a flat wrinkle returns the base and a flat base returns the wrinkle.
inline Vec3 blend_whiteout(Vec3 base, Vec3 wrinkle) {
  return normalize_or_up({base.x + wrinkle.x, base.y + wrinkle.y, base.z * wrinkle.z});
}

// Reoriented normal mapping: the wrinkle normal rotated by the shortest arc that takes +Z to the base
// normal; exact for "detail on a curved surface". A base pointing straight down (z = -1, never a valid
// tangent-space normal) has no such arc and returns the wrinkle.
inline Vec3 blend_rnm(Vec3 base, Vec3 wrinkle) {
  const Vec3 t{base.x, base.y, base.z + 1.0f};
  const Vec3 u{-wrinkle.x, -wrinkle.y, wrinkle.z};
  const bool ok = t.z > 1e-6f;
  const float k = dot(t, u) / (ok ? t.z : 1.0f);
  const Vec3 r = normalize_or_up({t.x * k - u.x, t.y * k - u.y, t.z * k - u.z});
  const Vec3 fallback = normalize_or_up(wrinkle);
  return {ok ? r.x : fallback.x, ok ? r.y : fallback.y, ok ? r.z : fallback.z};
}

// UDN: the slopes add, the base's z is kept (cheap; flattens).
inline Vec3 blend_udn(Vec3 base, Vec3 wrinkle) {
  return normalize_or_up({base.x + wrinkle.x, base.y + wrinkle.y, base.z});
}

// Partial derivatives: the normal of the sum of the two height fields, exact for that model
// (n.xy / n.z = -gradient of the height).
inline Vec3 blend_partial_derivative(Vec3 base, Vec3 wrinkle) {
  return normalize_or_up(
      {base.x * wrinkle.z + wrinkle.x * base.z, base.y * wrinkle.z + wrinkle.y * base.z, base.z * wrinkle.z});
}

// normalize(base + wrinkle): the average the talk warns against (details fade); for comparison.
inline Vec3 blend_linear(Vec3 base, Vec3 wrinkle) { return normalize_or_up(base + wrinkle); }

inline Vec3 blend(Blend mode, Vec3 base, Vec3 wrinkle) {
  switch (mode) {
    case Blend::rnm:
      return blend_rnm(base, wrinkle);
    case Blend::udn:
      return blend_udn(base, wrinkle);
    case Blend::partial_derivative:
      return blend_partial_derivative(base, wrinkle);
    case Blend::linear:
      return blend_linear(base, wrinkle);
    case Blend::whiteout:
      break;
  }
  return blend_whiteout(base, wrinkle);
}

}  // namespace wr
