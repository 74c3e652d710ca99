// Per-frame dynamic wrinkle weights (docs/definition.md; Oat, "Real-Time Wrinkles", SIGGRAPH 2007).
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

#include "wrinkles/names.h"
#include "wrinkles/thread_pool.h"
#include "wrinkles/topology.h"

namespace wr {

// How much of the topology a frame reads (docs/definition.md, "Compact precision"):
//   exact:   the definition in float, as above (the default);
//   compact: the corner weights as 16-bit fractions q / 65535 and each face's 1 / A_f as a 16-bit code
//            with a power-of-two scale shared by 8 faces, and s_f = max(1 - A'_f (1 / A_f), -1): about
//            a third fewer bytes a triangle, within a documented bound of exact (measured on every test
//            file); bit-identical for any thread count, and the same bits on the GPU's compute path.
enum class Precision { exact, compact };
inline constexpr NamedValue<Precision> kPrecisionNames[] = {{Precision::exact, "exact"},
                                                            {Precision::compact, "compact"}};
constexpr std::span<const NamedValue<Precision>> name_table(Precision) { return kPrecisionNames; }

struct WeightParams {
  float gain_stretch = 1.0f;    // multiplies s_p where s_p < 0
  float gain_compress = 1.0f;   // multiplies s_p where s_p > 0
  const float* bias = nullptr;  // optional per-vertex rest-pose bias in [-1, 1] (nullptr = 0)
  size_t bias_stride = 0;       // bytes between bias values, 0 = packed floats; a multiple of 4
  Precision precision = Precision::exact;
};

struct FrameStats {
  size_t nonfinite_positions = 0;    // vertices whose deformed position has a NaN or Inf component
  size_t skipped_faces = 0;          // faces that contributed nothing this frame (degenerate at rest,
                                     // or touching a non-finite deformed position)
  size_t degenerate_faces = 0;       // faces with zero or non-finite rest area (a subset of skipped)
  size_t ill_conditioned_faces = 0;  // rest slivers (topology.h, ill_conditioned_face; a subset of
                                     // skipped, disjoint from degenerate)
};

class WeightScratch;
class WeightTasks;

namespace detail {
struct PerThread {                 // sized for the largest block
  std::vector<float> face;         // the block's face weights
  std::vector<float> contributes;  // 1 per face that contributes this frame, else 0
  std::vector<float> sum, den;     // per local group
  std::vector<float> finished;     // owned groups' final weights
};

// What one frame's tasks read and write (begin_weights fills it; see WeightTasks).
struct WeightFrame {
  const Topology* topology = nullptr;
  const FrameLayout* layout = nullptr;
  const char* deformed = nullptr;
  size_t stride = 0;
  const float* bias = nullptr;  // may be null
  size_t bias_stride = 0;
  float gain_stretch = 1.0f, gain_compress = 1.0f;
  float* vertex_weights = nullptr;
  float* face_weights = nullptr;  // may be null
  float* slots = nullptr;
  PerThread* per_thread = nullptr;
  unsigned workers = 0;  // per_thread entries
  size_t* skipped_per_block = nullptr;
  unsigned char* nonfinite_per_block = nullptr;
  bool simd = false;
  bool simd_bias = false;  // the same for the bias
  bool compact = false;    // Precision::compact
};
}  // namespace detail

// Per-thread and shared-group scratch, sized once for a topology and a thread count, so the per-frame
// call never allocates.
class WeightScratch {
 public:
  WeightScratch() = default;
  WeightScratch(const Topology& topology, unsigned threads);

  using PerThread = detail::PerThread;
  // threads this scratch was sized for: the distinct `worker` values a frame's tasks may use
  unsigned threads() const { return unsigned(per_thread_.size()); }
  // whether this scratch is large enough for `topology`'s frames (the one it was built for, or one
  // of the same block structure): what begin_weights checks
  bool fits(const Topology& topology) const;

 private:
  friend class WeightTasks;
  friend WeightTasks begin_weights(std::span<float>, std::span<float>, const Topology&, const float*, size_t,
                                   const WeightParams&, WeightScratch&);
  friend FrameStats compute_weights(std::span<float>, std::span<float>, const Topology&, const float*, size_t,
                                    const WeightParams&, WeightScratch&, ThreadPool*);
  std::vector<float> slots_;  // partial sums of shared groups (sum, sum of weights)
  std::vector<PerThread> per_thread_;
  std::vector<size_t> skipped_per_block_;
  std::vector<unsigned char> nonfinite_per_block_;
};

// One frame as tasks for the caller's own job system (the engine's threads; compute_weights below
// runs the same tasks on a ThreadPool or on the calling thread):
//
//   WeightTasks tasks = begin_weights(vertex_weights, face_weights, topology, deformed, 0, params, scratch);
//   parallel for i < tasks.block_count():  tasks.run_block(i, worker)   // stage 1, any threads
//   -- wait until every block task has returned --
//   parallel for i < tasks.shared_count(): tasks.run_shared(i)          // stage 2, any threads
//   -- wait until every shared task has returned --
//   FrameStats stats = tasks.finish();                                  // one thread
//
// `worker` picks the per-thread scratch: it must be < scratch.threads() and no two block tasks that
// run at the same time may share it (a job system's worker index does; so does a task's own index
// when scratch.threads() >= block_count()). Shared tasks need no scratch of their own. The arguments
// of begin_weights must stay alive and untouched until finish() returns. finish() also handles the
// rare frame with non-finite positions (redone on its thread, dividing by the weight that is left).
// The result is bit-identical to compute_weights' for any order of tasks and any worker numbering.
// Nothing here allocates or holds a lock. Different topologies and scratches may be used by
// different threads at once; one scratch serves one frame at a time.
class WeightTasks {
 public:
  size_t block_count() const;                          // stage 1: one task per block of faces
  void run_block(size_t task, unsigned worker) const;  // task < block_count()
  size_t shared_count() const;                         // stage 2: groups straddling blocks, in chunks
  void run_shared(size_t task) const;                  // task < shared_count()
  FrameStats finish() const;                           // after both stages; the frame's stats

 private:
  friend WeightTasks begin_weights(std::span<float>, std::span<float>, const Topology&, const float*, size_t,
                                   const WeightParams&, WeightScratch&);
  detail::WeightFrame frame_;
};

// Prepares one frame's tasks; the arguments are those of compute_weights (no pool).
WeightTasks begin_weights(std::span<float> vertex_weights, std::span<float> face_weights,
                          const Topology& topology, const float* deformed, size_t stride,
                          const WeightParams& params, WeightScratch& scratch);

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
                           const WeightParams& params, WeightScratch& scratch, ThreadPool* pool = nullptr);

// The response and bias for one value (shared with the reference and the GPU
// read-back so every path finishes a weight the same way).
inline float finish_weight(float point_weight, float gain_stretch, float gain_compress, float bias) {
  const float gain = point_weight < 0.0f ? gain_stretch : gain_compress;
  const float x = gain * point_weight + bias;
  // Branch-free clamp that is NaN-safe: -1 < NaN is false, so a NaN lands on -1, never in the output.
  const float lower = -1.0f < x ? x : -1.0f;
  return lower < 1.0f ? lower : 1.0f;
}

}  // namespace wr
