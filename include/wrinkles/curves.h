// Keyframed weight channels (docs/definition.md, "Weight curves"): one channel per region,
// sampled at a time.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "wrinkles/names.h"
#include "wrinkles/status.h"

namespace wr {

enum class Interpolation : unsigned char {
  step,    // the value of the last key at or before t
  linear,  // straight lines between keys
  cubic,   // cubic Hermite between keys; tangents as given, or Catmull-Rom (finite differences of the
           // neighbouring keys, one-sided at the ends) where a key gives none
};
inline constexpr NamedValue<Interpolation> kInterpolationNames[] = {
    {Interpolation::step, "step"},
    {Interpolation::linear, "linear"},
    {Interpolation::cubic, "cubic"}};  // names.h
constexpr std::span<const NamedValue<Interpolation>> name_table(Interpolation) { return kInterpolationNames; }

struct Key {
  float time = 0.0f;
  float value = 0.0f;
  bool has_tangents = false;  // cubic only: use in_tangent / out_tangent (value per second)
  float in_tangent = 0.0f;
  float out_tangent = 0.0f;
};

struct Channel {
  std::vector<Key> keys;  // strictly increasing, finite times; finite values
  Interpolation interpolation = Interpolation::linear;
};

// Checks a channel loaded from a file: ok when valid, else Result::invalid_argument and what is
// wrong: "keys: none", "keys[i]: not finite", "keys[i]: key times must increase".
Status validate(const Channel& channel);

// The channel's value at time t (a valid channel). Before the first key: the first value; after the
// last: the last value. The result is clamped to [-1, 1] (a weight), so cubic overshoot cannot leave
// the weight's range.
float sample(const Channel& channel, float t);

// The cubic Hermite segment from value p0 (out-tangent m0) to p1 (in-tangent m1) at u in [0, 1] over a
// segment dt long: glTF's CUBICSPLINE formula (glTF 2.0, appendix C), shared by curves and animations.
inline float hermite(float p0, float m0, float p1, float m1, float u, float dt) {
  const float u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * dt * m0 + (-2 * u3 + 3 * u2) * p1 +
         (u3 - u2) * dt * m1;
}

}  // namespace wr
