// Preprocessing for dynamic wrinkles: docs/definition.md ("Dynamic wrinkles").
#include "wrinkles/topology.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include <meshoptimizer.h>

#include "area.h"
#include "layout.h"
#include "wrinkles/welding.h"

namespace wr {

Topology::Topology() : layout_(std::make_unique<FrameLayout>()) {}
Topology::~Topology() = default;
Topology::Topology(const Topology& other)
    : layout_(std::make_unique<FrameLayout>(other.layout())),
      vertex_count_(other.vertex_count_),
      point_count_(other.point_count_),
      degenerate_faces_(other.degenerate_faces_),
      ill_conditioned_faces_(other.ill_conditioned_faces_),
      seam_vertices_(other.seam_vertices_),
      smoothing_(other.smoothing_),
      point_ids_(other.point_ids_),
      indices_(other.indices_),
      rest_area_(other.rest_area_),
      corner_angle_(other.corner_angle_),
      point_corner_offsets_(other.point_corner_offsets_),
      point_corners_(other.point_corners_),
      vertex_group_(other.vertex_group_),
      corner_weight_(other.corner_weight_) {}
Topology::Topology(Topology&& other) noexcept = default;
Topology& Topology::operator=(const Topology& other) {
  if (this != &other) *this = Topology(other);
  return *this;
}
Topology& Topology::operator=(Topology&& other) noexcept = default;

const FrameLayout& Topology::layout() const {
  static const FrameLayout empty;  // a moved-from Topology's
  return layout_ ? *layout_ : empty;
}

FrameLayout& Topology::mutable_layout() {
  if (!layout_) layout_ = std::make_unique<FrameLayout>();
  return *layout_;
}

namespace {

struct Vec3 {
  double x, y, z;
};
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double length(Vec3 a) { return std::sqrt(dot(a, a)); }

// The angle between u and v; atan2 is accurate for angles near 0 and pi, where acos is not.
double angle_between(Vec3 u, Vec3 v) { return std::atan2(length(cross(u, v)), dot(u, v)); }

constexpr uint32_t kDefaultBlockFaces = 16384;
constexpr uint32_t kMaxLocal = 65536;  // local ids are 16-bit

}  // namespace

bool ill_conditioned_face(const float* a, const float* b, const float* c) {
  double e[3][3], largest = 0.0;
  for (int k = 0; k < 3; ++k) {
    e[0][k] = double(b[k]) - double(a[k]);
    e[1][k] = double(c[k]) - double(b[k]);
    e[2][k] = double(a[k]) - double(c[k]);
    largest = std::max({largest, std::fabs(double(a[k])), std::fabs(double(b[k])), std::fabs(double(c[k]))});
  }
  auto norm = [](const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
  const double cx = e[0][1] * e[2][2] - e[0][2] * e[2][1], cy = e[0][2] * e[2][0] - e[0][0] * e[2][2],
               cz = e[0][0] * e[2][1] - e[0][1] * e[2][0];
  const double twice_area = std::sqrt(cx * cx + cy * cy + cz * cz);
  const double longest = std::max({norm(e[0]), norm(e[1]), norm(e[2])});
  if (!(longest > 0.0) || !std::isfinite(twice_area)) return false;  // degenerate, handled as such
  return twice_area / longest < std::ldexp(largest, -16);
}

namespace {

// Items 0 .. n-1 grouped by key(item), as a CSR list: the items of key k are
// items[offsets[k] .. offsets[k + 1]), ascending. Items whose key is ~0u are left out.
template <class Key>
void bucket_by(size_t n, size_t key_count, Key key, std::vector<uint32_t>& offsets,
               std::vector<uint32_t>& items) {
  offsets.assign(key_count + 1, 0);
  for (size_t i = 0; i < n; ++i)
    if (const uint32_t k = key(i); k != ~0u) ++offsets[k + 1];
  for (size_t k = 0; k < key_count; ++k) offsets[k + 1] += offsets[k];
  items.resize(offsets.back());
  std::vector<uint32_t> cursor(offsets.begin(), offsets.end() - 1);
  for (size_t i = 0; i < n; ++i)
    if (const uint32_t k = key(i); k != ~0u) items[cursor[k]++] = uint32_t(i);
}

// The untrusted input, checked once (topology.h).
Status check_input(std::span<const uint32_t> indices, size_t vertex_count, const TopologyOptions& options) {
  if (indices.size() % 3 != 0)
    return Status::failure(Result::invalid_argument,
                           "index count " + std::to_string(indices.size()) + " is not a multiple of 3");
  if (vertex_count >= 0xffffffffull || indices.size() / 3 >= 0xffffffffull)
    return Status::failure(Result::too_large, "too many vertices or faces (at most 2^32 - 2)");
  if (!(options.weld_epsilon >= 0.0f) || !std::isfinite(options.weld_epsilon))
    return Status::failure(Result::invalid_argument, "weld epsilon must be finite and >= 0");
  for (size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= vertex_count)
      return Status::failure(Result::invalid_argument, "index out of range: indices[" + std::to_string(i) +
                                                           "] = " + std::to_string(indices[i]) + " (" +
                                                           std::to_string(vertex_count) + " vertices)");
  return {};
}

// What the stages of build_topology share: the input, and the groups once they are known.
struct Build {
  Topology& out;
  FrameLayout& L;
  std::span<const uint32_t> indices;
  const char* rest_positions;
  size_t stride, vertex_count, face_count;
  bool by_point;  // groups are points (angle, uniform), else vertices (none, vertex-index)
  size_t group_count;
  // filled by cut_blocks
  std::vector<std::pair<uint32_t, uint32_t>> ranges;  // face ranges of the blocks
  std::vector<unsigned char> shared;                  // per group
  std::vector<uint32_t> shared_index;                 // per group: its index among the shared, or ~0u

  const float* rest(uint32_t v) const { return reinterpret_cast<const float*>(rest_positions + v * stride); }
  uint32_t group_of(uint32_t v) const { return by_point ? point_ids()[v] : v; }
  std::span<const uint32_t> point_ids() const { return out.point_ids(); }
  // The caller's corner at internal corner 3i + c (the kernel may run its faces in another order).
  size_t corner_at(size_t k) const { return 3 * size_t(L.face_of(uint32_t(k / 3))) + k % 3; }
  uint32_t vertex_at(size_t k) const { return indices[corner_at(k)]; }
};

constexpr double kFloatMin = double(std::numeric_limits<float>::min());

}  // namespace

// ---- points, rest areas and corner angles (double precision, stored as float) ------------------
void Topology::build_rest_geometry(const float* rest_positions, size_t stride, float weld_epsilon) {
  const size_t F = indices_.size() / 3;
  point_ids_.resize(vertex_count_);
  point_count_ = weld_points(point_ids_.data(), rest_positions, vertex_count_, stride, weld_epsilon);
  std::vector<uint32_t> vertices_of_point(point_count_, 0);
  for (uint32_t p : point_ids_) ++vertices_of_point[p];
  for (uint32_t p : point_ids_) seam_vertices_ += vertices_of_point[p] > 1;

  auto rest = [&](uint32_t v) {
    return reinterpret_cast<const float*>(reinterpret_cast<const char*>(rest_positions) + v * stride);
  };
  auto point = [&](uint32_t v) { return Vec3{rest(v)[0], rest(v)[1], rest(v)[2]}; };
  rest_area_.assign(F, 0.0f);
  corner_angle_.assign(3 * F, 0.0f);
  mutable_layout().rest_twice_area.assign(F, 0.0f);
  mutable_layout().inv_rest_twice_area.assign(F, 0.0f);
  for (size_t f = 0; f < F; ++f) {
    const uint32_t i0 = indices_[3 * f], i1 = indices_[3 * f + 1], i2 = indices_[3 * f + 2];
    const Vec3 a = point(i0), b = point(i1), c = point(i2);
    const double twice_area = length(cross(b - a, c - a));
    // The per-frame kernel's own float formula (area.h), so the rest pose gives exactly 0.
    float kernel_twice_area = 0.0f;
    const bool finite = detail::twice_area(rest(i0), rest(i1), rest(i2), kernel_twice_area);
    // Degenerate: a non-finite area, or one below float's smallest normal number (zero included).
    if (!(finite && std::isfinite(twice_area) && std::isfinite(kernel_twice_area) &&
          0.5 * twice_area >= kFloatMin)) {
      ++degenerate_faces_;
      continue;
    }
    // Ill-conditioned (docs/definition.md): a sliver whose height is below 2^-16 of its largest
    // coordinate has an area that is mostly float rounding; it contributes nothing, like a degenerate one.
    if (ill_conditioned_face(rest(i0), rest(i1), rest(i2))) {
      ++ill_conditioned_faces_;
      continue;
    }
    rest_area_[f] = float(0.5 * twice_area);
    mutable_layout().rest_twice_area[f] = kernel_twice_area;
    mutable_layout().inv_rest_twice_area[f] = 1.0f / kernel_twice_area;
    corner_angle_[3 * f + 0] = float(angle_between(b - a, c - a));
    corner_angle_[3 * f + 1] = float(angle_between(c - b, a - b));
    corner_angle_[3 * f + 2] = float(angle_between(a - c, b - c));
  }
  build_point_corners();
}

void Topology::build_point_corners() {
  bucket_by(
      indices_.size(), point_count_, [&](size_t k) { return point_ids_[indices_[k]]; }, point_corner_offsets_,
      point_corners_);
}

// ---- groups and normalised corner weights ----------------------------------------------------
void Topology::build_corner_weights() {
  const size_t F = face_count(), V = vertex_count_;
  const bool by_point = smoothing_ == Smoothing::angle || smoothing_ == Smoothing::uniform;
  vertex_group_.resize(V);
  for (size_t v = 0; v < V; ++v) vertex_group_[v] = by_point ? point_ids_[v] : uint32_t(v);
  std::vector<double> raw(3 * F, 0.0);
  std::vector<unsigned char> vertex_has_face(smoothing_ == Smoothing::none ? V : 0, 0);
  for (size_t f = 0; f < F; ++f) {
    if (mutable_layout().rest_twice_area[f] == 0.0f) continue;
    for (int c = 0; c < 3; ++c) {
      const size_t k = 3 * f + c;
      switch (smoothing_) {
        case Smoothing::angle:
        case Smoothing::vertex_index:
          raw[k] = corner_angle_[k];
          break;
        case Smoothing::uniform:
          raw[k] = 1.0;
          break;
        case Smoothing::none:  // the first non-degenerate face of each vertex carries it alone
          if (!vertex_has_face[indices_[k]]) raw[k] = 1.0, vertex_has_face[indices_[k]] = 1;
          break;
      }
    }
  }
  std::vector<double> total(by_point ? point_count_ : V, 0.0);
  for (size_t k = 0; k < raw.size(); ++k) total[vertex_group_[indices_[k]]] += raw[k];
  corner_weight_.resize(3 * F);
  for (size_t k = 0; k < raw.size(); ++k) {
    const double t = total[vertex_group_[indices_[k]]];
    corner_weight_[k] = t > 0.0 ? float(raw[k] / t) : 0.0f;
  }
}

namespace {

// ---- the kernel's face order ---------------------------------------------------------------
// The caller's order when it is already local: cut into blocks, its blocks touch few vertices more
// than once (at most 1.5 local vertices per used vertex; a generated grid or an exporter's strip
// order gives about 1.05). Otherwise (a shuffled or unoptimised export: about 3) the faces are
// sorted by their rest centroid along meshoptimizer's space-filling curve, so that each block is a
// compact patch however the caller ordered them. Measured in docs/architecture.md.
double local_vertices_per_used_vertex(const Build& b, uint32_t block_faces) {
  std::vector<uint32_t> last_block(b.vertex_count, ~0u);
  size_t local = 0, used = 0;
  for (size_t f = 0; f < b.face_count; ++f)
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = b.indices[3 * f + c], block = uint32_t(f / block_faces);
      used += last_block[v] == ~0u;
      local += last_block[v] != block;
      last_block[v] = block;
    }
  return double(local) / double(std::max<size_t>(used, 1));
}

void choose_face_order(Build& b, uint32_t block_faces) {
  if (b.face_count <= block_faces || local_vertices_per_used_vertex(b, block_faces) <= 1.5) return;
  const size_t F = b.face_count;
  std::vector<float> centroids(3 * F, 0.0f);
  for (size_t f = 0; f < F; ++f)
    for (int k = 0; k < 3; ++k) {
      const float c =
          (b.rest(b.indices[3 * f])[k] + b.rest(b.indices[3 * f + 1])[k] + b.rest(b.indices[3 * f + 2])[k]) /
          3.0f;
      centroids[3 * f + k] = std::isfinite(c) ? c : 0.0f;
    }
  std::vector<uint32_t> remap(F);
  meshopt_spatialSortRemap(remap.data(), centroids.data(), F, 3 * sizeof(float));
  FrameLayout& L = b.L;
  L.face_order.resize(F);
  for (size_t f = 0; f < F; ++f) L.face_order[remap[f]] = uint32_t(f);
}

// The per-face rest data from the caller's face order into the kernel's (face_order).
void order_rest_faces(FrameLayout& L) {
  if (L.face_order.empty()) return;
  const size_t F = L.face_order.size();
  std::vector<float> area(F), inverse(F);
  for (size_t i = 0; i < F; ++i) {
    area[i] = L.rest_twice_area[L.face_order[i]];
    inverse[i] = L.inv_rest_twice_area[L.face_order[i]];
  }
  L.rest_twice_area.swap(area);
  L.inv_rest_twice_area.swap(inverse);
}

// ---- blocks: cut the faces, then find which groups straddle blocks ------------------------
// A group is owned when exactly one block touches it and every vertex of it is used by a face; the
// others are shared, each with one partial-sum slot per block that touches it.
void cut_blocks(Build& b, uint32_t block_faces) {
  std::vector<uint32_t> vertex_block(b.vertex_count, ~0u), group_block(b.group_count, ~0u);
  std::vector<uint32_t> group_blocks(b.group_count, 0);  // how many blocks touch the group
  std::vector<unsigned char> vertex_used(b.vertex_count, 0);
  for (size_t f = 0; f < b.face_count;) {
    const uint32_t block = uint32_t(b.ranges.size()), begin = uint32_t(f);
    uint32_t vertices = 0, groups = 0;
    // A face brings at most 3 new local vertices and groups; keep both within 16-bit ids.
    for (;
         f < b.face_count && f - begin < block_faces && vertices + 3 <= kMaxLocal && groups + 3 <= kMaxLocal;
         ++f)
      for (int c = 0; c < 3; ++c) {
        const uint32_t v = b.vertex_at(3 * f + c), g = b.group_of(v);
        vertex_used[v] = 1;
        if (vertex_block[v] != block) {
          vertex_block[v] = block;
          ++vertices;
        }
        if (group_block[g] != block) {
          group_block[g] = block;
          ++groups;
          ++group_blocks[g];
        }
      }
    b.ranges.push_back({begin, uint32_t(f)});
  }
  b.shared.assign(b.group_count, 0);
  for (size_t g = 0; g < b.group_count; ++g) b.shared[g] = group_blocks[g] != 1;
  for (size_t v = 0; v < b.vertex_count; ++v)
    if (!vertex_used[v]) b.shared[b.group_of(uint32_t(v))] = 1;
  b.shared_index.assign(b.group_count, ~0u);
  FrameLayout& L = b.L;
  L.shared_slot_offsets.assign(1, 0);
  for (size_t g = 0; g < b.group_count; ++g) {
    if (!b.shared[g]) continue;
    b.shared_index[g] = uint32_t(L.shared_slot_offsets.size() - 1);
    L.shared_slot_offsets.push_back(L.shared_slot_offsets.back() + group_blocks[g]);
  }
  L.shared_slots.resize(L.shared_slot_offsets.back());
}

// Per-block scratch, reused from block to block.
struct BlockScratch {
  std::vector<uint32_t> vertex_block, group_block, group_local, slot_cursor;
  std::vector<uint32_t> groups, vertices, corner_start, entries;
};

// The block's groups and vertices in order of first use, owned groups first. Local vertices: first
// one per owned group, in owned-group order (so local vertex i < owned_groups is of local group i and
// the finish reads the sums in order), then the other owned vertices (seam twins), then the vertices
// of shared groups.
void local_ids(const Build& b, uint32_t index, uint32_t face_begin, uint32_t face_end, BlockScratch& s) {
  s.groups.clear();
  s.vertices.clear();
  for (size_t k = 3 * size_t(face_begin); k < 3 * size_t(face_end); ++k) {
    const uint32_t v = b.vertex_at(k), g = b.group_of(v);
    if (s.group_block[g] != index) {
      s.group_block[g] = index;
      s.groups.push_back(g);
    }
    if (s.vertex_block[v] != index) {
      s.vertex_block[v] = index;
      s.vertices.push_back(v);
    }
  }
  std::stable_partition(s.groups.begin(), s.groups.end(), [&](uint32_t g) { return !b.shared[g]; });
  for (uint32_t i = 0; i < s.groups.size(); ++i) s.group_local[s.groups[i]] = i;
  std::vector<uint32_t> first(s.groups.size(), ~0u), rest_owned, rest_shared;
  for (uint32_t v : s.vertices) {
    const uint32_t g = b.group_of(v), lg = s.group_local[g];
    if (b.shared[g])
      rest_shared.push_back(v);
    else if (first[lg] == ~0u)
      first[lg] = v;
    else
      rest_owned.push_back(v);
  }
  s.vertices.clear();
  for (uint32_t v : first)
    if (v != ~0u) s.vertices.push_back(v);
  s.vertices.insert(s.vertices.end(), rest_owned.begin(), rest_owned.end());
  s.vertices.insert(s.vertices.end(), rest_shared.begin(), rest_shared.end());
}

// The block's gather table. Corners of each local group (internal corner ids), leaving out those that
// weigh nothing, in the caller's corner order (the sum then runs in the order the GPU's gather uses);
// then ELL: 8 groups a chunk, [k][lane], padded with (face 0, weight 0).
void gather_table(const Build& b, uint32_t face_begin, uint32_t face_end, BlockScratch& s) {
  const std::span<const float> weight = b.out.corner_weights();
  const size_t first_corner = 3 * size_t(face_begin), corners = 3 * size_t(face_end - face_begin);
  auto local_group = [&](size_t i) {
    const size_t k = first_corner + i;
    return weight[b.corner_at(k)] != 0.0f ? s.group_local[b.group_of(b.vertex_at(k))] : ~0u;
  };
  bucket_by(corners, s.groups.size(), local_group, s.corner_start, s.entries);
  for (uint32_t& e : s.entries) e += uint32_t(first_corner);
  if (!b.L.face_order.empty())
    for (size_t g = 0; g < s.groups.size(); ++g)
      std::sort(s.entries.begin() + s.corner_start[g], s.entries.begin() + s.corner_start[g + 1],
                [&](uint32_t x, uint32_t y) { return b.corner_at(x) < b.corner_at(y); });
  FrameLayout& L = b.L;
  for (uint32_t first = 0; first < s.groups.size(); first += FrameLayout::kLanes) {
    const uint32_t lanes = std::min<uint32_t>(FrameLayout::kLanes, uint32_t(s.groups.size()) - first);
    uint32_t width = 0;
    for (uint32_t l = 0; l < lanes; ++l)
      width = std::max(width, s.corner_start[first + l + 1] - s.corner_start[first + l]);
    auto count = [&](uint32_t g) { return s.corner_start[g + 1] - s.corner_start[g]; };
    for (uint32_t k = 0; k < width; ++k) {
      // Padding (weight 0) reads the face of the row's first real entry (k < width, so there is
      // one), so it never widens the row's window (derive_fast_paths) and every kernel reads the same s.
      uint32_t pad = first;
      while (count(pad) <= k) ++pad;
      for (uint32_t l = 0; l < FrameLayout::kLanes; ++l) {
        const uint32_t g = first + l;
        const bool real = l < lanes && k < count(g);
        const uint32_t corner = s.entries[s.corner_start[real ? g : pad] + k];
        L.ell_face.push_back(uint16_t(corner / 3 - face_begin));
        L.ell_weight.push_back(real ? weight[b.corner_at(corner)] : 0.0f);
      }
    }
    L.ell_offsets.push_back(uint32_t(L.ell_face.size()));
  }
}

// ---- per block: local ids (owned first), SoA corners, the ELL gather table ---------------------
void build_block(const Build& b, uint32_t face_begin, uint32_t face_end, BlockScratch& s) {
  FrameLayout& L = b.L;
  const uint32_t index = uint32_t(L.blocks.size());
  FrameLayout::Block block{};
  block.face_begin = face_begin;
  block.face_end = face_end;
  block.vertex_begin = uint32_t(L.local_vertex.size());
  block.chunk_begin = uint32_t(L.ell_offsets.size() - 1);
  block.slot_begin = uint32_t(L.slot_count);
  local_ids(b, index, face_begin, face_end, s);
  block.group_count = uint32_t(s.groups.size());
  block.owned_groups =
      uint32_t(std::count_if(s.groups.begin(), s.groups.end(), [&](uint32_t g) { return !b.shared[g]; }));
  block.vertex_count = uint32_t(s.vertices.size());
  block.owned_vertices = uint32_t(std::count_if(s.vertices.begin(), s.vertices.end(),
                                                [&](uint32_t v) { return !b.shared[b.group_of(v)]; }));
  for (uint32_t i = 0; i < s.groups.size(); ++i)
    if (const uint32_t g = s.groups[i]; b.shared[g])
      L.shared_slots[s.slot_cursor[b.shared_index[g]]++] = uint32_t(L.slot_count++);
  for (uint32_t v : s.vertices) {
    L.local_vertex.push_back(v);
    L.local_vertex_group.push_back(uint16_t(s.group_local[b.group_of(v)]));
  }
  const uint32_t n = face_end - face_begin;
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t c = 0; c < 3; ++c)
      L.corner_vertex[3 * size_t(face_begin) + c * n + i] = b.vertex_at(3 * (size_t(face_begin) + i) + c);
  gather_table(b, face_begin, face_end, s);
  L.max_block_faces = std::max<size_t>(L.max_block_faces, n);
  L.max_block_vertices = std::max<size_t>(L.max_block_vertices, block.vertex_count);
  L.max_block_groups = std::max<size_t>(L.max_block_groups, block.group_count);
  L.blocks.push_back(block);
}

void build_blocks(Build& b) {
  FrameLayout& L = b.L;
  L.corner_vertex.resize(3 * b.face_count);
  L.ell_offsets.assign(1, 0);
  BlockScratch s;
  s.vertex_block.assign(b.vertex_count, ~0u);
  s.group_block.assign(b.group_count, ~0u);
  s.group_local.resize(b.group_count);
  s.slot_cursor.assign(L.shared_slot_offsets.begin(), L.shared_slot_offsets.end() - 1);
  for (const auto& [face_begin, face_end] : b.ranges) build_block(b, face_begin, face_end, s);
  // Shared groups' vertices (all of them, used or not).
  bucket_by(
      b.vertex_count, L.shared_slot_offsets.size() - 1,
      [&](size_t v) { return b.shared_index[b.group_of(uint32_t(v))]; }, L.shared_vertex_offsets,
      L.shared_vertices);
}

}  // namespace

Status build_topology(Topology& out, std::span<const uint32_t> indices, const float* rest_positions,
                      size_t vertex_count, size_t stride, const TopologyOptions& options) {
  out = Topology{};
  if (Status s = check_input(indices, vertex_count, options); !s) return s;
  assert(stride % sizeof(float) == 0);
  if (stride == 0) stride = 3 * sizeof(float);
  out.vertex_count_ = vertex_count;
  out.smoothing_ = options.smoothing;
  out.indices_.assign(indices.begin(), indices.end());
  out.build_rest_geometry(rest_positions, stride, options.weld_epsilon);
  out.build_corner_weights();
  out.build_layout(rest_positions, stride,
                   std::min(options.block_faces ? options.block_faces : kDefaultBlockFaces, kMaxLocal));
  return {};
}

// The kernel's layout from the rest geometry (in the caller's face order). With rest positions the
// face order is chosen here; without (a cooked topology), layout_->face_order is the one given.
void Topology::build_layout(const float* rest_positions, size_t stride, uint32_t block_faces) {
  const bool by_point = smoothing_ == Smoothing::angle || smoothing_ == Smoothing::uniform;
  Build b{*this,
          mutable_layout(),
          indices_,
          reinterpret_cast<const char*>(rest_positions),
          stride,
          vertex_count_,
          indices_.size() / 3,
          by_point,
          by_point ? point_count_ : vertex_count_,
          {},
          {},
          {}};
  if (rest_positions) choose_face_order(b, block_faces);
  order_rest_faces(mutable_layout());
  cut_blocks(b, block_faces);
  build_blocks(b);
  detail::derive_fast_paths(mutable_layout());
}

namespace detail {

// The gather's windows and the narrow blocks' 16-bit corners (FrameLayout). A block takes the
// windowed gather when at least 3 in 4 of its rows have a window: on a shuffled
// mesh few do, and checking each row then costs more than it saves (measured in
// docs/architecture.md).
void derive_fast_paths(FrameLayout& L) {
  const size_t rows = L.ell_face.size() / FrameLayout::kLanes;
  L.ell_window_base.assign(rows, FrameLayout::kNoWindow);
  L.ell_window_offset.assign(L.ell_face.size(), 0);
  L.windowed_block.assign(L.blocks.size(), 0);
  for (size_t b = 0; b < L.blocks.size(); ++b) {
    const FrameLayout::Block& block = L.blocks[b];
    const size_t chunks = (block.group_count + FrameLayout::kLanes - 1) / FrameLayout::kLanes;
    const size_t first_row = L.ell_offsets[block.chunk_begin] / FrameLayout::kLanes;
    const size_t end_row = L.ell_offsets[block.chunk_begin + chunks] / FrameLayout::kLanes;
    size_t windowed = 0;
    for (size_t r = first_row; r < end_row; ++r) {
      const uint16_t* face = L.ell_face.data() + r * FrameLayout::kLanes;
      const auto [lo, hi] = std::minmax_element(face, face + FrameLayout::kLanes);
      if (uint32_t(*hi - *lo) >= FrameLayout::kWindow) continue;
      L.ell_window_base[r] = *lo;
      for (uint32_t l = 0; l < FrameLayout::kLanes; ++l)
        L.ell_window_offset[r * FrameLayout::kLanes + l] = uint8_t(face[l] - *lo);
      ++windowed;
    }
    L.windowed_block[b] = 4 * windowed >= 3 * (end_row - first_row);
  }
  L.block_vertex_base.assign(L.blocks.size(), FrameLayout::kWideBlock);
  L.corner_offset.assign(L.corner_vertex.size(), 0);
  for (size_t b = 0; b < L.blocks.size(); ++b) {
    const size_t first = 3 * size_t(L.blocks[b].face_begin), end = 3 * size_t(L.blocks[b].face_end);
    if (first == end) continue;
    const auto [lo, hi] = std::minmax_element(L.corner_vertex.begin() + first, L.corner_vertex.begin() + end);
    if (*hi - *lo > 0xffff) continue;
    L.block_vertex_base[b] = *lo;
    for (size_t k = first; k < end; ++k) L.corner_offset[k] = uint16_t(L.corner_vertex[k] - *lo);
  }
  L.narrow_finish.assign(L.blocks.size(), 0);
  L.local_vertex_offset.assign(L.local_vertex.size(), 0);
  for (size_t b = 0; b < L.blocks.size(); ++b) {
    const uint32_t base = L.block_vertex_base[b];
    if (base == FrameLayout::kWideBlock) continue;
    const uint32_t* v = L.local_vertex.data() + L.blocks[b].vertex_begin;
    const uint32_t n = L.blocks[b].owned_vertices;
    if (!std::all_of(v, v + n, [&](uint32_t x) { return x >= base && x - base <= 0xffff; })) continue;
    L.narrow_finish[b] = 1;
    for (uint32_t i = 0; i < n; ++i)
      L.local_vertex_offset[L.blocks[b].vertex_begin + i] = uint16_t(v[i] - base);
  }
  derive_compact(L);
}

// The compact precision's tables (FrameLayout): 16-bit corner weights, and each face's inverse rest
// twice-area as a 16-bit code under its batch's exponent. In double, so every rounding is the one
// the definition names (the weight's to the nearest 1/65535, the inverse's to 13 significant bits).
void derive_compact(FrameLayout& L) {
  L.ell_weight16.resize(L.ell_weight.size());
  for (size_t e = 0; e < L.ell_weight.size(); ++e) L.ell_weight16[e] = compact_weight_code(L.ell_weight[e]);
  L.compact_inverse.assign(L.rest_twice_area.size(), 0);
  L.compact_batch_begin.assign(L.blocks.size(), 0);
  size_t batches = 0;
  for (size_t b = 0; b < L.blocks.size(); ++b) {
    L.compact_batch_begin[b] = uint32_t(batches);
    const size_t n = L.blocks[b].face_end - L.blocks[b].face_begin;
    batches += (n + FrameLayout::kCompactBatch - 1) / FrameLayout::kCompactBatch;
  }
  L.compact_exponent.assign(batches, 127);
  // inv rounded to 13 significant bits, as m 2^x with m in [4096, 8192) (m = 8192 carries into x).
  auto round13 = [](float inv, int& x) {
    int e = 0;
    const double f = std::frexp(double(inv), &e);  // inv = f 2^e, f in [0.5, 1)
    long m = std::lround(std::ldexp(f, 13));
    x = e - 13;
    if (m == 8192) m = 4096, ++x;
    return m;
  };
  for (size_t b = 0; b < L.blocks.size(); ++b) {
    const FrameLayout::Block& block = L.blocks[b];
    for (uint32_t f0 = block.face_begin; f0 < block.face_end; f0 += FrameLayout::kCompactBatch) {
      const uint32_t f1 = std::min(block.face_end, f0 + FrameLayout::kCompactBatch);
      int top = std::numeric_limits<int>::min();
      for (uint32_t f = f0; f < f1; ++f)
        if (const float inv = L.inv_rest_twice_area[f]; inv != 0.0f) {
          int x = 0;
          round13(inv, x);
          top = std::max(top, x);
        }
      if (top == std::numeric_limits<int>::min()) continue;  // no face of the batch contributes
      // The batch's biased exponent E: its largest rounded inverse is 2^(E - 127) (m / 4096). E - 15 + k
      // must stay a normal float's exponent: an inverse below 2^-111 (an area beyond 2^111) is out of range.
      const int E = std::clamp(top + 12 + 127, 16, 254);
      L.compact_exponent[L.compact_batch_begin[b] + (f0 - block.face_begin) / FrameLayout::kCompactBatch] =
          uint8_t(E);
      for (uint32_t f = f0; f < f1; ++f) {
        const float inv = L.inv_rest_twice_area[f];
        if (inv == 0.0f) continue;
        int x = 0;
        long m = round13(inv, x);
        int k = 15 - (E - 127 - (x + 12));  // 15 at the batch's exponent, 1 at 14 binades below it
        if (k < 1) continue;                // 2^15 or more below its batch's: contributes nothing (code 0)
        if (k > 15) k = 15, m = 8191;       // only when E saturated
        L.compact_inverse[f] = uint16_t(k << 12 | (m - 4096));
      }
    }
  }
}

}  // namespace detail

void group_corners(const Topology& topology, std::vector<uint32_t>& offsets, std::vector<uint32_t>& corners) {
  const std::span<const uint32_t> group = topology.vertex_groups(), indices = topology.indices();
  bucket_by(
      indices.size(), topology.vertex_count(), [&](size_t k) { return group[indices[k]]; }, offsets, corners);
}

}  // namespace wr
