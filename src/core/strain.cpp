// The beyond-the-talk options, docs/definition.md (include/wrinkles/strain.h): the edge and
// directional measures, iterations, the response power and temporal smoothing. The area measure's
// point average is compute_weights itself; the directional measure and the iterations run in the
// same frame layout's blocks (each block's own groups by its ELL gather, the groups that straddle
// blocks from face values the blocks hand on, summed in corner order); the edge measure runs 8
// welded groups at a time; the response is a loop over per-vertex arrays. Every pass writes each
// output from one task, in a fixed order, so any thread count gives the same bits, and every sum
// runs in the definition's order, so the bits are the plain definition's (the tests check it).
#include "wrinkles/strain.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "contract.h"
#include "frame_layout.h"
#include "kernels.h"

namespace wr {

namespace {

// Elements a strain task covers (the last task of a pass may cover fewer).
constexpr size_t kChunk = 8192;
// Groups a task of a pass over groups covers (the shared groups of the passes in blocks, the edge
// measure's groups): a multiple of 8.
constexpr size_t kGroupChunk = 2048;
size_t chunks(size_t n, size_t chunk = kChunk) { return (n + chunk - 1) / chunk; }

const float* at(const float* base, size_t stride, uint32_t v) {
  return reinterpret_cast<const float*>(reinterpret_cast<const char*>(base) + size_t(v) * stride);
}

bool finite3(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

std::string number(float x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", double(x));
  return buf;
}

// The welded edges: one group per point (per vertex for `vertex-index`), its representative the
// group's lowest vertex, and for each group its neighbours (ascending) with the rest length between
// the representatives.
void build_edges(const Topology& t, const float* rest, size_t stride, std::vector<uint32_t>& group,
                 std::vector<uint32_t>& rep, std::vector<uint32_t>& offsets, std::vector<uint32_t>& other,
                 std::vector<float>& length) {
  const size_t V = t.vertex_count();
  const bool by_vertex = t.smoothing() == Smoothing::vertex_index;
  group.resize(V);
  for (size_t v = 0; v < V; ++v) group[v] = by_vertex ? uint32_t(v) : t.point_ids()[v];
  const size_t G = by_vertex ? V : t.point_count();
  rep.assign(G, UINT32_MAX);
  for (size_t v = 0; v < V; ++v) rep[group[v]] = std::min(rep[group[v]], uint32_t(v));
  std::vector<uint64_t> pairs;  // both directions, (from << 32) | to
  const std::span<const uint32_t> idx = t.indices();
  for (size_t f = 0; 3 * f + 2 < idx.size(); ++f)
    for (int c = 0; c < 3; ++c) {
      const uint32_t a = group[idx[3 * f + size_t(c)]], b = group[idx[3 * f + size_t((c + 1) % 3)]];
      if (a == b) continue;
      pairs.push_back(uint64_t(a) << 32 | b);
      pairs.push_back(uint64_t(b) << 32 | a);
    }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  offsets.assign(G + 1, 0);
  for (uint64_t p : pairs) ++offsets[size_t(p >> 32) + 1];
  for (size_t g = 0; g < G; ++g) offsets[g + 1] += offsets[g];
  other.resize(pairs.size());
  length.resize(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    const uint32_t a = uint32_t(pairs[k] >> 32), b = uint32_t(pairs[k]);
    other[k] = b;
    const float* p = at(rest, stride, rep[a]);
    const float* q = at(rest, stride, rep[b]);
    // The frame's own float formula (edge_group), so that the rest pose gives exactly 0, as the area
    // measure does; where it overflows or underflows, the double one rounded.
    const float fx = p[0] - q[0], fy = p[1] - q[1], fz = p[2] - q[2];
    const float lf = std::sqrt(fx * fx + fy * fy + fz * fz);
    const double dx = double(p[0]) - q[0], dy = double(p[1]) - q[1], dz = double(p[2]) - q[2];
    const double l = std::sqrt(dx * dx + dy * dy + dz * dz);
    length[k] = std::isfinite(lf) && lf >= FLT_MIN ? lf
                : std::isfinite(l)                 ? float(l)
                                                   : 0.0f;  // 0: the edge contributes nothing
  }
}

// The iterations' corner windows (detail::CornerMeanInput): in each narrow block, each row of 8
// faces' k-th corners whose offsets lie within 16 consecutive vertices is read by permutes instead
// of a gather. The window reads all 16 floats, so they must stay inside the per-vertex array, and
// none may be a vertex that another block writes in the same stage (its owned vertices): the
// values are never used, but reading them as they are written would be a data race.
void build_corner_windows(const Topology& t, std::vector<uint32_t>& row_begin, std::vector<uint16_t>& base,
                          std::vector<uint8_t>& offset) {
  const FrameLayout& L = t.layout();
  std::vector<uint32_t> owner(t.vertex_count(), UINT32_MAX);  // the block that writes the vertex
  for (size_t b = 0; b < L.blocks.size(); ++b)
    for (uint32_t i = 0; i < L.blocks[b].owned_vertices; ++i)
      owner[L.local_vertex[L.blocks[b].vertex_begin + i]] = uint32_t(b);
  row_begin.assign(1, 0);
  for (size_t b = 0; b < L.blocks.size(); ++b) {
    const FrameLayout::Block& block = L.blocks[b];
    const size_t n = block.face_end - block.face_begin, rows = n / 8;
    const uint32_t narrow_base = L.block_vertex_base[b];
    if (narrow_base != FrameLayout::kWideBlock) {
      const uint16_t* corners = L.corner_offset.data() + 3 * size_t(block.face_begin);
      for (size_t k = 0; k < 3; ++k)
        for (size_t r = 0; r < rows; ++r) {
          const uint16_t* o = corners + k * n + 8 * r;
          const uint16_t lo = *std::min_element(o, o + 8), hi = *std::max_element(o, o + 8);
          bool window = hi - lo < int(FrameLayout::kWindow) &&
                        size_t(narrow_base) + lo + FrameLayout::kWindow <= t.vertex_count();
          for (size_t v = narrow_base + size_t(lo);
               window && v < narrow_base + size_t(lo) + FrameLayout::kWindow; ++v)
            window = owner[v] == UINT32_MAX || owner[v] == b;
          base.push_back(window ? lo : uint16_t(FrameLayout::kNoWindow));
          for (size_t j = 0; j < 8; ++j) offset.push_back(window ? uint8_t(o[j] - lo) : 0);
        }
    }
    row_begin.push_back(uint32_t(base.size()));
  }
}

// The edge measure's frame tables (StrainTopology::edge_chunk_offsets_ ...) from its CSR of
// neighbours: 8 groups to a chunk, so that the frame measures 8 of their edges at a time.
void build_edge_tables(const std::vector<uint32_t>& rep, const std::vector<uint32_t>& offsets,
                       const std::vector<uint32_t>& other, const std::vector<float>& length,
                       std::vector<uint32_t>& chunk_offsets, std::vector<uint32_t>& lane_rep,
                       std::vector<uint32_t>& entry_rep, std::vector<float>& entry_length) {
  const size_t G = rep.size();
  constexpr size_t kLanes = FrameLayout::kLanes;
  chunk_offsets.assign(1, 0);
  for (size_t first = 0; first < G; first += kLanes) {
    const size_t lanes = std::min(kLanes, G - first);
    uint32_t width = 0;
    for (size_t l = 0; l < lanes; ++l) width = std::max(width, offsets[first + l + 1] - offsets[first + l]);
    for (size_t l = 0; l < kLanes; ++l) lane_rep.push_back(rep[l < lanes ? first + l : first]);
    for (uint32_t k = 0; k < width; ++k)
      for (size_t l = 0; l < kLanes; ++l) {
        const size_t g = l < lanes ? first + l : first;
        const bool real = l < lanes && offsets[g] + k < offsets[g + 1];
        entry_rep.push_back(real ? rep[other[offsets[g] + k]] : rep[g]);
        entry_length.push_back(real ? length[offsets[g] + k] : 0.0f);
      }
    chunk_offsets.push_back(uint32_t(entry_rep.size()));
  }
}

// Per face the UV tangent coefficients: T = a e1 + b e2, B = c e1 + d e2, and 1 / |T|, 1 / |B| at rest.
void build_face_uv(std::vector<float>& out, const Topology& t, const float* rest, size_t stride,
                   const float* uvs) {
  const size_t F = t.face_count();
  out.assign(6 * F, 0.0f);
  const std::span<const uint32_t> idx = t.indices();
  for (size_t f = 0; f < F; ++f) {
    if (!(t.rest_areas()[f] > 0.0f)) continue;  // degenerate or ill-conditioned at rest
    const uint32_t i0 = idx[3 * f], i1 = idx[3 * f + 1], i2 = idx[3 * f + 2];
    const float *p0 = at(rest, stride, i0), *p1 = at(rest, stride, i1), *p2 = at(rest, stride, i2);
    const double du1 = double(uvs[2 * i1]) - uvs[2 * i0], dv1 = double(uvs[2 * i1 + 1]) - uvs[2 * i0 + 1];
    const double du2 = double(uvs[2 * i2]) - uvs[2 * i0], dv2 = double(uvs[2 * i2 + 1]) - uvs[2 * i0 + 1];
    const double det = du1 * dv2 - du2 * dv1;
    if (!std::isfinite(det) || std::fabs(det) < 1e-30) continue;  // zero UV area
    const double a = dv2 / det, b = -dv1 / det, c = -du2 / det, d = du1 / det;
    double T2 = 0, B2 = 0;
    for (int k = 0; k < 3; ++k) {
      const double e1 = double(p1[k]) - p0[k], e2 = double(p2[k]) - p0[k];
      T2 += (a * e1 + b * e2) * (a * e1 + b * e2);
      B2 += (c * e1 + d * e2) * (c * e1 + d * e2);
    }
    const double lt = std::sqrt(T2), lb = std::sqrt(B2);
    if (!(lt > 0 && lb > 0 && std::isfinite(lt) && std::isfinite(lb) && std::isfinite(a * b * c * d)))
      continue;
    const double v[6] = {a, b, c, d, 1.0 / lt, 1.0 / lb};
    for (int k = 0; k < 6; ++k) out[6 * f + size_t(k)] = float(v[k]);
    if (!(std::isfinite(out[6 * f + 4]) && std::isfinite(out[6 * f + 5]) && out[6 * f + 4] > 0 &&
          out[6 * f + 5] > 0))
      std::fill(out.begin() + long(6 * f), out.begin() + long(6 * f + 6), 0.0f);
  }
}

// The iterations' tables in the frame layout's blocks (StrainTopology::boundary_*, shared_*). A
// block's owned groups are summed by its own ELL gather, as the area measure's are; a shared group's
// sum must run over all its corners in corner order (the definition's order, whatever the blocks),
// so the blocks hand the t_f of their faces that touch a shared group to slots, and the shared pass
// sums (slot, weight) lists in corner order, 8 groups at a time.
void build_iteration_tables(const Topology& t, std::vector<uint32_t>& boundary_offsets,
                            std::vector<uint32_t>& boundary_faces, std::vector<uint32_t>& chunk_offsets,
                            std::vector<uint32_t>& slots, std::vector<float>& weights,
                            std::vector<uint32_t>& vertex_group, const std::vector<uint32_t>& group_offsets,
                            const std::vector<uint32_t>& group_corners, size_t& blocks,
                            size_t& shared_groups) {
  const FrameLayout& L = t.layout();
  const size_t V = t.vertex_count(), F = t.face_count(), S = L.shared_slot_offsets.size() - 1;
  std::vector<unsigned char> shared_vertex(V, 0);
  for (uint32_t v : L.shared_vertices) shared_vertex[v] = 1;
  std::vector<uint32_t> slot_of_face(F, UINT32_MAX);  // the caller's face -> its slot
  blocks = L.blocks.size();
  shared_groups = S;
  boundary_offsets.assign(1, 0);
  boundary_faces.clear();
  for (const FrameLayout::Block& block : L.blocks) {
    const size_t n = block.face_end - block.face_begin;
    const uint32_t* corners = L.corner_vertex.data() + 3 * size_t(block.face_begin);
    for (size_t i = 0; i < n; ++i)
      if (shared_vertex[corners[i]] || shared_vertex[corners[n + i]] || shared_vertex[corners[2 * n + i]]) {
        slot_of_face[L.face_of(block.face_begin + i)] = uint32_t(boundary_faces.size());
        boundary_faces.push_back(uint32_t(i));
      }
    boundary_offsets.push_back(uint32_t(boundary_faces.size()));
  }
  // Each shared group's (slot, weight) list in corner order, leaving out zero weights (they add +-0
  // to a sum that is never -0: nothing), then as 8-lane chunks.
  const std::span<const uint32_t> group = t.vertex_groups();
  const std::span<const float> weight = t.corner_weights();
  std::vector<uint32_t> list_offsets(1, 0), list_slots;
  std::vector<float> list_weights;
  for (size_t k = 0; k < S; ++k) {
    if (L.shared_vertex_offsets[k] != L.shared_vertex_offsets[k + 1]) {
      const uint32_t g = group[L.shared_vertices[L.shared_vertex_offsets[k]]];
      for (uint32_t e = group_offsets[g]; e < group_offsets[g + 1]; ++e) {
        const uint32_t corner = group_corners[e];
        if (weight[corner] == 0.0f) continue;
        list_slots.push_back(slot_of_face[corner / 3]);
        list_weights.push_back(weight[corner]);
      }
    }
    list_offsets.push_back(uint32_t(list_slots.size()));
  }
  constexpr size_t kLanes = FrameLayout::kLanes;
  chunk_offsets.assign(1, 0);
  slots.clear();
  weights.clear();
  for (size_t first = 0; first < S; first += kLanes) {
    const size_t lanes = std::min(kLanes, S - first);
    uint32_t width = 0;
    for (size_t l = 0; l < lanes; ++l)
      width = std::max(width, list_offsets[first + l + 1] - list_offsets[first + l]);
    for (uint32_t k = 0; k < width; ++k) {
      uint32_t pad = UINT32_MAX;  // the slot of the chunk's first real entry at k (there is one)
      for (size_t l = 0; l < lanes && pad == UINT32_MAX; ++l)
        if (list_offsets[first + l] + k < list_offsets[first + l + 1])
          pad = list_slots[list_offsets[first + l] + k];
      for (size_t l = 0; l < kLanes; ++l) {
        const bool real = l < lanes && list_offsets[first + l] + k < list_offsets[first + l + 1];
        slots.push_back(real ? list_slots[list_offsets[first + l] + k] : pad);
        weights.push_back(real ? list_weights[list_offsets[first + l] + k] : 0.0f);
      }
    }
    chunk_offsets.push_back(uint32_t(slots.size()));
  }
  vertex_group.resize(L.shared_vertices.size());
  for (size_t k = 0; k < S; ++k)
    for (uint32_t i = L.shared_vertex_offsets[k]; i < L.shared_vertex_offsets[k + 1]; ++i)
      vertex_group[i] = uint32_t(k);
}

}  // namespace

Status validate(const StrainOptions& o) {
  if (!(o.power > 0.0f) || !std::isfinite(o.power))
    return Status::failure(Result::invalid_argument, "power must be > 0, got " + number(o.power));
  if (o.iterations > kMaxIterations)
    return Status::failure(Result::invalid_argument, "iterations must be at most " +
                                                         std::to_string(kMaxIterations) + ", got " +
                                                         std::to_string(o.iterations));
  for (const auto& [tau, what] : {std::pair{o.attack, "temporal attack"}, {o.release, "temporal release"}})
    if (!(tau >= 0.0f) || !std::isfinite(tau))
      return Status::failure(Result::invalid_argument,
                             std::string(what) + " must be >= 0 seconds, got " + number(tau));
  return {};
}

Status build_strain(StrainTopology& out, const Topology& topology, const float* rest, size_t stride,
                    const float* uvs, Measure measure) {
  if (measure == Measure::directional && !uvs)
    return Status::failure(Result::invalid_argument, "the directional measure needs TEXCOORD_0");
  StrainTopology s;
  s.measure_ = measure;
  s.smoothing_ = topology.smoothing();
  s.vertex_count_ = topology.vertex_count();
  s.face_count_ = topology.face_count();
  if (!stride) stride = 3 * sizeof(float);
  std::vector<uint32_t> group_offsets, group_corner_list;  // the Topology's groups -> corners (CSR)
  group_corners(topology, group_offsets, group_corner_list);
  build_corner_windows(topology, s.window_rows_, s.window_base_, s.window_offset_);
  build_iteration_tables(topology, s.boundary_offsets_, s.boundary_faces_, s.shared_chunk_offsets_,
                         s.shared_slots_, s.shared_weights_, s.shared_vertex_group_, group_offsets,
                         group_corner_list, s.blocks_, s.shared_groups_);
  if (measure == Measure::edge) {
    build_edges(topology, rest, stride, s.edge_group_, s.edge_rep_, s.edge_offsets_, s.edge_other_,
                s.edge_rest_);
    build_edge_tables(s.edge_rep_, s.edge_offsets_, s.edge_other_, s.edge_rest_, s.edge_chunk_offsets_,
                      s.edge_lane_rep_, s.edge_entry_rep_, s.edge_entry_length_);
    // The frame reads the representatives of the groups with edges, and their neighbours'.
    std::vector<unsigned char> read(topology.vertex_count(), 0);
    for (size_t g = 0; g < s.edge_rep_.size(); ++g)
      if (s.edge_offsets_[g] != s.edge_offsets_[g + 1]) read[s.edge_rep_[g]] = 1;
    for (size_t v = 0; v < read.size(); ++v)
      if (!read[v]) s.edge_unread_.push_back(uint32_t(v));
  }
  if (measure == Measure::directional) {
    build_face_uv(s.face_uv_, topology, rest, stride, uvs);
    const FrameLayout& L = topology.layout();
    const size_t F = topology.face_count();
    s.face_uv_blocked_.resize(6 * F);
    for (size_t i = 0; i < F; ++i)
      for (size_t k = 0; k < 6; ++k) s.face_uv_blocked_[k * F + i] = s.face_uv_[6 * size_t(L.face_of(i)) + k];
  }
  std::vector<unsigned char> used(topology.vertex_count(), 0);
  for (uint32_t v : topology.indices()) used[v] = 1;
  for (size_t v = 0; v < used.size(); ++v)
    if (!used[v]) s.unused_vertices_.push_back(uint32_t(v));
  out = std::move(s);
  return {};
}

StrainScratch::StrainScratch(const Topology& topology, const StrainTopology& strain, unsigned threads)
    : weights_(topology, threads) {
  const size_t C = strain.channels();
  point_.assign(topology.vertex_count() * C, 0.0f);
  if (strain.measure() == Measure::edge) {
    next_.assign(strain.edge_lane_rep_.size(), 0.0f);
    edge_nonfinite_.assign(chunks(strain.edge_rep_.size(), kGroupChunk), 0);
  }
  const FrameLayout& L = topology.layout();
  const size_t workers = std::max(1u, threads);
  block_faces_stride_ = L.max_block_faces + FrameLayout::kWindow;  // a window may reach past the last face
  block_sums_stride_ =
      (L.max_block_groups + FrameLayout::kLanes - 1) / FrameLayout::kLanes * FrameLayout::kLanes;
  block_faces_.assign(workers * kBlockArrays * block_faces_stride_, 0.0f);
  block_sums_.assign(workers * kBlockArrays * block_sums_stride_, 0.0f);
  boundary_stride_ = strain.measure() == Measure::directional ? 3 : C;
  boundary_.assign(strain.boundary_faces_.size() * boundary_stride_, 0.0f);
  shared_sums_.assign(kBlockArrays * (strain.shared_chunk_offsets_.size() - 1) * FrameLayout::kLanes, 0.0f);
  block_skipped_.assign(L.blocks.size(), 0);
  block_nonfinite_.assign(L.blocks.size(), 0);
}

// The passes of one frame, element by element (a friend of the classes whose arrays it reads). Each
// element writes only its own outputs, so any split into tasks gives the same bits.
class StrainFrame {
 public:
  explicit StrainFrame(const detail::StrainFrameState& f)
      : t_(*f.topology),
        s_(*f.strain),
        deformed_(f.deformed),
        stride_(f.stride ? f.stride : 3 * sizeof(float)),
        x_(*f.scratch) {}

  // `edge`, stage 1: per welded group [begin, end) (begin a multiple of 8), the plain mean of
  // clamp((l - l') / l) over its edges.
  void edge_groups(size_t task, size_t begin, size_t end) const {
    const size_t first = begin / FrameLayout::kLanes,
                 last = (end + FrameLayout::kLanes - 1) / FrameLayout::kLanes;
    const detail::EdgeMeanInput in{reinterpret_cast<const char*>(deformed_),
                                   stride_,
                                   uint32_t(t_.vertex_count() - 1),
                                   s_.edge_chunk_offsets_.data() + first,
                                   s_.edge_lane_rep_.data() + FrameLayout::kLanes * first,
                                   s_.edge_entry_rep_.data(),
                                   s_.edge_entry_length_.data(),
                                   last - first};
    float* mean = x_.next_.data() + FrameLayout::kLanes * first;
    x_.edge_nonfinite_[task] = detail::simd_kernels_active() ? detail::edge_means_avx2(mean, in)
                                                             : detail::edge_means_scalar(mean, in);
  }
  // `edge`, stage 2: each vertex takes its group's value.
  void edge_vertex(size_t v) const { x_.point_[v] = x_.next_[s_.edge_group_[v]]; }

  // Block b's arrays: face values (with a window's reach) and group sums, array k of this worker.
  float* block_faces(unsigned worker, size_t k) const {
    return x_.block_faces_.data() + (worker * StrainScratch::kBlockArrays + k) * x_.block_faces_stride_;
  }
  float* block_sums(unsigned worker, size_t k) const {
    return x_.block_sums_.data() + (worker * StrainScratch::kBlockArrays + k) * x_.block_sums_stride_;
  }
  detail::GatherInput gather_input(size_t b) const {
    const FrameLayout& L = t_.layout();
    const FrameLayout::Block& block = L.blocks[b];
    const uint32_t chunk_end =
        block.chunk_begin + (block.group_count + FrameLayout::kLanes - 1) / FrameLayout::kLanes;
    const bool windowed = L.windowed_block[b] != 0;
    return {L.ell_offsets.data() + block.chunk_begin,
            L.ell_face.data(),
            L.ell_weight.data(),
            chunk_end - block.chunk_begin,
            windowed ? L.ell_window_base.data() : nullptr,
            windowed ? L.ell_window_offset.data() : nullptr};
  }

  // `directional` in block b: per face (s_u, s_v) and whether it contributes, the block's groups'
  // weighted sums of both and of the contributing weight by the ELL gather, each owned vertex's
  // averages (sum / weight), and the faces that touch shared groups handed to their slots.
  void directional_block(size_t b, unsigned worker) const {
    const FrameLayout& L = t_.layout();
    const FrameLayout::Block& block = L.blocks[b];
    const size_t n = block.face_end - block.face_begin, F = t_.face_count();
    const uint32_t* corners = L.corner_vertex.data() + 3 * size_t(block.face_begin);
    detail::FaceInput in{reinterpret_cast<const char*>(deformed_),
                         stride_,
                         uint32_t(t_.vertex_count() - 1),
                         corners,
                         corners + n,
                         corners + 2 * n,
                         nullptr,
                         n};
    if (const uint32_t base = L.block_vertex_base[b]; base != FrameLayout::kWideBlock) {
      in.narrow = L.corner_offset.data() + 3 * size_t(block.face_begin);
      in.narrow_base = base;
    }
    const float* uv[6];
    for (size_t k = 0; k < 6; ++k) uv[k] = s_.face_uv_blocked_.data() + k * F + block.face_begin;
    float *su = block_faces(worker, 0), *sv = block_faces(worker, 1), *ok = block_faces(worker, 2);
    float *sum_u = block_sums(worker, 0), *sum_v = block_sums(worker, 1), *den = block_sums(worker, 2);
    const bool simd = detail::simd_kernels_active();
    const detail::DirectionalCounts counts = simd ? detail::directional_faces_avx2(su, sv, ok, in, uv)
                                                  : detail::directional_faces_scalar(su, sv, ok, in, uv);
    x_.block_skipped_[b] = counts.skipped;
    x_.block_nonfinite_[b] = counts.nonfinite;
    const detail::GatherInput gather = gather_input(b);
    if (simd)
      detail::gather3_avx2(sum_u, sum_v, den, su, sv, ok, gather);
    else
      detail::gather3_scalar(sum_u, sum_v, den, su, sv, ok, gather);
    const uint32_t* boundary = s_.boundary_faces_.data();
    for (uint32_t j = s_.boundary_offsets_[b]; j < s_.boundary_offsets_[b + 1]; ++j) {
      x_.boundary_[x_.boundary_stride_ * j] = su[boundary[j]];
      x_.boundary_[x_.boundary_stride_ * j + 1] = sv[boundary[j]];
      x_.boundary_[x_.boundary_stride_ * j + 2] = ok[boundary[j]];
    }
    averages(sum_u, sum_v, den, block.owned_groups);
    const uint32_t* local_vertex = L.local_vertex.data() + block.vertex_begin;
    const uint16_t* local_group = L.local_vertex_group.data() + block.vertex_begin;
    float* point = x_.point_.data();
    for (uint32_t i = 0; i < block.owned_vertices; ++i) {
      point[2 * size_t(local_vertex[i])] = sum_u[local_group[i]];
      point[2 * size_t(local_vertex[i]) + 1] = sum_v[local_group[i]];
    }
  }

  // u[g], v[g] = their sums over den[g] (0 where den[g] is 0) for g < n: one loop of divisions and
  // selects that the compiler vectorises.
  static void averages(float* __restrict u, float* __restrict v, const float* __restrict den, size_t n) {
    for (size_t g = 0; g < n; ++g) {
      const bool some = den[g] > 0.0f;
      u[g] = some ? u[g] / den[g] : 0.0f;
      v[g] = some ? v[g] / den[g] : 0.0f;
    }
  }

  // The shared groups' sums [begin, end) (begin a multiple of 8) of `arrays` values a slot, 8 groups
  // at a time, into shared_sums_ (array k at k * stride).
  size_t shared_sums(size_t begin, size_t end, size_t arrays) const {
    const size_t first = begin / FrameLayout::kLanes,
                 last = (end + FrameLayout::kLanes - 1) / FrameLayout::kLanes;
    const size_t stride = x_.shared_sums_.size() / StrainScratch::kBlockArrays;
    const bool simd = detail::simd_kernels_active() && x_.boundary_.size() < (size_t(1) << 31);
    const detail::SlotGatherInput in{s_.shared_chunk_offsets_.data() + first,
                                     s_.shared_slots_.data(),
                                     s_.shared_weights_.data(),
                                     last - first,
                                     x_.boundary_.data(),
                                     x_.boundary_stride_,
                                     arrays};
    float* sum[StrainScratch::kBlockArrays];
    for (size_t k = 0; k < StrainScratch::kBlockArrays; ++k)
      sum[k] = x_.shared_sums_.data() + k * stride + FrameLayout::kLanes * first;
    if (simd)
      detail::slot_sums_avx2(sum, in);
    else
      detail::slot_sums_scalar(sum, in);
    return stride;
  }

  // `directional`'s shared groups [begin, end): their averages, then their vertices.
  void directional_shared(size_t begin, size_t end) const {
    const FrameLayout& L = t_.layout();
    const size_t stride = shared_sums(begin, end, 3);
    float *sum_u = x_.shared_sums_.data(), *sum_v = sum_u + stride, *den = sum_v + stride;
    averages(sum_u + begin, sum_v + begin, den + begin, end - begin);
    const uint32_t* group = s_.shared_vertex_group_.data();
    float* point = x_.point_.data();
    for (uint32_t i = L.shared_vertex_offsets[begin]; i < L.shared_vertex_offsets[end]; ++i) {
      point[2 * size_t(L.shared_vertices[i])] = sum_u[group[i]];
      point[2 * size_t(L.shared_vertices[i]) + 1] = sum_v[group[i]];
    }
  }

  // One smoothing iteration in block b of the frame layout: t_f for its faces (the mean of their
  // corners' point weights), its groups' sums by the block's ELL gather (the area measure's, with
  // the exact weights), written in place for its owned vertices (only this block's faces read
  // them), and t_f of the faces that touch shared groups handed to their slots.
  void iterate_block(size_t b, unsigned worker, size_t C) const {
    const FrameLayout& L = t_.layout();
    const FrameLayout::Block& block = L.blocks[b];
    const size_t n = block.face_end - block.face_begin;
    const uint32_t* corners = L.corner_vertex.data() + 3 * size_t(block.face_begin);
    const bool simd = detail::simd_kernels_active() && t_.vertex_count() * C < (size_t(1) << 31);
    const detail::GatherInput gather = gather_input(b);
    float* point = x_.point_.data();
    const uint32_t* boundary = s_.boundary_faces_.data();
    const uint32_t boundary_begin = s_.boundary_offsets_[b], boundary_end = s_.boundary_offsets_[b + 1];
    for (size_t c = 0; c < C; ++c) {
      float* face = block_faces(worker, c);
      float* sum = block_sums(worker, c);
      detail::CornerMeanInput in{point + c, C, corners, corners + n, corners + 2 * n, n};
      if (const uint32_t base = L.block_vertex_base[b]; base != FrameLayout::kWideBlock) {
        in.narrow = L.corner_offset.data() + 3 * size_t(block.face_begin);
        in.narrow_base = base;
        if (C == 1 && s_.window_rows_[b + 1] - s_.window_rows_[b] == 3 * (n / 8)) {
          in.window_base = s_.window_base_.data() + s_.window_rows_[b];
          in.window_offset = s_.window_offset_.data() + 8 * size_t(s_.window_rows_[b]);
        }
      }
      if (simd) {
        detail::corner_means_avx2(face, in);
        detail::gather_avx2(sum, nullptr, face, nullptr, gather);
      } else {
        detail::corner_means_scalar(face, in);
        detail::gather_scalar(sum, nullptr, face, nullptr, gather);
      }
      for (uint32_t j = boundary_begin; j < boundary_end; ++j)
        x_.boundary_[x_.boundary_stride_ * j + c] = face[boundary[j]];
    }
    // After every channel's face pass, which reads these vertices.
    const uint32_t* local_vertex = L.local_vertex.data() + block.vertex_begin;
    const uint16_t* local_group = L.local_vertex_group.data() + block.vertex_begin;
    if (C == 1) {
      const float* sum = block_sums(worker, 0);
      if (L.narrow_finish[b]) {  // the owned vertices as 16-bit offsets (FrameLayout::narrow_finish)
        float* out = point + L.block_vertex_base[b];
        const uint16_t* offset = L.local_vertex_offset.data() + block.vertex_begin;
        for (uint32_t i = 0; i < block.owned_groups; ++i) out[offset[i]] = sum[i];
        for (uint32_t i = block.owned_groups; i < block.owned_vertices; ++i)
          out[offset[i]] = sum[local_group[i]];
        return;
      }
      for (uint32_t i = 0; i < block.owned_groups; ++i) point[local_vertex[i]] = sum[i];
      for (uint32_t i = block.owned_groups; i < block.owned_vertices; ++i)
        point[local_vertex[i]] = sum[local_group[i]];
      return;
    }
    for (uint32_t i = 0; i < block.owned_vertices; ++i)
      for (size_t c = 0; c < C; ++c) point[C * local_vertex[i] + c] = block_sums(worker, c)[local_group[i]];
  }

  // The iteration's shared groups [begin, end) (begin a multiple of 8): their sums, then their
  // vertices.
  void iterate_shared(size_t begin, size_t end, size_t C) const {
    const FrameLayout& L = t_.layout();
    const size_t stride = shared_sums(begin, end, C);
    const float* sums = x_.shared_sums_.data();
    float* point = x_.point_.data();
    const uint32_t* group = s_.shared_vertex_group_.data();
    const uint32_t i_end = L.shared_vertex_offsets[end];
    if (C == 1) {
      for (uint32_t i = L.shared_vertex_offsets[begin]; i < i_end; ++i)
        point[L.shared_vertices[i]] = sums[group[i]];
      return;
    }
    for (uint32_t i = L.shared_vertex_offsets[begin]; i < i_end; ++i)
      for (size_t c = 0; c < C; ++c) point[C * L.shared_vertices[i] + c] = sums[c * stride + group[i]];
  }

  // The response of vertices [begin, end) without a power, one or two channels, packed bias: response()'s
  // operations in its order (so its bits), written as one loop over plain arrays that the compiler
  // turns into SIMD selects (the signs of s and of the temporal step are data, so branches on them
  // mispredict). False when the frame is not of that kind (response() then runs).
  bool response_run(const detail::StrainFrameState& fr, size_t begin, size_t end) const {
    const WeightParams& p = fr.params;
    if (fr.options.power != 1.0f || (p.bias && p.bias_stride && p.bias_stride != 4)) return false;
    if (fr.channels == 1) return response_run<1>(fr, begin, end), true;
    if (fr.channels == 2) return response_run<2>(fr, begin, end), true;
    return false;
  }
  template <size_t kC>
  void response_run(const detail::StrainFrameState& fr, size_t begin, size_t end) const {
    const WeightParams& p = fr.params;
    const float* __restrict s = x_.point_.data();
    const float* __restrict bias = p.bias;
    float* __restrict out = fr.out;
    const float gs = p.gain_stretch, gc = p.gain_compress;
    if (!fr.smooth) {
      for (size_t i = kC * begin; i < kC * end; ++i)
        out[i] = finish_weight(s[i], gs, gc, bias ? bias[i / kC] : 0.0f);
      return;
    }
    float* __restrict y_state = fr.temporal->y_.data();
    const float attack = fr.attack_blend, release = fr.release_blend;
    const bool first = fr.first;
    for (size_t i = kC * begin; i < kC * end; ++i) {
      float y = (s[i] < 0.0f ? gs : gc) * s[i];
      if (!first) {
        const float prev = y_state[i];
        y = prev + (std::fabs(y) > std::fabs(prev) ? attack : release) * (y - prev);
      }
      y_state[i] = y;
      out[i] = finish_weight(y, 1.0f, 1.0f, bias ? bias[i / kC] : 0.0f);
    }
  }

  // Response, power, temporal and bias for vertex v, every channel, into `out`.
  void response(const detail::StrainFrameState& fr, size_t v) const {
    const WeightParams& p = fr.params;
    const StrainOptions& o = fr.options;
    const bool shaped = o.power != 1.0f || o.temporal();
    const float bias =
        p.bias ? *at(p.bias, p.bias_stride ? p.bias_stride : sizeof(float), uint32_t(v)) : 0.0f;
    for (size_t c = 0; c < fr.channels; ++c) {
      const size_t i = fr.channels * v + c;
      const float s = x_.point_[i];
      if (!shaped) {
        fr.out[i] = finish_weight(s, p.gain_stretch, p.gain_compress, bias);  // compute_weights' finish
        continue;
      }
      float y = (s < 0.0f ? p.gain_stretch : p.gain_compress) * s;
      if (o.power != 1.0f) y = std::copysign(std::pow(std::fabs(y), o.power), y);
      if (fr.smooth) {
        if (!fr.first) {  // temporal_step with the frame's blend factors (begin_strain)
          const float prev = fr.temporal->y_[i];
          y = prev + (std::fabs(y) > std::fabs(prev) ? fr.attack_blend : fr.release_blend) * (y - prev);
        }
        fr.temporal->y_[i] = y;
      }
      fr.out[i] = finish_weight(y, 1.0f, 1.0f, bias);
    }
  }

 private:
  const Topology& t_;
  const StrainTopology& s_;
  const float* deformed_;
  size_t stride_;
  StrainScratch& x_;
};

StrainTasks begin_strain(std::span<float> out, const Topology& topology, const StrainTopology& strain,
                         const float* deformed, size_t stride, const WeightParams& params,
                         const StrainOptions& options, StrainScratch& scratch, TemporalState* temporal,
                         float dt) {
  const size_t C = strain.channels();
  WR_REQUIRE(strain.vertex_count() == topology.vertex_count() && strain.face_count() == topology.face_count(),
             "the strain topology was built for another topology");
  // The tables in the layout's blocks index it: the same blocks, shared groups and their vertices
  // (a topology of the same mesh in another smoothing mode has other groups).
  WR_REQUIRE(strain.blocks_ == topology.layout().blocks.size() &&
                 strain.shared_groups_ + 1 == topology.layout().shared_slot_offsets.size() &&
                 strain.shared_vertex_group_.size() == topology.layout().shared_vertices.size() &&
                 strain.smoothing_ == topology.smoothing(),
             "the strain topology was built for another topology");
  constexpr size_t kArrays = StrainScratch::kBlockArrays;
  WR_REQUIRE(
      scratch.point_.size() == topology.vertex_count() * C &&
          scratch.boundary_.size() == strain.boundary_faces_.size() * scratch.boundary_stride_ &&
          scratch.boundary_stride_ == (strain.measure() == Measure::directional ? 3 : C) &&
          scratch.next_.size() == (strain.measure() == Measure::edge ? strain.edge_lane_rep_.size() : 0) &&
          scratch.block_faces_stride_ >= topology.layout().max_block_faces + FrameLayout::kWindow &&
          scratch.block_sums_stride_ >= topology.layout().max_block_groups &&
          scratch.block_faces_.size() == scratch.threads() * kArrays * scratch.block_faces_stride_ &&
          scratch.block_sums_.size() == scratch.threads() * kArrays * scratch.block_sums_stride_ &&
          scratch.shared_sums_.size() ==
              kArrays * (strain.shared_chunk_offsets_.size() - 1) * FrameLayout::kLanes &&
          scratch.block_skipped_.size() == strain.blocks_,
      "the strain scratch was sized for another topology or measure (build it for this one)");
  WR_REQUIRE(stride % sizeof(float) == 0 && (stride == 0 || stride >= 3 * sizeof(float)),
             "the position stride must be 0 or a multiple of 4 of at least 12 bytes");
  WR_REQUIRE(!options.temporal() || temporal != nullptr, "temporal smoothing needs a TemporalState");
  WR_REQUIRE(options.measure == strain.measure(),
             "options.measure is not the measure the strain topology was built for");
  WR_REQUIRE(out.size() == strain.vertex_count() * C, "out must hold vertex_count() * channels() floats");
  WR_REQUIRE(validate(options).ok(), "the options are out of range (validate() names the problem)");
  StrainTasks tasks;
  detail::StrainFrameState& f = tasks.frame_;
  f = {&topology, &strain, deformed, stride, params, options, &scratch, temporal, dt, out.data(), C};
  if (temporal && !options.temporal()) temporal->reset();  // a frame without smoothing ends the history
  f.plain = options.plain();
  f.smooth = options.temporal() && temporal;
  if (f.smooth && temporal->y_.size() != out.size()) {
    temporal->y_.assign(out.size(), 0.0f);
    temporal->started_ = false;
  }
  f.first = f.smooth && !temporal->started_;
  f.attack_blend = temporal_blend(dt, options.attack);
  f.release_blend = temporal_blend(dt, options.release);
  const size_t V = topology.vertex_count();
  if (f.plain)
    tasks.weights_ = begin_weights(out, {}, topology, deformed, stride, params, scratch.weights_);
  else if (options.measure == Measure::area)
    // The talk's point average, before the response: gains 1, no bias (s_p is in [-1, 1] already).
    tasks.weights_ = begin_weights(std::span<float>(scratch.point_.data(), V), {}, topology, deformed, stride,
                                   {}, scratch.weights_);
  scratch.weight_stats_ = {};
  return tasks;
}

size_t StrainTasks::measure_stages() const {
  if (!frame_.topology) return 0;
  return frame_.plain || frame_.options.measure == Measure::area ? 3 : 2;
}

size_t StrainTasks::stage_count() const {
  if (frame_.plain || measure_stages() == 0) return measure_stages();
  return measure_stages() + 2 * size_t(frame_.options.iterations) + 1;
}

StrainTasks::Pass StrainTasks::pass(size_t stage) const {
  const size_t m = measure_stages();
  if (stage >= stage_count()) return Pass::none;
  if (stage < m) {
    if (frame_.plain || frame_.options.measure == Measure::area)
      return Pass(size_t(Pass::weight_blocks) + stage);
    if (frame_.options.measure == Measure::edge) return stage == 0 ? Pass::edge_groups : Pass::edge_vertices;
    return stage == 0 ? Pass::directional_blocks : Pass::directional_shared;
  }
  if (stage + 1 == stage_count()) return Pass::response;
  return (stage - m) % 2 == 0 ? Pass::iterate_blocks : Pass::iterate_shared;
}

size_t StrainTasks::task_count(size_t stage) const {
  const size_t V = frame_.topology ? frame_.topology->vertex_count() : 0;
  switch (pass(stage)) {
    case Pass::weight_blocks:
      return weights_.block_count();
    case Pass::weight_shared:
      return weights_.shared_count();
    case Pass::weight_finish:
      return 1;
    case Pass::edge_groups:
      return chunks(frame_.strain->edge_rep_.size(), kGroupChunk);
    case Pass::directional_blocks:
    case Pass::iterate_blocks:
      return frame_.strain->blocks_;
    case Pass::directional_shared:
    case Pass::iterate_shared:
      return chunks(frame_.strain->shared_groups_, kGroupChunk);
    case Pass::edge_vertices:
    case Pass::response:
      return chunks(V);
    case Pass::none:
      return 0;
  }
  return 0;
}

void StrainTasks::run(size_t stage, size_t task, unsigned worker) const {
  WR_REQUIRE(task < task_count(stage), "strain task index beyond task_count(stage)");
  const Pass p = pass(stage);
  if (p == Pass::weight_blocks) return weights_.run_block(task, worker);
  if (p == Pass::weight_shared) return weights_.run_shared(task);
  if (p == Pass::weight_finish) {
    frame_.scratch->weight_stats_ = weights_.finish();
    return;
  }
  const StrainFrame frame(frame_);
  const size_t C = frame_.channels, begin = task * kChunk;
  auto each = [&](size_t n, auto&& f) {
    for (size_t i = begin, end = std::min(n, begin + kChunk); i < end; ++i) f(i);
  };
  const size_t V = frame_.topology->vertex_count();
  switch (p) {
    case Pass::edge_groups:
      frame.edge_groups(task, task * kGroupChunk,
                        std::min(frame_.strain->edge_rep_.size(), (task + 1) * kGroupChunk));
      break;
    case Pass::edge_vertices:
      each(V, [&](size_t v) { frame.edge_vertex(v); });
      break;
    case Pass::directional_blocks:
      WR_REQUIRE(worker < frame_.scratch->threads(), "worker index beyond the scratch's threads()");
      frame.directional_block(task, worker);
      break;
    case Pass::directional_shared:
      frame.directional_shared(task * kGroupChunk,
                               std::min(frame_.strain->shared_groups_, (task + 1) * kGroupChunk));
      break;
    case Pass::iterate_blocks:
      WR_REQUIRE(worker < frame_.scratch->threads(), "worker index beyond the scratch's threads()");
      frame.iterate_block(task, worker, C);
      break;
    case Pass::iterate_shared:
      frame.iterate_shared(task * kGroupChunk,
                           std::min(frame_.strain->shared_groups_, (task + 1) * kGroupChunk), C);
      break;
    case Pass::response:
      if (!frame.response_run(frame_, begin, std::min(V, begin + kChunk)))
        each(V, [&](size_t v) { frame.response(frame_, v); });
      break;
    default:
      break;
  }
}

FrameStats StrainTasks::finish() const {
  const detail::StrainFrameState& f = frame_;
  WR_REQUIRE(f.topology != nullptr, "finish() of tasks that begin_strain did not make");
  FrameStats stats;
  if (f.plain || f.options.measure == Measure::area) {
    stats = f.scratch->weight_stats_;
  } else {
    // Every non-finite position is counted. The directional pass reads every used vertex, the edge
    // pass every group's representative, and each says whether it met a non-finite value; without
    // one, only the vertices they do not read can be.
    const size_t step = f.stride ? f.stride : 3 * sizeof(float);
    bool scan = false;
    if (f.options.measure == Measure::directional)
      for (size_t b = 0; b < f.strain->blocks_; ++b) {
        stats.skipped_faces += f.scratch->block_skipped_[b];
        scan |= f.scratch->block_nonfinite_[b] != 0;
      }
    else
      for (unsigned char flag : f.scratch->edge_nonfinite_) scan |= flag != 0;
    if (scan)
      for (size_t v = 0; v < f.topology->vertex_count(); ++v)
        stats.nonfinite_positions += !finite3(at(f.deformed, step, uint32_t(v)));
    else
      for (uint32_t v :
           f.options.measure == Measure::directional ? f.strain->unused_vertices_ : f.strain->edge_unread_)
        stats.nonfinite_positions += !finite3(at(f.deformed, step, v));
  }
  if (f.smooth) f.temporal->started_ = true;
  return stats;
}

FrameStats compute_strain(std::span<float> out, const Topology& topology, const StrainTopology& strain,
                          const float* deformed, size_t stride, const WeightParams& params,
                          const StrainOptions& options, StrainScratch& scratch, TemporalState* temporal,
                          float dt, ThreadPool* pool) {
  WR_REQUIRE(!pool || scratch.threads() >= pool->size(), "the scratch has fewer threads than the pool");
  const StrainTasks tasks =
      begin_strain(out, topology, strain, deformed, stride, params, options, scratch, temporal, dt);
  for (size_t s = 0; s < tasks.stage_count(); ++s) {
    auto task = [&tasks, s](size_t t, unsigned worker) { tasks.run(s, t, worker); };
    if (pool)
      pool->run(tasks.task_count(s), task);
    else
      for (size_t t = 0; t < tasks.task_count(s); ++t) task(t, 0);
  }
  return tasks.finish();
}

}  // namespace wr
