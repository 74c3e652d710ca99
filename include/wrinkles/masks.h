// Animated wrinkles per texel: region masks, per-region weights, influences and
// the wrinkle normal. Regions are packed four to an RGBA mask texture: region r is texture r / 4,
// channel r % 4.
#pragma once

#include <algorithm>
#include <cstddef>

#include "wrinkles/vec3.h"
#include "wrinkles/wrinkles_shared.h"

namespace wr {

// The talk's two-map rig: map 0 is the stretch pose, map 1 the compress pose.
constexpr size_t kStretchMap = WR_MAP_STRETCH;
constexpr size_t kCompressMap = WR_MAP_COMPRESS;

// The talk's signed slider s in [-1, 1] (s > 0 compress, s < 0 stretch) as the general form's
// unsigned per-map weights: a[kStretchMap] = max(-s, 0), a[kCompressMap] = max(s, 0).
inline void signed_weight_to_map_weights(float s, float a[2]) {
  a[kStretchMap] = std::max(-s, 0.0f);
  a[kCompressMap] = std::max(s, 0.0f);
}

// Influence of each of K maps at one texel: i_k = saturate(sum over regions r of m_r * a_{r,k}), the
// talk's dot(maskVector, weightVector). masks: R values; map_weights: R x K, row-major (region r's
// K weights at map_weights[r * K]). out: K values.
inline void influences(float* out, const float* masks, const float* map_weights, size_t regions,
                       size_t maps) {
  for (size_t k = 0; k < maps; ++k) {
    float sum = 0.0f;
    for (size_t r = 0; r < regions; ++r) sum += masks[r] * map_weights[r * maps + k];
    out[k] = std::clamp(sum, 0.0f, 1.0f);
  }
}

// w = normalize((0,0,1) + sum_k i_k * (W_k - (0,0,1))): order-independent, and all-zero influences give
// the flat normal. maps: K unit wrinkle normals.
inline Vec3 wrinkle_normal(const float* influence, const Vec3* maps, size_t count) {
  Vec3 w{0.0f, 0.0f, 1.0f};
  for (size_t k = 0; k < count; ++k) w = w + Vec3{maps[k].x, maps[k].y, maps[k].z - 1.0f} * influence[k];
  return normalize_or_up(w);
}

}  // namespace wr
