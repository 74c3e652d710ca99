// Per-frame dynamic wrinkle weights (SPEC.md section 3; Oat, "Real-Time Wrinkles", SIGGRAPH 2007).
//
//   face weight   s_f = clamp((A_f - A'_f) / A_f, -1, 1)      s > 0: compress, s < 0: stretch
//   point weight  s_p = sum theta_{f,c} s_f / sum theta_{f,c}  over the corners of the group
//   response      s'  = gain_stretch * s_p if s_p < 0, gain_compress * s_p otherwise
//   vertex weight s_v = clamp(s' + bias_v, -1, 1)
//
// Degenerate input (each has a test):
//   - a face whose rest area is zero or non-finite, or that is an ill-conditioned sliver at rest
//     (topology.h), contributes nothing; its face weight is 0;
//   - a face with a non-finite deformed position contributes nothing this frame; its face weight is 0,
//     and the non-finite vertices are counted in FrameStats;
//   - a group with no contributing corner has s_p = 0, so its vertices get the bias alone;
//   - finite positions so large that float edge products overflow are redone in double precision.
// The output never holds NaN (a NaN bias clamps to -1).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "wrinkles/thread_pool.h"
#include "wrinkles/topology.h"

namespace wr {

struct WeightParams {
  float gain_stretch = 1.0f;    // multiplies s_p where s_p < 0
  float gain_compress = 1.0f;   // multiplies s_p where s_p > 0
  const float* bias = nullptr;  // optional per-vertex rest-pose bias in [-1, 1] (nullptr = 0)
  size_t bias_stride = 0;       // bytes between bias values, 0 = packed floats; a multiple of 4
};

struct FrameStats {
  size_t nonfinite_positions = 0;  // vertices whose deformed position has a NaN or Inf component
  size_t skipped_faces = 0;        // faces that contributed nothing this frame (degenerate at rest,
                                   // or touching a non-finite deformed position)
  size_t degenerate_faces = 0;     // faces with zero or non-finite rest area (a subset of skipped)
  size_t ill_conditioned_faces = 0;  // rest slivers (topology.h, ill_conditioned_face; a subset of
                                     // skipped, disjoint from degenerate)
};

// Per-thread and shared-group scratch, sized once for a topology and a thread count, so the per-frame
// call never allocates.
class WeightScratch {
 public:
  WeightScratch() = default;
  WeightScratch(const Topology& topology, unsigned threads);

  struct PerThread {                // sized for the largest block
    std::vector<float> x, y, z;     // the block's local vertex positions
    std::vector<float> face;        // the block's face weights
    std::vector<float> contributes; // 1 per face that contributes this frame, else 0
    std::vector<float> sum, den;    // per local group
    std::vector<float> finished;    // owned groups' final weights
  };

 private:
  friend FrameStats compute_weights(std::span<float>, std::span<float>, const Topology&,
                                    const float*, size_t, const WeightParams&, WeightScratch&,
                                    ThreadPool*);
  std::vector<float> slots_;  // partial sums of shared groups (sum, sum of weights)
  std::vector<PerThread> per_thread_;
  std::vector<size_t> skipped_per_block_;
  std::vector<unsigned char> nonfinite_per_block_;
};

// Computes the weights of one frame.
//   vertex_weights: topology.vertex_count() floats, s_v in the input's vertex order.
//   face_weights:   empty, or topology.face_count() floats: s_f (the faceted weight, no gain or bias).
//   deformed:       vertex_count float3 deformed positions (after morphs and skinning), `stride`
//                   bytes apart (0 = packed; else a multiple of 4, as floats must be aligned).
//   scratch:        built for this topology with at least pool->size() threads (1 without a pool).
//   pool:           nullptr = run on the calling thread.
// The result is bit-identical for any thread count. Does not allocate.
FrameStats compute_weights(std::span<float> vertex_weights, std::span<float> face_weights,
                           const Topology& topology, const float* deformed, size_t stride,
                           const WeightParams& params, WeightScratch& scratch,
                           ThreadPool* pool = nullptr);

// The response and bias of SPEC.md section 3 for one value (shared with the reference and the GPU
// read-back so every path finishes a weight the same way).
inline float finish_weight(float point_weight, float gain_stretch, float gain_compress,
                           float bias) {
  const float gain = point_weight < 0.0f ? gain_stretch : gain_compress;
  const float x = gain * point_weight + bias;
  // Branch-free clamp that is NaN-safe: -1 < NaN is false, so a NaN lands on -1, never in the output.
  const float lower = -1.0f < x ? x : -1.0f;
  return lower < 1.0f ? lower : 1.0f;
}

}  // namespace wr
