// Beyond the talk: other strain measures, smoothing iterations, a response power
// and temporal smoothing against flicker, each optional and off by default. Per frame, in this order:
//
//   measure     area (the talk's, compute_weights), edge (welded edge lengths, a plain mean per
//               point) or directional (the UV tangents' lengths per face: two weights s_u, s_v)
//   average     per point, the angle-weighted average of the face values (area, directional)
//   iterations  N times: t_f = the mean of its three corners' point weights, then the same average
//   response    s' = gain * s (gain_stretch where s < 0, gain_compress otherwise), then
//               s' = sign(s') |s'|^power
//   temporal    y = y_prev + a (s' - y_prev), a = 1 - exp(-dt / tau), tau = attack while
//               |s'| > |y_prev|, release otherwise (tau = 0: a = 1); the first frame takes y = s'
//   bias        s_v = clamp(y + bias_v, -1, 1)
//
// Uniform scale by k gives 1 - k for `edge` and 1 - k^2 for `area` (lengths vs areas): the gains
// compare the two. With every option at its default, compute_strain is compute_weights, bit for bit
// (it runs it). Results are bit-identical for any thread count.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "wrinkles/names.h"
#include "wrinkles/status.h"
#include "wrinkles/thread_pool.h"
#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace wr {

class StrainTasks;
class StrainScratch;
class TemporalState;

enum class Measure : uint8_t {
  area,         // the talk's: (A - A') / A per face
  edge,         // (l - l') / l per welded edge, the plain mean of a point's edges
  directional,  // (|T| - |T'|) / |T| and the same for B, T = dP/du and B = dP/dv per face (TEXCOORD_0)
};
inline constexpr NamedValue<Measure> kMeasureNames[] = {
    {Measure::area, "area"}, {Measure::edge, "edge"}, {Measure::directional, "directional"}};
constexpr std::span<const NamedValue<Measure>> name_table(Measure) { return kMeasureNames; }

inline constexpr uint32_t kMaxIterations = 256;  // more is absurd: the field is flat long before

// Zero/default-constructed means off: the talk's pipeline.
struct StrainOptions {
  Measure measure = Measure::area;
  uint32_t iterations = 0;              // the iteration count N, at most kMaxIterations
  float power = 1.0f;                   // gamma > 0
  float attack = 0.0f, release = 0.0f;  // temporal time constants in seconds (>= 0; both 0 = off)
  bool temporal() const { return attack > 0.0f || release > 0.0f; }
  // Nothing beyond the talk: compute_weights alone.
  bool plain() const { return measure == Measure::area && iterations == 0 && power == 1.0f && !temporal(); }
};

// Ok, or Result::invalid_argument and what is wrong ("power must be > 0, got -1").
Status validate(const StrainOptions& options);

// What the edge and directional measures and the iterations read, built once per mesh beside its
// Topology (with the same rest positions).
class StrainTopology {
 public:
  Measure measure() const { return measure_; }
  size_t channels() const { return measure_ == Measure::directional ? 2 : 1; }  // weights per vertex
  size_t vertex_count() const { return vertex_count_; }
  size_t face_count() const { return face_count_; }
  // What the GPU's compute path uploads (src/gl): the edge measure's welded groups (per vertex), each
  // group's representative vertex, and its neighbours (CSR: [offsets[g], offsets[g + 1]) into
  // edge_others and edge_rest_lengths); the directional measure's 6 floats per face.
  std::span<const uint32_t> edge_groups() const { return edge_group_; }
  std::span<const uint32_t> edge_representatives() const { return edge_rep_; }
  std::span<const uint32_t> edge_offsets() const { return edge_offsets_; }
  std::span<const uint32_t> edge_others() const { return edge_other_; }
  std::span<const float> edge_rest_lengths() const { return edge_rest_; }
  std::span<const float> face_uv() const { return face_uv_; }

  // uvs: vertex_count float2 (TEXCOORD_0), read by `directional` (nullptr there is
  // Result::invalid_argument "the directional measure needs TEXCOORD_0"); ignored otherwise.
  friend Status build_strain(StrainTopology& out, const Topology& topology, const float* rest_positions,
                             size_t stride, const float* uvs, Measure measure);
  friend class StrainFrame;
  friend class StrainTasks;
  friend class StrainScratch;
  friend StrainTasks begin_strain(std::span<float>, const Topology&, const StrainTopology&, const float*,
                                  size_t, const WeightParams&, const StrainOptions&, StrainScratch&,
                                  TemporalState*, float);

 private:
  Measure measure_ = Measure::area;
  Smoothing smoothing_ = Smoothing::angle;  // the Topology's
  size_t vertex_count_ = 0, face_count_ = 0;
  // edge: welded groups (points; vertices for `vertex-index`), each with a representative vertex
  // and its neighbours with the rest edge length
  std::vector<uint32_t> edge_group_;  // per vertex
  std::vector<uint32_t> edge_rep_;    // per edge group
  std::vector<uint32_t> edge_offsets_, edge_other_;
  std::vector<float> edge_rest_;
  // directional: per face T = a e1 + b e2, B = c e1 + d e2 (e1 = p1 - p0, e2 = p2 - p0), and
  // 1 / |T|, 1 / |B| at rest; all 0 for a face that contributes nothing (zero UV area, |T| or |B| 0,
  // or a degenerate face)
  std::vector<float> face_uv_;  // 6 per face
  // iterations, in the blocks of the Topology's frame layout (`blocks_` of them): per block, its
  // faces (local ids) that touch a group shared with other blocks, whose t_f it hands on (CSR by
  // block; their index in boundary_faces_ is their slot). The shared groups (`shared_groups_`, the
  // layout's order), 8 to a chunk: entry [k][lane] = (slot, weight) of the lane's k-th corner of
  // nonzero weight in corner order, padding (a real slot, 0.0f); and per shared vertex (the
  // layout's shared_vertices order) its shared group
  // edge, as the frame reads it: the groups 8 to a chunk, each lane's representative, and entry
  // [k][lane] = the representative of the lane's k-th neighbour (ascending) and the rest length
  // between them, padding (the lane's own representative, 0); the vertices whose positions the frame
  // does not read (a frame's count of non-finite positions reads them)
  std::vector<uint32_t> edge_chunk_offsets_, edge_lane_rep_, edge_entry_rep_, edge_unread_;
  std::vector<float> edge_entry_length_;
  // directional: face_uv_ again in the layout's face order, one array per coefficient (6 x faces)
  std::vector<float> face_uv_blocked_;
  // the vertices no face uses (a frame's count of non-finite positions reads them)
  std::vector<uint32_t> unused_vertices_;
  // and per narrow block its corner rows' windows (detail::CornerMeanInput), from window_rows_[b]
  std::vector<uint32_t> window_rows_;
  std::vector<uint16_t> window_base_;
  std::vector<uint8_t> window_offset_;
  size_t blocks_ = 0, shared_groups_ = 0;
  std::vector<uint32_t> boundary_offsets_, boundary_faces_;
  std::vector<uint32_t> shared_chunk_offsets_, shared_slots_, shared_vertex_group_;
  std::vector<float> shared_weights_;
};

Status build_strain(StrainTopology& out, const Topology& topology, const float* rest_positions, size_t stride,
                    const float* uvs, Measure measure);

// Temporal smoothing's state: one value per vertex and channel, owned by the caller (one per mesh
// instance). The first frame after construction, reset(), or a frame without temporal smoothing
// takes its input as it is.
class TemporalState {
 public:
  void reset() { started_ = false; }
  bool started() const { return started_; }

 private:
  friend class StrainFrame;
  friend class StrainTasks;
  friend StrainTasks begin_strain(std::span<float>, const Topology&, const StrainTopology&, const float*,
                                  size_t, const WeightParams&, const StrainOptions&, StrainScratch&,
                                  TemporalState*, float);
  std::vector<float> y_;
  bool started_ = false;
};

// Scratch sized once for a topology, so the per-frame call never allocates. `threads`: the distinct
// `worker` values a frame's tasks may use (as WeightScratch).
class StrainScratch {
 public:
  StrainScratch() = default;
  StrainScratch(const Topology& topology, const StrainTopology& strain, unsigned threads);
  unsigned threads() const { return weights_.threads(); }

 private:
  friend class StrainFrame;
  friend class StrainTasks;
  friend StrainTasks begin_strain(std::span<float>, const Topology&, const StrainTopology&, const float*,
                                  size_t, const WeightParams&, const StrainOptions&, StrainScratch&,
                                  TemporalState*, float);
  WeightScratch weights_;
  std::vector<float> point_;  // per vertex and channel
  // edge: per group (rounded up to 8) its mean; per task of its pass, whether it met a non-finite
  // length
  std::vector<float> next_;
  std::vector<unsigned char> edge_nonfinite_;
  // The passes in the layout's blocks (iterations, directional): per thread, kBlockArrays arrays of
  // a block's face values (with a window's reach past its last face) and of its group sums (the
  // iterations' channels; directional's s_u, s_v and contributing weight); per boundary slot,
  // `boundary_stride_` values for the shared groups; per array, the shared groups' sums
  static constexpr size_t kBlockArrays = 3;
  std::vector<float> block_faces_, block_sums_, boundary_, shared_sums_;
  size_t block_faces_stride_ = 0, block_sums_stride_ = 0, boundary_stride_ = 0;
  // per block: directional's faces that contribute nothing, and whether it met a non-finite value
  std::vector<size_t> block_skipped_;
  std::vector<unsigned char> block_nonfinite_;
  FrameStats weight_stats_;  // the area measure's point average's stats, this frame
};

namespace detail {
// What one frame's strain tasks read and write (begin_strain fills it; see StrainTasks).
struct StrainFrameState {
  const Topology* topology = nullptr;
  const StrainTopology* strain = nullptr;
  const float* deformed = nullptr;
  size_t stride = 0;
  WeightParams params;
  StrainOptions options;
  StrainScratch* scratch = nullptr;
  TemporalState* temporal = nullptr;
  float dt = 0.0f;
  float* out = nullptr;
  size_t channels = 1;
  bool plain = false;                  // every option at its default: the weights' tasks write `out` directly
  bool smooth = false, first = false;  // temporal smoothing this frame; its first frame
  // temporal_step's blend factors for this frame's dt, worked out once: 1 - exp(-dt / tau) for the
  // attack and the release (1 where tau is 0), the same expression, so the same bits.
  float attack_blend = 1.0f, release_blend = 1.0f;
};
}  // namespace detail

// One frame. A caller's mistake (options of another measure or out of range, `out` or the scratch
// of another size, no TemporalState for temporal smoothing) stops the program with a message naming
// the rule, in every build type, as compute_weights does.
//   out:      vertex_count * strain.channels() floats: s_v, or (s_u, s_v) per vertex for
//             `directional`, in the caller's vertex order.
//   options:  valid (validate() says what is wrong) and of the measure strain was built for.
//   temporal: the state of this instance (required when options.temporal(): null then stops the
//             program with a message; else unused), dt the seconds since its last frame (the first
//             frame ignores it).
// Non-finite deformed positions drop the edges and faces that touch them this frame. Does not
// allocate (after the first frame of a TemporalState). It is begin_strain and the stages of its
// StrainTasks (below) on the pool, so the two give the same bits.
FrameStats compute_strain(std::span<float> out, const Topology& topology, const StrainTopology& strain,
                          const float* deformed, size_t stride, const WeightParams& params,
                          const StrainOptions& options, StrainScratch& scratch, TemporalState* temporal,
                          float dt, ThreadPool* pool = nullptr);

// One frame of compute_strain as tasks for the caller's own job system, like WeightTasks, in stages
// that run one after the other:
//
//   StrainTasks tasks = begin_strain(out, topology, strain, deformed, 0, params, options, scratch, &temporal, dt);
//   for (size_t s = 0; s < tasks.stage_count(); ++s) {
//     parallel for i < tasks.task_count(s):  tasks.run(s, i, worker)   // any threads
//     -- wait until every task of stage s has returned --
//   }
//   FrameStats stats = tasks.finish();                                  // one thread
//
// `worker` must be < scratch.threads(), distinct among tasks running at once (the stages whose
// tasks are the frame layout's blocks read it: the first of the area and directional measures and
// of each iteration). The stages are the measure's (the area measure: compute_weights' two stages
// and its finish, which is one task; directional: its blocks, then the groups they share; edge: its
// groups, then their vertices), two per iteration (its blocks, then the groups they share), and the
// response; a stage may
// have no task. The result is bit-identical to compute_strain's for any task order, worker numbering
// and thread count. Nothing allocates (after the first frame of a TemporalState, which begin_strain
// sizes), and nothing locks. The arguments must stay alive and untouched until finish() returns.
class StrainTasks {
 public:
  size_t stage_count() const;
  size_t task_count(size_t stage) const;
  void run(size_t stage, size_t task, unsigned worker) const;  // task < task_count(stage)
  FrameStats finish() const;

 private:
  friend StrainTasks begin_strain(std::span<float>, const Topology&, const StrainTopology&, const float*,
                                  size_t, const WeightParams&, const StrainOptions&, StrainScratch&,
                                  TemporalState*, float);
  enum class Pass : uint8_t {
    weight_blocks,
    weight_shared,
    weight_finish,
    edge_groups,
    edge_vertices,
    directional_blocks,
    directional_shared,
    iterate_blocks,
    iterate_shared,
    response,
    none
  };
  Pass pass(size_t stage) const;
  size_t measure_stages() const;
  detail::StrainFrameState frame_;
  WeightTasks weights_;
};

// Prepares one frame's tasks; the arguments are those of compute_strain (no pool).
StrainTasks begin_strain(std::span<float> out, const Topology& topology, const StrainTopology& strain,
                         const float* deformed, size_t stride, const WeightParams& params,
                         const StrainOptions& options, StrainScratch& scratch, TemporalState* temporal,
                         float dt);

// One step of temporal smoothing for one value, shared by every path: y_prev moves towards x by the
// blend factor 1 - exp(-dt / tau) of the attack (|x| > |y_prev|) or release time constant (1 where
// tau is 0, no smoothing in that direction).
inline float temporal_blend(float dt, float tau) { return tau > 0.0f ? 1.0f - std::exp(-dt / tau) : 1.0f; }
inline float temporal_step(float y_prev, float x, float dt, float attack, float release) {
  const float tau = std::fabs(x) > std::fabs(y_prev) ? attack : release;
  const float a = temporal_blend(dt, tau);
  return y_prev + a * (x - y_prev);
}

}  // namespace wr
