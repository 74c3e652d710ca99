// Preprocessing for dynamic wrinkles: SPEC.md section 3 ("Preprocess once per mesh").
#include "wrinkles/topology.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include <meshoptimizer.h>

#include "area.h"
#include "wrinkles/welding.h"

namespace wr {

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

Status build_topology(Topology& out, std::span<const uint32_t> indices, const float* rest_positions,
                      size_t vertex_count, size_t stride, const TopologyOptions& options) {
  out = Topology{};
  if (indices.size() % 3 != 0)
    return Status::failure(Result::invalid_argument, "index count " + std::to_string(indices.size()) + " is not a multiple of 3");
  if (vertex_count >= 0xffffffffull || indices.size() / 3 >= 0xffffffffull)
    return Status::failure(Result::too_large, "too many vertices or faces (at most 2^32 - 2)");
  if (!(options.weld_epsilon >= 0.0f) || !std::isfinite(options.weld_epsilon))
    return Status::failure(Result::invalid_argument, "weld epsilon must be finite and >= 0");
  for (size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= vertex_count)
      return Status::failure(Result::invalid_argument, "index out of range: indices[" + std::to_string(i) + "] = " +
                                                           std::to_string(indices[i]) + " (" + std::to_string(vertex_count) + " vertices)");
  assert(stride % sizeof(float) == 0);
  if (stride == 0) stride = 3 * sizeof(float);

  const size_t face_count = indices.size() / 3;
  out.vertex_count_ = vertex_count;
  out.smoothing_ = options.smoothing;
  out.indices_.assign(indices.begin(), indices.end());

  // ---- points -------------------------------------------------------------------------------
  out.point_ids_.resize(vertex_count);
  out.point_count_ = weld_points(out.point_ids_.data(), rest_positions, vertex_count, stride,
                                 options.weld_epsilon);
  std::vector<uint32_t> vertices_of_point(out.point_count_, 0);
  for (uint32_t p : out.point_ids_) ++vertices_of_point[p];
  for (uint32_t p : out.point_ids_) out.seam_vertices_ += vertices_of_point[p] > 1;

  // ---- rest areas and corner angles (double precision, stored as float) -----------------------
  auto rest = [&](uint32_t v) {
    const float* p = reinterpret_cast<const float*>(reinterpret_cast<const char*>(rest_positions) + v * stride);
    return Vec3{p[0], p[1], p[2]};
  };
  out.rest_area_.assign(face_count, 0.0f);
  out.corner_angle_.assign(3 * face_count, 0.0f);
  FrameLayout& L = out.layout_;
  L.rest_twice_area.assign(face_count, 0.0f);
  L.inv_rest_twice_area.assign(face_count, 0.0f);
  auto rest_ptr = [&](uint32_t v) {
    return reinterpret_cast<const float*>(reinterpret_cast<const char*>(rest_positions) + v * stride);
  };
  for (size_t f = 0; f < face_count; ++f) {
    const uint32_t i0 = indices[3 * f], i1 = indices[3 * f + 1], i2 = indices[3 * f + 2];
    const Vec3 a = rest(i0), b = rest(i1), c = rest(i2);
    const double twice_area = length(cross(b - a, c - a));
    // The per-frame kernel's own float formula (area.h), so the rest pose gives exactly 0.
    float kernel_twice_area = 0.0f;
    const bool finite = detail::twice_area(rest_ptr(i0), rest_ptr(i1), rest_ptr(i2), kernel_twice_area);
    // Degenerate: a non-finite area, or one below float's smallest normal number (zero included).
    const bool valid = finite && std::isfinite(twice_area) && std::isfinite(kernel_twice_area) &&
                       0.5 * twice_area >= double(std::numeric_limits<float>::min());
    if (!valid) {
      ++out.degenerate_faces_;
      continue;
    }
    // Ill-conditioned (SPEC.md section 3): a sliver whose height is below 2^-16 of its largest
    // coordinate has an area that is mostly float rounding; it contributes nothing, like a degenerate one.
    if (ill_conditioned_face(rest_ptr(i0), rest_ptr(i1), rest_ptr(i2))) {
      ++out.ill_conditioned_faces_;
      continue;
    }
    out.rest_area_[f] = float(0.5 * twice_area);
    L.rest_twice_area[f] = kernel_twice_area;
    L.inv_rest_twice_area[f] = 1.0f / kernel_twice_area;
    out.corner_angle_[3 * f + 0] = float(angle_between(b - a, c - a));
    out.corner_angle_[3 * f + 1] = float(angle_between(c - b, a - b));
    out.corner_angle_[3 * f + 2] = float(angle_between(a - c, b - c));
  }

  // ---- point -> corners (CSR, every corner) ------------------------------------------------------
  out.point_corner_offsets_.assign(out.point_count_ + 1, 0);
  for (uint32_t v : indices) ++out.point_corner_offsets_[out.point_ids_[v] + 1];
  for (size_t p = 0; p < out.point_count_; ++p) out.point_corner_offsets_[p + 1] += out.point_corner_offsets_[p];
  out.point_corners_.resize(indices.size());
  {
    std::vector<uint32_t> cursor(out.point_corner_offsets_.begin(), out.point_corner_offsets_.end() - 1);
    for (size_t k = 0; k < indices.size(); ++k) out.point_corners_[cursor[out.point_ids_[indices[k]]]++] = uint32_t(k);
  }

  // ---- groups and normalised corner weights ----------------------------------------------------
  const bool by_point = options.smoothing == Smoothing::angle || options.smoothing == Smoothing::uniform;
  const size_t group_count = by_point ? out.point_count_ : vertex_count;
  auto group_of = [&](uint32_t v) { return by_point ? out.point_ids_[v] : v; };
  std::vector<double> raw(3 * face_count, 0.0);
  std::vector<unsigned char> vertex_has_face(options.smoothing == Smoothing::none ? vertex_count : 0, 0);
  for (size_t f = 0; f < face_count; ++f) {
    if (L.rest_twice_area[f] == 0.0f) continue;
    for (int c = 0; c < 3; ++c) {
      const size_t k = 3 * f + c;
      switch (options.smoothing) {
        case Smoothing::angle:
        case Smoothing::vertex_index: raw[k] = out.corner_angle_[k]; break;
        case Smoothing::uniform: raw[k] = 1.0; break;
        case Smoothing::none:  // the first non-degenerate face of each vertex carries it alone
          if (!vertex_has_face[indices[k]]) raw[k] = 1.0, vertex_has_face[indices[k]] = 1;
          break;
      }
    }
  }
  std::vector<double> total(group_count, 0.0);
  for (size_t k = 0; k < raw.size(); ++k) total[group_of(indices[k])] += raw[k];
  std::vector<float> corner_weight(3 * face_count);
  for (size_t k = 0; k < raw.size(); ++k) {
    const double t = total[group_of(indices[k])];
    corner_weight[k] = t > 0.0 ? float(raw[k] / t) : 0.0f;
  }
  out.vertex_group_.resize(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) out.vertex_group_[v] = group_of(uint32_t(v));
  out.corner_weight_ = corner_weight;

  // ---- the kernel's face order ---------------------------------------------------------------
  // The caller's order when it is already local: cut into blocks, its blocks touch few vertices more
  // than once (at most 1.5 local vertices per used vertex; a generated grid or an exporter's strip
  // order gives about 1.05). Otherwise (a shuffled or unoptimised export: about 3) the faces are
  // sorted by their rest centroid along meshoptimizer's space-filling curve, so that each block is a
  // compact patch however the caller ordered them. Measured in docs/architecture.md.
  const uint32_t block_faces = std::min(options.block_faces ? options.block_faces : kDefaultBlockFaces, kMaxLocal);
  auto local_vertices_in_caller_order = [&] {
    std::vector<uint32_t> last_block(vertex_count, ~0u);
    size_t local = 0, used = 0;
    for (size_t f = 0; f < face_count; ++f)
      for (int c = 0; c < 3; ++c) {
        const uint32_t v = indices[3 * f + c], b = uint32_t(f / block_faces);
        used += last_block[v] == ~0u;
        local += last_block[v] != b;
        last_block[v] = b;
      }
    return double(local) / double(std::max<size_t>(used, 1));
  };
  if (face_count > block_faces && local_vertices_in_caller_order() > 1.5) {
    std::vector<float> centroids(3 * face_count, 0.0f);
    for (size_t f = 0; f < face_count; ++f)
      for (int k = 0; k < 3; ++k) {
        const float c = (rest_ptr(indices[3 * f])[k] + rest_ptr(indices[3 * f + 1])[k] + rest_ptr(indices[3 * f + 2])[k]) / 3.0f;
        centroids[3 * f + k] = std::isfinite(c) ? c : 0.0f;
      }
    std::vector<uint32_t> remap(face_count);
    meshopt_spatialSortRemap(remap.data(), centroids.data(), face_count, 3 * sizeof(float));
    L.face_order.resize(face_count);
    for (size_t f = 0; f < face_count; ++f) L.face_order[remap[f]] = uint32_t(f);
    std::vector<float> area(face_count), inverse(face_count);
    for (size_t i = 0; i < face_count; ++i)
      area[i] = L.rest_twice_area[L.face_order[i]], inverse[i] = L.inv_rest_twice_area[L.face_order[i]];
    L.rest_twice_area.swap(area), L.inv_rest_twice_area.swap(inverse);
  }
  // The caller's corner at internal corner 3i + c.
  auto corner_at = [&L](size_t k) { return 3 * size_t(L.face_of(k / 3)) + k % 3; };

  // ---- blocks: cut the faces, then find which groups straddle blocks ------------------------
  std::vector<uint32_t> vertex_block(vertex_count, ~0u), group_block(group_count, ~0u);
  std::vector<uint32_t> group_blocks(group_count, 0);  // how many blocks touch the group
  std::vector<unsigned char> vertex_used(vertex_count, 0);
  std::vector<std::pair<uint32_t, uint32_t>> ranges;
  for (size_t f = 0; f < face_count;) {
    const uint32_t b = uint32_t(ranges.size()), begin = uint32_t(f);
    uint32_t vertices = 0, groups = 0;
    // A face brings at most 3 new local vertices and groups; keep both within 16-bit ids.
    for (; f < face_count && f - begin < block_faces && vertices + 3 <= kMaxLocal && groups + 3 <= kMaxLocal; ++f)
      for (int c = 0; c < 3; ++c) {
        const uint32_t v = indices[corner_at(3 * f + c)], g = group_of(v);
        vertex_used[v] = 1;
        if (vertex_block[v] != b) vertex_block[v] = b, ++vertices;
        if (group_block[g] != b) group_block[g] = b, ++groups, ++group_blocks[g];
      }
    ranges.push_back({begin, uint32_t(f)});
  }
  // A group is owned when exactly one block touches it and every vertex of it is used by a face.
  std::vector<unsigned char> shared(group_count, 0);
  for (size_t g = 0; g < group_count; ++g) shared[g] = group_blocks[g] != 1;
  for (size_t v = 0; v < vertex_count; ++v)
    if (!vertex_used[v]) shared[group_of(uint32_t(v))] = 1;
  std::vector<uint32_t> shared_index(group_count, ~0u);
  L.shared_slot_offsets.assign(1, 0);
  for (size_t g = 0; g < group_count; ++g) {
    if (!shared[g]) continue;
    shared_index[g] = uint32_t(L.shared_slot_offsets.size() - 1);
    L.shared_slot_offsets.push_back(L.shared_slot_offsets.back() + group_blocks[g]);
  }
  const size_t shared_count = L.shared_slot_offsets.size() - 1;
  L.shared_slots.resize(L.shared_slot_offsets.back());
  std::vector<uint32_t> slot_cursor(L.shared_slot_offsets.begin(), L.shared_slot_offsets.end() - 1);

  // ---- per block: local ids (owned first), SoA corners, the ELL gather table ---------------------
  L.corner_vertex.resize(3 * face_count);
  L.ell_offsets.assign(1, 0);
  std::fill(vertex_block.begin(), vertex_block.end(), ~0u);
  std::fill(group_block.begin(), group_block.end(), ~0u);
  std::vector<uint32_t> group_local(group_count);
  std::vector<uint32_t> seen_groups, seen_vertices, corner_count, corner_start, entries;
  for (const auto& [face_begin, face_end] : ranges) {
    const uint32_t b = uint32_t(L.blocks.size());
    FrameLayout::Block block{};
    block.face_begin = face_begin, block.face_end = face_end;
    block.vertex_begin = uint32_t(L.local_vertex.size());
    block.chunk_begin = uint32_t(L.ell_offsets.size() - 1);
    block.slot_begin = uint32_t(L.slot_count);
    // Groups and vertices in order of first use, owned ones first.
    seen_groups.clear(), seen_vertices.clear();
    for (size_t k = 3 * size_t(face_begin); k < 3 * size_t(face_end); ++k) {
      const uint32_t v = indices[corner_at(k)], g = group_of(v);
      if (group_block[g] != b) group_block[g] = b, seen_groups.push_back(g);
      if (vertex_block[v] != b) vertex_block[v] = b, seen_vertices.push_back(v);
    }
    std::stable_partition(seen_groups.begin(), seen_groups.end(), [&](uint32_t g) { return !shared[g]; });
    // Local vertices: first one per owned group, in owned-group order (so local vertex i < owned_groups
    // is of local group i and the finish reads the sums in order), then the other owned vertices
    // (seam twins), then the vertices of shared groups.
    {
      for (uint32_t i = 0; i < seen_groups.size(); ++i) group_local[seen_groups[i]] = i;
      std::vector<uint32_t> first(seen_groups.size(), ~0u), rest_owned, rest_shared;
      for (uint32_t v : seen_vertices) {
        const uint32_t g = group_of(v), lg = group_local[g];
        if (shared[g]) rest_shared.push_back(v);
        else if (first[lg] == ~0u) first[lg] = v;
        else rest_owned.push_back(v);
      }
      seen_vertices.clear();
      for (uint32_t v : first) if (v != ~0u) seen_vertices.push_back(v);
      seen_vertices.insert(seen_vertices.end(), rest_owned.begin(), rest_owned.end());
      seen_vertices.insert(seen_vertices.end(), rest_shared.begin(), rest_shared.end());
    }
    block.group_count = uint32_t(seen_groups.size());
    block.owned_groups = uint32_t(std::count_if(seen_groups.begin(), seen_groups.end(), [&](uint32_t g) { return !shared[g]; }));
    block.vertex_count = uint32_t(seen_vertices.size());
    block.owned_vertices = uint32_t(std::count_if(seen_vertices.begin(), seen_vertices.end(), [&](uint32_t v) { return !shared[group_of(v)]; }));
    for (uint32_t i = 0; i < seen_groups.size(); ++i) {
      const uint32_t g = seen_groups[i];
      group_local[g] = i;
      if (shared[g]) L.shared_slots[slot_cursor[shared_index[g]]++] = uint32_t(L.slot_count++);
    }
    for (uint32_t i = 0; i < seen_vertices.size(); ++i) {
      L.local_vertex.push_back(seen_vertices[i]);
      L.local_vertex_group.push_back(uint16_t(group_local[group_of(seen_vertices[i])]));
    }
    const uint32_t n = face_end - face_begin;
    for (uint32_t i = 0; i < n; ++i)
      for (uint32_t c = 0; c < 3; ++c)
        L.corner_vertex[3 * size_t(face_begin) + c * n + i] = indices[corner_at(3 * (size_t(face_begin) + i) + c)];

    // Corners of each local group (internal corner ids), leaving out those that weigh nothing, in the
    // caller's corner order: the sum then runs in the order the GPU's gather uses.
    corner_count.assign(seen_groups.size() + 1, 0);
    for (size_t k = 3 * size_t(face_begin); k < 3 * size_t(face_end); ++k)
      if (corner_weight[corner_at(k)] != 0.0f) ++corner_count[group_local[group_of(indices[corner_at(k)])] + 1];
    corner_start.assign(corner_count.begin(), corner_count.end());
    for (size_t i = 0; i < seen_groups.size(); ++i) corner_start[i + 1] += corner_start[i];
    entries.resize(corner_start.back());
    {
      std::vector<uint32_t> cursor(corner_start.begin(), corner_start.end() - 1);
      for (size_t k = 3 * size_t(face_begin); k < 3 * size_t(face_end); ++k)
        if (corner_weight[corner_at(k)] != 0.0f) entries[cursor[group_local[group_of(indices[corner_at(k)])]]++] = uint32_t(k);
      if (!L.face_order.empty())
        for (size_t g = 0; g < seen_groups.size(); ++g)
          std::sort(entries.begin() + corner_start[g], entries.begin() + corner_start[g + 1],
                    [&](uint32_t a, uint32_t b2) { return corner_at(a) < corner_at(b2); });
    }
    // ELL: 8 groups a chunk, [k][lane], padded with (face 0, weight 0).
    for (uint32_t first = 0; first < seen_groups.size(); first += FrameLayout::kLanes) {
      const uint32_t lanes = std::min<uint32_t>(FrameLayout::kLanes, uint32_t(seen_groups.size()) - first);
      uint32_t width = 0;
      for (uint32_t l = 0; l < lanes; ++l) width = std::max(width, corner_count[first + l + 1]);
      for (uint32_t k = 0; k < width; ++k)
        for (uint32_t l = 0; l < FrameLayout::kLanes; ++l) {
          const uint32_t g = first + l;
          const bool real = l < lanes && k < corner_start[g + 1] - corner_start[g];
          const uint32_t corner = real ? entries[corner_start[g] + k] : 0;
          L.ell_face.push_back(real ? uint16_t(corner / 3 - face_begin) : uint16_t(0));
          L.ell_weight.push_back(real ? corner_weight[corner_at(corner)] : 0.0f);
        }
      L.ell_offsets.push_back(uint32_t(L.ell_face.size()));
    }
    L.max_block_faces = std::max<size_t>(L.max_block_faces, n);
    L.max_block_vertices = std::max<size_t>(L.max_block_vertices, block.vertex_count);
    L.max_block_groups = std::max<size_t>(L.max_block_groups, block.group_count);
    L.blocks.push_back(block);
  }

  // Shared groups' vertices (all of them, used or not).
  L.shared_vertex_offsets.assign(shared_count + 1, 0);
  for (size_t v = 0; v < vertex_count; ++v) {
    const uint32_t k = shared_index[group_of(uint32_t(v))];
    if (k != ~0u) ++L.shared_vertex_offsets[k + 1];
  }
  for (size_t k = 0; k < shared_count; ++k) L.shared_vertex_offsets[k + 1] += L.shared_vertex_offsets[k];
  L.shared_vertices.resize(L.shared_vertex_offsets.back());
  std::vector<uint32_t> vertex_cursor(L.shared_vertex_offsets.begin(), L.shared_vertex_offsets.end() - 1);
  for (size_t v = 0; v < vertex_count; ++v) {
    const uint32_t k = shared_index[group_of(uint32_t(v))];
    if (k != ~0u) L.shared_vertices[vertex_cursor[k]++] = uint32_t(v);
  }
  return {};
}

}  // namespace wr
