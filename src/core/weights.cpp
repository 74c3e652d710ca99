// Per-frame dynamic wrinkle weights: docs/definition.md, laid out as FrameLayout (src/core/frame_layout.h)
// describes. The talk computes (AreaRest - AreaNow) / AreaRest in a geometry shader and averages
// with additive blending; here the corner weights are already divided by their group's total, and
// the average is a gather over an ELL table that stays inside each block.
#include "wrinkles/weights.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

#include "contract.h"
#include "frame_layout.h"
#include "kernels.h"

namespace wr {

using Frame = detail::WeightFrame;

namespace {

size_t round_up(size_t n, size_t m) { return (n + m - 1) / m * m; }

}  // namespace

WeightScratch::WeightScratch(const Topology& topology, unsigned threads) {
  const FrameLayout& L = topology.layout();
  threads = std::max(1u, threads);
  // Two floats per shared slot: the weighted sum and, on frames that need it, the sum of weights.
  slots_.assign(2 * L.slot_count, 0.0f);
  per_thread_.resize(threads);
  for (PerThread& t : per_thread_) {
    t.face.assign(L.max_block_faces + FrameLayout::kWindow, 0.0f);  // a window may reach past the last face
    t.contributes.assign(L.max_block_faces, 0.0f);
    t.sum.assign(round_up(L.max_block_groups, FrameLayout::kLanes), 0.0f);
    t.den.assign(round_up(L.max_block_groups, FrameLayout::kLanes), 0.0f);
    t.finished.assign(L.max_block_groups, 0.0f);
  }
  skipped_per_block_.assign(L.blocks.size(), 0);
  nonfinite_per_block_.assign(L.blocks.size(), 0);
}

bool WeightScratch::fits(const Topology& topology) const {
  const FrameLayout& L = topology.layout();
  if (per_thread_.empty() || skipped_per_block_.size() != L.blocks.size() || slots_.size() < 2 * L.slot_count)
    return false;
  const PerThread& t = per_thread_.front();  // every thread's scratch has the same sizes
  return t.face.size() >= L.max_block_faces + FrameLayout::kWindow &&
         t.contributes.size() >= L.max_block_faces &&
         t.sum.size() >= round_up(L.max_block_groups, FrameLayout::kLanes) &&
         t.den.size() >= round_up(L.max_block_groups, FrameLayout::kLanes) &&
         t.finished.size() >= L.max_block_groups;
}

namespace {

inline const float* position(const Frame& fr, uint32_t v) {
  return reinterpret_cast<const float*>(fr.deformed + size_t(v) * fr.stride);
}

inline float bias_of(const Frame& fr, uint32_t v) {
  return fr.bias ? *reinterpret_cast<const float*>(reinterpret_cast<const char*>(fr.bias) +
                                                   size_t(v) * fr.bias_stride)
                 : 0.0f;
}

// One block. kExact also sums the weights of the corners that contributed, so that a frame with
// faces dropped for non-finite positions divides by what is left (docs/definition.md, "Face weight": they contribute nothing).
template <bool kExact>
void run_block(const Frame& fr, size_t b, unsigned worker) {
  const FrameLayout& L = *fr.layout;
  const FrameLayout::Block& block = L.blocks[b];
  WeightScratch::PerThread& t = fr.per_thread[worker];
  const uint32_t* local_vertex = L.local_vertex.data() + block.vertex_begin;
  const uint16_t* local_group = L.local_vertex_group.data() + block.vertex_begin;

  // 1. Face weights.
  const size_t n = block.face_end - block.face_begin;
  const uint32_t* corners = L.corner_vertex.data() + 3 * size_t(block.face_begin);
  detail::FaceInput faces{fr.deformed, fr.stride,       uint32_t(fr.topology->vertex_count() - 1),   corners,
                          corners + n, corners + 2 * n, L.rest_twice_area.data() + block.face_begin, n};
  if (const uint32_t base = L.block_vertex_base[b]; base != FrameLayout::kWideBlock) {
    faces.narrow = L.corner_offset.data() + 3 * size_t(block.face_begin);
    faces.narrow_base = base;
  }
  if (fr.compact) {
    faces.compact_inverse = L.compact_inverse.data() + block.face_begin;
    faces.compact_exponent = L.compact_exponent.data() + L.compact_batch_begin[b];
  }
  float* s = t.face.data();
  float* contributes = kExact ? t.contributes.data() : nullptr;
  const detail::FaceCounts counts = fr.simd ? detail::face_weights_avx2(s, contributes, faces)
                                            : detail::face_weights_scalar(s, contributes, faces);
  fr.skipped_per_block[b] = counts.skipped;
  fr.nonfinite_per_block[b] = counts.nonfinite != 0;
  if (fr.face_weights) {
    if (L.face_order.empty())
      std::memcpy(fr.face_weights + block.face_begin, s, n * sizeof(float));
    else
      for (size_t i = 0; i < n; ++i) fr.face_weights[L.face_order[block.face_begin + i]] = s[i];
  }

  // 2. Group sums through the ELL table.
  const uint32_t chunk_end =
      block.chunk_begin + (block.group_count + FrameLayout::kLanes - 1) / FrameLayout::kLanes;
  const bool windowed = L.windowed_block[b] != 0;
  const detail::GatherInput gather{L.ell_offsets.data() + block.chunk_begin,
                                   L.ell_face.data(),
                                   L.ell_weight.data(),
                                   chunk_end - block.chunk_begin,
                                   windowed ? L.ell_window_base.data() : nullptr,
                                   windowed ? L.ell_window_offset.data() : nullptr,
                                   fr.compact ? L.ell_weight16.data() : nullptr};
  float* sum = t.sum.data();
  float* den = kExact ? t.den.data() : nullptr;
  if (fr.simd)
    detail::gather_avx2(sum, den, s, contributes, gather);
  else
    detail::gather_scalar(sum, den, s, contributes, gather);

  // 3. Finish owned groups' vertices here; hand shared groups their partial sums. Local vertex
  //    i < owned_groups is of local group i: finish those in a batch, then the other owned ones.
  uint32_t i0 = 0;
  if constexpr (!kExact) {
    float* finished = t.finished.data();
    const char* bias = reinterpret_cast<const char*>(fr.bias);
    if (fr.simd_bias)
      detail::finish_avx2(finished, sum, block.owned_groups, fr.gain_stretch, fr.gain_compress, bias,
                          fr.bias_stride, local_vertex);
    else
      detail::finish_scalar(finished, sum, block.owned_groups, fr.gain_stretch, fr.gain_compress, bias,
                            fr.bias_stride, local_vertex);
    if (!fr.bias && L.narrow_finish[b]) {
      // No bias to read: the owned vertices' ids as 16-bit offsets (FrameLayout::narrow_finish).
      float* out = fr.vertex_weights + L.block_vertex_base[b];
      const uint16_t* offset = L.local_vertex_offset.data() + block.vertex_begin;
      for (uint32_t i = 0; i < block.owned_groups; ++i) out[offset[i]] = finished[i];
      for (uint32_t i = block.owned_groups; i < block.owned_vertices; ++i)
        out[offset[i]] = finish_weight(sum[local_group[i]], fr.gain_stretch, fr.gain_compress, 0.0f);
      i0 = block.owned_vertices;
    } else {
      for (uint32_t i = 0; i < block.owned_groups; ++i) fr.vertex_weights[local_vertex[i]] = finished[i];
      i0 = block.owned_groups;
    }
  }
  for (uint32_t i = i0; i < block.owned_vertices; ++i) {
    const uint16_t g = local_group[i];
    float value = sum[g];
    if constexpr (kExact) value = den[g] > 0.0f ? sum[g] / den[g] : 0.0f;
    fr.vertex_weights[local_vertex[i]] =
        finish_weight(value, fr.gain_stretch, fr.gain_compress, bias_of(fr, local_vertex[i]));
  }
  float* slots = fr.slots + 2 * size_t(block.slot_begin);
  for (uint32_t g = block.owned_groups; g < block.group_count; ++g) {
    slots[2 * (g - block.owned_groups)] = sum[g];
    if constexpr (kExact) slots[2 * (g - block.owned_groups) + 1] = den[g];
  }
}

constexpr size_t kSharedChunk = 4096;

template <bool kExact>
void run_shared(const Frame& fr, size_t chunk) {
  const FrameLayout& L = *fr.layout;
  const size_t end = std::min(L.shared_slot_offsets.size() - 1, (chunk + 1) * kSharedChunk);
  for (size_t k = chunk * kSharedChunk; k < end; ++k) {
    float sum = 0.0f, den = 0.0f;
    for (uint32_t i = L.shared_slot_offsets[k]; i < L.shared_slot_offsets[k + 1]; ++i) {
      sum += fr.slots[2 * size_t(L.shared_slots[i])];
      if constexpr (kExact) den += fr.slots[2 * size_t(L.shared_slots[i]) + 1];
    }
    float value = sum;
    if constexpr (kExact) value = den > 0.0f ? sum / den : 0.0f;
    for (uint32_t i = L.shared_vertex_offsets[k]; i < L.shared_vertex_offsets[k + 1]; ++i) {
      const uint32_t v = L.shared_vertices[i];
      fr.vertex_weights[v] = finish_weight(value, fr.gain_stretch, fr.gain_compress, bias_of(fr, v));
    }
  }
}

size_t shared_chunks(const FrameLayout& L) {
  return (L.shared_slot_offsets.size() - 1 + kSharedChunk - 1) / kSharedChunk;
}

}  // namespace

WeightTasks begin_weights(std::span<float> vertex_weights, std::span<float> face_weights,
                          const Topology& topology, const float* deformed, size_t stride,
                          const WeightParams& params, WeightScratch& scratch) {
  const FrameLayout& L = topology.layout();
  WR_REQUIRE(vertex_weights.size() == topology.vertex_count(),
             "vertex_weights must hold topology.vertex_count() floats");
  WR_REQUIRE(face_weights.empty() || face_weights.size() == topology.face_count(),
             "face_weights must be empty or hold topology.face_count() floats");
  WR_REQUIRE(scratch.fits(topology), "the scratch was sized for another topology (build it for this one)");
  WR_REQUIRE(stride % sizeof(float) == 0 && (stride == 0 || stride >= 3 * sizeof(float)),
             "the position stride must be 0 or a multiple of 4 of at least 12 bytes");
  WR_REQUIRE(params.bias_stride % sizeof(float) == 0, "the bias stride must be a multiple of 4");
  WR_REQUIRE(deformed != nullptr || topology.vertex_count() == 0, "deformed positions are null");
  WeightTasks tasks;
  Frame& fr = tasks.frame_;
  fr.topology = &topology;
  fr.layout = &L;
  fr.deformed = reinterpret_cast<const char*>(deformed);
  fr.stride = stride ? stride : 3 * sizeof(float);
  fr.bias = params.bias;
  fr.bias_stride = params.bias_stride ? params.bias_stride : sizeof(float);
  fr.gain_stretch = params.gain_stretch;
  fr.gain_compress = params.gain_compress;
  fr.vertex_weights = vertex_weights.data();
  fr.face_weights = face_weights.empty() ? nullptr : face_weights.data();
  fr.slots = scratch.slots_.data();
  fr.per_thread = scratch.per_thread_.data();
  fr.workers = unsigned(scratch.per_thread_.size());
  fr.skipped_per_block = scratch.skipped_per_block_.data();
  fr.nonfinite_per_block = scratch.nonfinite_per_block_.data();
  fr.simd = detail::simd_kernels_active();
  fr.compact = params.precision == Precision::compact;
  // The AVX2 gather of the bias takes 32-bit float indices: v * stride / 4 must stay below 2^31.
  fr.simd_bias = fr.simd && (topology.vertex_count() + 1) * (fr.bias_stride / sizeof(float)) < size_t(1)
                                                                                                   << 31;
  return tasks;
}

size_t WeightTasks::block_count() const { return frame_.layout ? frame_.layout->blocks.size() : 0; }

void WeightTasks::run_block(size_t task, unsigned worker) const {
  WR_REQUIRE(task < block_count(), "block task index beyond block_count()");
  WR_REQUIRE(worker < frame_.workers,
             "worker index beyond the scratch's threads() (size it for every thread that runs "
             "block tasks, the calling thread included)");
  wr::run_block<false>(frame_, task, worker);
}

size_t WeightTasks::shared_count() const { return frame_.layout ? shared_chunks(*frame_.layout) : 0; }

void WeightTasks::run_shared(size_t task) const {
  WR_REQUIRE(task < shared_count(), "shared task index beyond shared_count()");
  wr::run_shared<false>(frame_, task);
}

FrameStats WeightTasks::finish() const {
  WR_REQUIRE(frame_.layout != nullptr, "finish() of tasks that begin_weights did not make");
  const Frame& fr = frame_;
  const FrameLayout& L = *fr.layout;
  const Topology& topology = *fr.topology;
  FrameStats stats;
  stats.degenerate_faces = topology.degenerate_face_count();
  stats.ill_conditioned_faces = topology.ill_conditioned_face_count();
  bool nonfinite = false;
  for (size_t b = 0; b < L.blocks.size(); ++b) {
    stats.skipped_faces += fr.skipped_per_block[b];
    nonfinite |= fr.nonfinite_per_block[b] != 0;
  }
  if (nonfinite) [[unlikely]] {
    // Some faces dropped out this frame: redo it dividing by the weight that is left, and count the
    // non-finite positions (a rare frame, so a plain pass on this thread is fine; the exact pass
    // gives the same bits on one thread as on many).
    for (size_t b = 0; b < L.blocks.size(); ++b) wr::run_block<true>(fr, b, 0);
    for (size_t c = 0; c < shared_chunks(L); ++c) wr::run_shared<true>(fr, c);
    for (size_t v = 0; v < topology.vertex_count(); ++v) {
      const float* p = position(fr, uint32_t(v));
      stats.nonfinite_positions += !(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
    }
  }
  return stats;
}

FrameStats compute_weights(std::span<float> vertex_weights, std::span<float> face_weights,
                           const Topology& topology, const float* deformed, size_t stride,
                           const WeightParams& params, WeightScratch& scratch, ThreadPool* pool) {
  WR_REQUIRE(!pool || scratch.threads() >= pool->size(), "the scratch has fewer threads than the pool");
  const WeightTasks tasks =
      begin_weights(vertex_weights, face_weights, topology, deformed, stride, params, scratch);
  if (pool) {
    auto blocks = [&tasks](size_t b, unsigned worker) { tasks.run_block(b, worker); };
    auto shared = [&tasks](size_t chunk, unsigned) { tasks.run_shared(chunk); };
    pool->run(tasks.block_count(), blocks);
    pool->run(tasks.shared_count(), shared);
  } else {
    for (size_t b = 0; b < tasks.block_count(); ++b) tasks.run_block(b, 0);
    for (size_t c = 0; c < tasks.shared_count(); ++c) tasks.run_shared(c);
  }
  return tasks.finish();
}

}  // namespace wr
