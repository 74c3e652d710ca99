// Per-frame dynamic wrinkle weights: SPEC.md section 3, laid out as described in topology.h
// (FrameLayout). The talk computes (AreaRest - AreaNow) / AreaRest in a geometry shader and averages
// with additive blending; here the corner weights are already divided by their group's total, and
// the average is a gather that stays inside each block.
#include "wrinkles/weights.h"

#include "area.h"

#include <algorithm>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstring>

namespace wr {

WeightScratch::WeightScratch(const Topology& topology, unsigned threads) {
  const FrameLayout& L = topology.layout();
  threads = std::max(1u, threads);
  // Two floats per group: the weighted sum and, on frames that need it, the sum of weights.
  slots_.assign(2 * L.slot_count, 0.0f);
  accumulators_.assign(threads, std::vector<float>(2 * L.max_block_groups, 0.0f));
  skipped_per_block_.assign(L.blocks.size(), 0);
  nonfinite_per_block_.assign(L.blocks.size(), 0);
}

namespace {

struct Frame {
  const FrameLayout* layout;
  const char* deformed;
  size_t stride;
  const WeightParams* params;
  size_t bias_stride;
  float* vertex_weights;
  float* face_weights;  // may be null
  float* slots;
  std::vector<float>* accumulators;
  size_t* skipped_per_block;
  unsigned char* nonfinite_per_block;
};

inline const float* position(const Frame& fr, uint32_t v) {
  return reinterpret_cast<const float*>(fr.deformed + size_t(v) * fr.stride);
}

inline float bias_of(const Frame& fr, uint32_t v) {
  if (!fr.params->bias) return 0.0f;
  return *reinterpret_cast<const float*>(reinterpret_cast<const char*>(fr.params->bias) +
                                         size_t(v) * fr.bias_stride);
}

// One block. kExact also accumulates the sum of the weights of the corners that contributed, so a
// frame with skipped faces divides by what is left (SPEC: such faces "contribute nothing").
template <bool kExact>
void run_block(const Frame& fr, size_t b, unsigned worker) {
  const FrameLayout& L = *fr.layout;
  const FrameLayout::Block& block = L.blocks[b];
  const size_t groups = block.local_group_end - block.local_group_begin;
  float* sum = fr.accumulators[worker].data();
  float* den = sum + groups;
  std::memset(sum, 0, (kExact ? 2 : 1) * groups * sizeof(float));

  const uint32_t* lv = L.local_vertex.data() + block.local_vertex_begin;
  const uint16_t* lg = L.local_vertex_group.data() + block.local_vertex_begin;
  size_t skipped = 0;
  bool nonfinite = false;
  for (size_t f = block.face_begin; f < block.face_end; ++f) {
    const uint16_t* corner = &L.corner_local[3 * f];
    const float* a = position(fr, lv[corner[0]]);
    const float* p1 = position(fr, lv[corner[1]]);
    const float* p2 = position(fr, lv[corner[2]]);
    const float len2 = detail::twice_area_squared(a, p1, p2);
    float len = std::sqrt(len2);
    const float rest = L.rest_twice_area[f];
    bool contributes = rest != 0.0f;
    // Any NaN or Inf among the nine coordinates makes len2 NaN or Inf, as does a float overflow;
    // those, underflows and collapsed triangles take the double path (area.h).
    if (!detail::in_fast_range(len2)) [[unlikely]] {
      if (!detail::twice_area_slow(a, p1, p2, len)) contributes = false, nonfinite = true;
    }
    // s = clamp((A - A') / A, -1, 1); the upper bound holds by itself since A' >= 0.
    float s = std::max((rest - len) / rest, -1.0f);
    if (!contributes) s = 0.0f, ++skipped;
    if (fr.face_weights) fr.face_weights[f] = s;
    const float* w = &L.corner_weight[3 * f];
    for (int c = 0; c < 3; ++c) {
      const uint16_t g = lg[corner[c]];
      sum[g] += w[c] * s;
      if constexpr (kExact) den[g] += contributes ? w[c] : 0.0f;
    }
  }
  fr.skipped_per_block[b] = skipped;
  fr.nonfinite_per_block[b] = nonfinite;

  // Finish owned groups right here; hand shared ones their partial sums.
  const uint32_t* slot = L.local_group_slot.data() + block.local_group_begin;
  const float gs = fr.params->gain_stretch, gc = fr.params->gain_compress;
  for (size_t i = 0; i < block.local_vertex_end - block.local_vertex_begin; ++i) {
    const uint16_t g = lg[i];
    if (slot[g] != FrameLayout::kOwned) continue;
    float value = sum[g];
    if constexpr (kExact) value = den[g] > 0.0f ? sum[g] / den[g] : 0.0f;
    fr.vertex_weights[lv[i]] = finish_weight(value, gs, gc, bias_of(fr, lv[i]));
  }
  for (size_t g = 0; g < groups; ++g) {
    if (slot[g] == FrameLayout::kOwned) continue;
    fr.slots[2 * slot[g]] = sum[g];
    if constexpr (kExact) fr.slots[2 * slot[g] + 1] = den[g];
  }
}

constexpr size_t kSharedChunk = 4096;

template <bool kExact>
void run_shared(const Frame& fr, size_t chunk) {
  const FrameLayout& L = *fr.layout;
  const size_t shared_count = L.shared_slot_offsets.size() - 1;
  const size_t end = std::min(shared_count, (chunk + 1) * kSharedChunk);
  const float gs = fr.params->gain_stretch, gc = fr.params->gain_compress;
  for (size_t k = chunk * kSharedChunk; k < end; ++k) {
    float sum = 0.0f, den = 0.0f;
    for (uint32_t s = L.shared_slot_offsets[k]; s < L.shared_slot_offsets[k + 1]; ++s) {
      sum += fr.slots[2 * s];
      if constexpr (kExact) den += fr.slots[2 * s + 1];
    }
    float value = sum;
    if constexpr (kExact) value = den > 0.0f ? sum / den : 0.0f;
    for (uint32_t i = L.shared_vertex_offsets[k]; i < L.shared_vertex_offsets[k + 1]; ++i) {
      const uint32_t v = L.shared_vertices[i];
      fr.vertex_weights[v] = finish_weight(value, gs, gc, bias_of(fr, v));
    }
  }
}

template <bool kExact>
void run_frame(const Frame& fr, ThreadPool* pool) {
  const FrameLayout& L = *fr.layout;
  auto blocks = [&fr](size_t b, unsigned worker) { run_block<kExact>(fr, b, worker); };
  auto shared = [&fr](size_t chunk, unsigned) { run_shared<kExact>(fr, chunk); };
  const size_t chunks = (L.shared_slot_offsets.size() - 1 + kSharedChunk - 1) / kSharedChunk;
  if (pool) {
    pool->run(L.blocks.size(), blocks);
    pool->run(chunks, shared);
  } else {
    for (size_t b = 0; b < L.blocks.size(); ++b) blocks(b, 0);
    for (size_t c = 0; c < chunks; ++c) shared(c, 0);
  }
}

}  // namespace

FrameStats compute_weights(std::span<float> vertex_weights, std::span<float> face_weights,
                           const Topology& topology, const float* deformed, size_t stride,
                           const WeightParams& params, WeightScratch& scratch, ThreadPool* pool) {
  const FrameLayout& L = topology.layout();
  assert(vertex_weights.size() == topology.vertex_count());
  assert(face_weights.empty() || face_weights.size() == topology.face_count());
  assert(scratch.accumulators_.size() >= (pool ? pool->size() : 1u));
  assert(scratch.skipped_per_block_.size() == L.blocks.size());
  Frame fr{&L,
           reinterpret_cast<const char*>(deformed),
           stride ? stride : 3 * sizeof(float),
           &params,
           params.bias_stride ? params.bias_stride : sizeof(float),
           vertex_weights.data(),
           face_weights.empty() ? nullptr : face_weights.data(),
           scratch.slots_.data(),
           scratch.accumulators_.data(),
           scratch.skipped_per_block_.data(),
           scratch.nonfinite_per_block_.data()};

  run_frame<false>(fr, pool);
  FrameStats stats;
  stats.degenerate_faces = topology.degenerate_face_count();
  bool nonfinite = false;
  for (size_t b = 0; b < L.blocks.size(); ++b) {
    stats.skipped_faces += scratch.skipped_per_block_[b];
    nonfinite |= scratch.nonfinite_per_block_[b] != 0;
  }
  if (nonfinite) [[unlikely]] {
    // Some faces dropped out this frame: redo it dividing by the weight that is left, and count the
    // non-finite positions (a rare frame, so a plain pass is fine).
    run_frame<true>(fr, pool);
    for (size_t v = 0; v < topology.vertex_count(); ++v) {
      const float* p = position(fr, uint32_t(v));
      stats.nonfinite_positions += !(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
    }
  }
  return stats;
}

}  // namespace wr
