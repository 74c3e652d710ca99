// Keyframe channels: step, linear and cubic Hermite (Catmull-Rom tangents by default).
#include "wrinkles/curves.h"

#include <algorithm>
#include <cmath>

namespace wr {

Status validate(const Channel& channel) {
  if (channel.keys.empty()) return Status::failure(Result::invalid_argument, "keys: none");
  for (size_t i = 0; i < channel.keys.size(); ++i) {
    const Key& k = channel.keys[i];
    const std::string where = "keys[" + std::to_string(i) + "]: ";
    if (!std::isfinite(k.time) || !std::isfinite(k.value) || !std::isfinite(k.in_tangent) ||
        !std::isfinite(k.out_tangent))
      return Status::failure(Result::invalid_argument, where + "not finite");
    if (i > 0 && !(k.time > channel.keys[i - 1].time))
      return Status::failure(Result::invalid_argument, where + "key times must increase");
  }
  return {};
}

namespace {

// Catmull-Rom (finite-difference) tangent at key i, in value per second.
float default_tangent(const std::vector<Key>& keys, size_t i) {
  const size_t n = keys.size();
  if (n < 2) return 0.0f;
  const size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? i : i + 1;
  return (keys[b].value - keys[a].value) / (keys[b].time - keys[a].time);
}

}  // namespace

float sample(const Channel& channel, float t) {
  const std::vector<Key>& keys = channel.keys;
  if (keys.empty()) return 0.0f;
  float value;
  if (!(t > keys.front().time)) {
    value = keys.front().value;  // also catches a NaN time
  } else if (t >= keys.back().time) {
    value = keys.back().value;
  } else {
    // The segment [i, i + 1] with keys[i].time <= t < keys[i + 1].time.
    const size_t i = size_t(std::upper_bound(keys.begin(), keys.end(), t,
                                             [](float x, const Key& k) { return x < k.time; }) -
                            keys.begin()) -
                     1;
    const Key &k0 = keys[i], &k1 = keys[i + 1];
    const float dt = k1.time - k0.time, u = (t - k0.time) / dt;
    switch (channel.interpolation) {
      case Interpolation::step:
        value = k0.value;
        break;
      case Interpolation::linear:
        value = k0.value + (k1.value - k0.value) * u;
        break;
      case Interpolation::cubic: {
        const float m0 = k0.has_tangents ? k0.out_tangent : default_tangent(keys, i);
        const float m1 = k1.has_tangents ? k1.in_tangent : default_tangent(keys, i + 1);
        value = hermite(k0.value, m0, k1.value, m1, u, dt);
        break;
      }
      default:
        value = k0.value;
    }
  }
  return std::clamp(value, -1.0f, 1.0f);
}

}  // namespace wr
