// Cooked topology: a Topology as versioned bytes, and the loader that validates them (topology.h).
//
// Version 2 (written): the 8-byte signature "WRTOPO\r\n", u32 version, u32 FrameLayout::kLanes, ten
// u64 scalars (vertex, point, degenerate, ill-conditioned and seam counts, smoothing, slot count, the
// three scratch sizes), then the rest geometry alone, each array as a u64 element count and its
// elements: point ids, indices, rest areas, the kernel's rest twice-areas (in the caller's face order),
// corner angles, the kernel's face order; last, a u32 CRC-32C of every byte before it. The loader
// checks the checksum first (every change of one byte, and of any burst of up to 32 bits, is
// refused), then every count and range of the rest geometry, then rebuilds the frame layout from it
// with build_topology's own code (so the layout is the one the saver had, bit for bit) and checks the
// result against the scalars. About 40 bytes a face, where version 1 stored the layout itself.
//
// Version 1 (still read): the same header, then every array of the Topology and its FrameLayout in
// the order of load_topology_v1's reads (face_order last), no checksum. Nothing is trusted: every
// count is checked against the bytes left before anything is allocated, and every index the
// per-frame kernels, the GPU paths and the accessors follow is range-checked.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cfloat>
#include <cstring>
#include <numbers>

#include "kernels.h"
#include "layout.h"
#include "wrinkles/topology.h"

#if WR_SIMD_AVX2
#include <nmmintrin.h>
#endif

namespace wr {

static_assert(std::endian::native == std::endian::little, "cooked topologies are little-endian");

namespace {

constexpr unsigned char kSignature[8] = {'W', 'R', 'T', 'O', 'P', 'O', '\r', '\n'};

// CRC-32C (Castagnoli; reflected polynomial 0x82F63B78), a byte at a time from a table made at
// compile time. Check value: crc32c("123456789") = 0xE3069283 (tested).
constexpr std::array<uint32_t, 256> make_crc_table() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = c & 1 ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<uint32_t, 256> kCrcTable = make_crc_table();

class Writer {
 public:
  explicit Writer(std::vector<unsigned char>& out) : out_(out) {}
  void bytes(const void* p, size_t n) {
    if (n == 0) return;
    const size_t at = out_.size();
    out_.resize(at + n);
    std::memcpy(out_.data() + at, p, n);
  }
  void u32(uint32_t v) { bytes(&v, 4); }
  void u64(uint64_t v) { bytes(&v, 8); }
  template <class T>
  void array(const std::vector<T>& v) {
    u64(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }

 private:
  std::vector<unsigned char>& out_;
};

class Reader {
 public:
  explicit Reader(std::span<const unsigned char> in) : in_(in) {}
  // Fails from the first short read on, so the first field that fails is the one reported.
  bool bytes(void* p, size_t n) {
    if (failed_ || n > in_.size() - at_) {
      failed_ = true;
      return false;
    }
    if (n) std::memcpy(p, in_.data() + at_, n);
    at_ += n;
    return true;
  }
  bool u32(uint32_t& v) { return bytes(&v, 4); }
  bool u64(uint64_t& v) { return bytes(&v, 8); }
  // The count is checked against the bytes left before the vector is sized.
  template <class T>
  bool array(std::vector<T>& v) {
    uint64_t n = 0;
    if (!u64(n) || n > (in_.size() - at_) / sizeof(T)) {
      failed_ = true;
      return false;
    }
    v.resize(size_t(n));
    return bytes(v.data(), size_t(n) * sizeof(T));
  }
  bool at_end() const { return at_ == in_.size(); }

 private:
  std::span<const unsigned char> in_;
  size_t at_ = 0;
  bool failed_ = false;
};

Status invalid(const char* what) {
  return Status::failure(Result::invalid_data, std::string("cooked topology is inconsistent: ") + what);
}
Status truncated(const char* field) {
  return Status::failure(Result::data_too_short,
                         std::string("cooked topology is truncated (in ") + field + ")");
}

template <class T>
bool all_below(const std::vector<T>& v, uint64_t bound) {
  return std::all_of(v.begin(), v.end(), [bound](T x) { return uint64_t(x) < bound; });
}

// A CSR offset list: `count` + 1 entries, from 0, non-decreasing, ending at `total`.
bool valid_offsets(const std::vector<uint32_t>& o, size_t count, size_t total) {
  if (o.size() != count + 1 || o.front() != 0 || o.back() != total) return false;
  return std::is_sorted(o.begin(), o.end());
}

bool finite_in(const std::vector<float>& v, float lo, float hi) {
  return std::all_of(v.begin(), v.end(),
                     [lo, hi](float x) { return std::isfinite(x) && x >= lo && x <= hi; });
}

// Each block's own lists: ranges inside the arrays and the scratch sizes, local ids inside the block.
Status validate_blocks(const Topology& t, const FrameLayout& L) {
  const size_t faces = t.face_count();
  uint64_t next_face = 0, slots = 0;
  for (const FrameLayout::Block& b : L.blocks) {
    if (b.face_begin != next_face || b.face_end < b.face_begin || b.face_end > faces)
      return invalid("blocks: face ranges are not contiguous");
    next_face = b.face_end;
    const size_t n = b.face_end - b.face_begin;
    if (n > L.max_block_faces || b.vertex_count > L.max_block_vertices || b.group_count > L.max_block_groups)
      return invalid("blocks: larger than the scratch sizes");
    if (uint64_t(b.vertex_begin) + b.vertex_count > L.local_vertex.size())
      return invalid("blocks: local vertex range out of bounds");
    if (b.owned_vertices > b.vertex_count || b.owned_groups > b.group_count ||
        b.owned_groups > b.owned_vertices)
      return invalid("blocks: owned counts exceed the block");
    const uint64_t chunks = (uint64_t(b.group_count) + FrameLayout::kLanes - 1) / FrameLayout::kLanes;
    if (uint64_t(b.chunk_begin) + chunks + 1 > L.ell_offsets.size())
      return invalid("blocks: chunk range out of bounds");
    if (uint64_t(b.slot_begin) != slots) return invalid("blocks: shared slots are not consecutive");
    slots += b.group_count - b.owned_groups;
    for (size_t i = b.vertex_begin; i < size_t(b.vertex_begin) + b.vertex_count; ++i)
      if (L.local_vertex_group[i] >= b.group_count)
        return invalid("local_vertex_group: local group out of range");
    for (uint32_t i = 0; i < b.owned_groups; ++i)
      if (L.local_vertex_group[b.vertex_begin + i] != i)
        return invalid("local_vertex_group: owned groups out of order");
    for (uint64_t c = b.chunk_begin; c < b.chunk_begin + chunks; ++c) {
      const uint32_t e0 = L.ell_offsets[c], e1 = L.ell_offsets[c + 1];
      if (e1 < e0 || (e1 - e0) % FrameLayout::kLanes != 0 || e1 > L.ell_face.size())
        return invalid("ell_offsets: not a table of 8-lane rows");
      for (uint32_t e = e0; e < e1; ++e)
        if (L.ell_face[e] >= n) return invalid("ell_face: local face out of range");
    }
  }
  if (next_face != faces) return invalid("blocks: do not cover every face");
  if (slots != L.slot_count) return invalid("slot_count: not the blocks' shared groups");
  return {};
}

// Every vertex gets its weight exactly once: as an owned vertex of one block, or as a shared vertex.
Status validate_coverage(const Topology& t, const FrameLayout& L) {
  std::vector<unsigned char> written(t.vertex_count(), 0);
  auto write = [&written](uint32_t v) { return v < written.size() && written[v]++ == 0; };
  for (const FrameLayout::Block& b : L.blocks)
    for (uint32_t i = 0; i < b.owned_vertices; ++i)
      if (!write(L.local_vertex[b.vertex_begin + i])) return invalid("local_vertex: a vertex is owned twice");
  for (uint32_t v : L.shared_vertices)
    if (!write(v)) return invalid("shared_vertices: a vertex is written twice");
  if (std::find(written.begin(), written.end(), 0) != written.end())
    return invalid("layout: a vertex gets no weight");
  return {};
}

Status validate(const Topology& t, const FrameLayout& L) {
  const size_t V = t.vertex_count(), F = t.face_count(), P = t.point_count();
  if (V >= 0xffffffffu || F > 0xffffffffu / 3) return invalid("counts: too large");
  if (P > V) return invalid("point_count: more points than vertices");
  if (t.point_ids().size() != V ||
      !all_below(std::vector<uint32_t>(t.point_ids().begin(), t.point_ids().end()), P))
    return invalid("point_ids: size or value out of range");
  if (t.indices().size() != 3 * F) return invalid("indices: not 3 per face");
  for (uint32_t i : t.indices())
    if (i >= V) return invalid("indices: value out of range");
  if (t.corner_angles().size() != 3 * F || t.corner_weights().size() != 3 * F)
    return invalid("corner_angles / corner_weights: not 3 per face");
  for (float a : t.corner_angles())
    if (!(a >= 0.0f && a <= float(std::numbers::pi) + 1e-6f)) return invalid("corner_angles: not in [0, pi]");
  for (float w : t.corner_weights())
    if (!(w >= 0.0f && w <= 1.0f)) return invalid("corner_weights: not in [0, 1]");
  size_t zero_area = 0;
  for (float a : t.rest_areas()) {
    if (!(std::isfinite(a) && a >= 0.0f)) return invalid("rest_areas: negative or not finite");
    zero_area += a == 0.0f;
  }
  if (t.degenerate_face_count() + t.ill_conditioned_face_count() != zero_area)
    return invalid("degenerate / ill-conditioned counts: not the faces of area 0");
  if (t.seam_vertex_count() > V) return invalid("seam_vertex_count: more than the vertices");
  const std::span<const uint32_t> pco = t.point_corner_offsets();
  if (!valid_offsets(std::vector<uint32_t>(pco.begin(), pco.end()), P, t.point_corners().size()))
    return invalid("point_corner_offsets: not a CSR list of the points");
  for (uint32_t c : t.point_corners())
    if (c >= 3 * F) return invalid("point_corners: corner out of range");
  const size_t groups = t.smoothing() == Smoothing::angle || t.smoothing() == Smoothing::uniform ? P : V;
  if (t.vertex_groups().size() != V) return invalid("vertex_groups: not one per vertex");
  for (uint32_t g : t.vertex_groups())
    if (g >= groups) return invalid("vertex_groups: group out of range");

  if (L.rest_twice_area.size() != F || L.inv_rest_twice_area.size() != F || L.corner_vertex.size() != 3 * F)
    return invalid("layout: per-face arrays of the wrong size");
  if (!all_below(L.corner_vertex, V)) return invalid("corner_vertex: vertex out of range");
  for (size_t f = 0; f < F; ++f) {
    const float a = L.rest_twice_area[f], inv = L.inv_rest_twice_area[f];
    if (!(std::isfinite(a) && a >= 0.0f) || inv != (a > 0.0f ? 1.0f / a : 0.0f))
      return invalid("rest_twice_area: negative, not finite, or its inverse differs");
  }
  if (L.local_vertex_group.size() != L.local_vertex.size() || !all_below(L.local_vertex, V))
    return invalid("local_vertex: size or value out of range");
  if (L.ell_face.size() != L.ell_weight.size() || !finite_in(L.ell_weight, 0.0f, 1.0f))
    return invalid("ell_face / ell_weight: sizes differ or a weight is not in [0, 1]");
  if (L.max_block_faces > F || L.max_block_vertices > 65536 || L.max_block_groups > 65536 ||
      L.max_block_vertices > L.local_vertex.size())
    return invalid("scratch sizes: too large");
  const size_t shared = L.shared_slot_offsets.empty() ? 0 : L.shared_slot_offsets.size() - 1;
  if (L.shared_slot_offsets.empty() || !valid_offsets(L.shared_slot_offsets, shared, L.shared_slots.size()) ||
      !valid_offsets(L.shared_vertex_offsets, shared, L.shared_vertices.size()))
    return invalid("shared_slot_offsets / shared_vertex_offsets: not CSR lists of the shared groups");
  if (!all_below(L.shared_slots, L.slot_count)) return invalid("shared_slots: slot out of range");
  if (!L.face_order.empty()) {  // a permutation of the faces
    if (L.face_order.size() != F) return invalid("face_order: not one per face");
    std::vector<unsigned char> seen(F, 0);
    for (uint32_t f : L.face_order)
      if (f >= F || seen[f]++) return invalid("face_order: not a permutation of the faces");
  }
  if (Status s = validate_blocks(t, L); !s) return s;
  return validate_coverage(t, L);
}

constexpr uint64_t kCountLimit = 0xffffffffu;
constexpr size_t kChecksumBytes = sizeof(uint32_t);

// Version 2's rest geometry: ranges first, so that rebuilding the layout from it is safe.
Status validate_rest_geometry(const Topology& t, const FrameLayout& L) {
  const size_t V = t.vertex_count(), F = t.indices().size() / 3, P = t.point_count();
  if (V >= kCountLimit || t.indices().size() > kCountLimit / 3 * 3) return invalid("counts: too large");
  if (t.indices().size() % 3 != 0) return invalid("indices: not 3 per face");
  if (P > V) return invalid("point_count: more points than vertices");
  if (t.point_ids().size() != V) return invalid("point_ids: not one per vertex");
  std::vector<uint32_t> vertices_of_point(P, 0);
  for (uint32_t p : t.point_ids()) {
    if (p >= P) return invalid("point_ids: value out of range");
    ++vertices_of_point[p];
  }
  size_t seams = 0;
  for (uint32_t p : t.point_ids()) seams += vertices_of_point[p] > 1;
  if (seams != t.seam_vertex_count()) return invalid("seam_vertex_count: not the point ids' seams");
  for (uint32_t i : t.indices())
    if (i >= V) return invalid("indices: value out of range");
  if (t.rest_areas().size() != F || L.rest_twice_area.size() != F || t.corner_angles().size() != 3 * F)
    return invalid("rest areas / corner angles: not one (three) per face");
  size_t zero_area = 0;
  for (size_t f = 0; f < F; ++f) {
    const float a = t.rest_areas()[f], twice = L.rest_twice_area[f];
    if (!(std::isfinite(a) && a >= 0.0f)) return invalid("rest_areas: negative or not finite");
    // A face contributes iff its kernel twice-area is a normal float (so its inverse is finite).
    if (!(twice == 0.0f || (std::isfinite(twice) && twice >= FLT_MIN)) || (a == 0.0f) != (twice == 0.0f))
      return invalid("rest_twice_area: not 0 or a finite normal float, or 0 where the area is not");
    zero_area += twice == 0.0f;
    for (int c = 0; c < 3; ++c) {
      const float angle = t.corner_angles()[3 * f + c];
      if (!(angle >= 0.0f && angle <= float(std::numbers::pi) + 1e-6f) || (twice == 0.0f && angle != 0.0f))
        return invalid("corner_angles: not in [0, pi], or not 0 on a face of area 0");
    }
  }
  if (t.degenerate_face_count() + t.ill_conditioned_face_count() != zero_area)
    return invalid("degenerate / ill-conditioned counts: not the faces of area 0");
  if (!L.face_order.empty()) {
    if (L.face_order.size() != F) return invalid("face_order: not one per face");
    std::vector<unsigned char> seen(F, 0);
    for (uint32_t f : L.face_order)
      if (f >= F || seen[f]++) return invalid("face_order: not a permutation of the faces");
  }
  if (F > 0 && (L.max_block_faces == 0 || L.max_block_faces > 65536))
    return invalid("max_block_faces: not a block size in [1, 65536]");
  return {};
}

}  // namespace

uint32_t detail::crc32c_portable(std::span<const unsigned char> bytes) {
  uint32_t c = ~0u;
  for (unsigned char b : bytes) c = kCrcTable[(c ^ b) & 0xffu] ^ (c >> 8);
  return ~c;
}

#if WR_SIMD_AVX2
// SSE 4.2's crc32 instruction computes this very CRC (Castagnoli), 8 bytes an instruction: about 20x
// the table's speed (a 1M-triangle topology's 34 MB: 85 ms by table).
__attribute__((target("sse4.2"))) static uint32_t crc32c_sse42(std::span<const unsigned char> bytes) {
  uint64_t c = ~0u;
  size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    uint64_t word;
    std::memcpy(&word, bytes.data() + i, 8);
    c = _mm_crc32_u64(c, word);
  }
  uint32_t c32 = uint32_t(c);
  for (; i < bytes.size(); ++i) c32 = _mm_crc32_u8(c32, bytes[i]);
  return ~c32;
}
#endif

uint32_t detail::crc32c(std::span<const unsigned char> bytes) {
#if WR_SIMD_AVX2
  static const bool has_sse42 = __builtin_cpu_supports("sse4.2");
  if (has_sse42 && simd_kernels_active()) return crc32c_sse42(bytes);
#endif
  return crc32c_portable(bytes);
}

// The two versions' bodies, after the header (friends of Topology).
class CookedTopologyReader {
 public:
  static Status layout_v1(Topology& t, Reader& r);
  static Status rest_geometry_v2(Topology& t, Reader& r, std::span<const unsigned char> bytes);
};

std::vector<unsigned char> save_topology(const Topology& t) {
  const FrameLayout& L = t.layout();
  std::vector<unsigned char> out;
  Writer w(out);
  w.bytes(kSignature, sizeof kSignature);
  w.u32(kCookedTopologyVersion);
  w.u32(FrameLayout::kLanes);
  for (uint64_t v : {uint64_t(t.vertex_count_), uint64_t(t.point_count_), uint64_t(t.degenerate_faces_),
                     uint64_t(t.ill_conditioned_faces_), uint64_t(t.seam_vertices_), uint64_t(t.smoothing_),
                     uint64_t(L.slot_count), uint64_t(L.max_block_faces), uint64_t(L.max_block_vertices),
                     uint64_t(L.max_block_groups)})
    w.u64(v);
  w.array(t.point_ids_);
  w.array(t.indices_);
  w.array(t.rest_area_);
  // The kernel's twice-areas back in the caller's face order (the loader orders them again).
  std::vector<float> twice(L.rest_twice_area.size());
  for (size_t i = 0; i < twice.size(); ++i) twice[L.face_of(i)] = L.rest_twice_area[i];
  w.array(twice);
  w.array(t.corner_angle_);
  w.array(L.face_order);
  w.u32(detail::crc32c(out));
  return out;
}

Status load_topology(Topology& out, std::span<const unsigned char> bytes) {
  Reader r(bytes);
  unsigned char signature[sizeof kSignature];
  if (!r.bytes(signature, sizeof signature) || std::memcmp(signature, kSignature, sizeof signature) != 0)
    return Status::failure(Result::unknown_format, "not a cooked topology (wrong signature)");
  uint32_t version = 0, lanes = 0;
  if (!r.u32(version)) return truncated("version");
  if (version != 1 && version != kCookedTopologyVersion)
    return Status::failure(Result::unsupported, "cooked topology of version " + std::to_string(version) +
                                                    " (this build reads versions 1 and " +
                                                    std::to_string(kCookedTopologyVersion) + ")");
  if (version >= 2) {  // the reads stop before the checksum, which rest_geometry_v2 checks
    if (bytes.size() < sizeof kSignature + 4 + kChecksumBytes) return truncated("checksum");
    r = Reader(bytes.first(bytes.size() - kChecksumBytes));
    r.bytes(signature, sizeof signature);
    r.u32(version);
  }
  if (!r.u32(lanes)) return truncated("lanes");
  if (lanes != FrameLayout::kLanes) return invalid("lanes: not this build's ELL width");
  uint64_t scalars[10];
  for (uint64_t& s : scalars)
    if (!r.u64(s)) return truncated("header");
  for (uint64_t s : scalars)
    if (s > kCountLimit) return invalid("header: a count above 2^32");
  if (scalars[5] > uint64_t(Smoothing::vertex_index)) return invalid("smoothing: unknown mode");

  Topology t;
  FrameLayout& L = t.mutable_layout();
  t.vertex_count_ = size_t(scalars[0]);
  t.point_count_ = size_t(scalars[1]);
  t.degenerate_faces_ = size_t(scalars[2]);
  t.ill_conditioned_faces_ = size_t(scalars[3]);
  t.seam_vertices_ = size_t(scalars[4]);
  t.smoothing_ = Smoothing(scalars[5]);
  L.slot_count = size_t(scalars[6]);
  L.max_block_faces = size_t(scalars[7]);
  L.max_block_vertices = size_t(scalars[8]);
  L.max_block_groups = size_t(scalars[9]);
  Status s = version == 1 ? CookedTopologyReader::layout_v1(t, r)
                          : CookedTopologyReader::rest_geometry_v2(t, r, bytes);
  if (!s) return s;
  out = std::move(t);
  return {};
}

Status CookedTopologyReader::layout_v1(Topology& t, Reader& r) {
  static_assert(sizeof(FrameLayout::Block) == 9 * sizeof(uint32_t), "Block is stored as nine u32");
  FrameLayout& L = t.mutable_layout();
  struct Field {
    const char* name;
    bool ok;
  };
  const Field fields[] = {
      {"point_ids", r.array(t.point_ids_)},
      {"indices", r.array(t.indices_)},
      {"rest_areas", r.array(t.rest_area_)},
      {"corner_angles", r.array(t.corner_angle_)},
      {"point_corner_offsets", r.array(t.point_corner_offsets_)},
      {"point_corners", r.array(t.point_corners_)},
      {"vertex_groups", r.array(t.vertex_group_)},
      {"corner_weights", r.array(t.corner_weight_)},
      {"blocks", r.array(L.blocks)},
      {"corner_vertex", r.array(L.corner_vertex)},
      {"rest_twice_area", r.array(L.rest_twice_area)},
      {"inv_rest_twice_area", r.array(L.inv_rest_twice_area)},
      {"local_vertex", r.array(L.local_vertex)},
      {"local_vertex_group", r.array(L.local_vertex_group)},
      {"ell_offsets", r.array(L.ell_offsets)},
      {"ell_face", r.array(L.ell_face)},
      {"ell_weight", r.array(L.ell_weight)},
      {"shared_slot_offsets", r.array(L.shared_slot_offsets)},
      {"shared_slots", r.array(L.shared_slots)},
      {"shared_vertex_offsets", r.array(L.shared_vertex_offsets)},
      {"shared_vertices", r.array(L.shared_vertices)},
      {"face_order", r.array(L.face_order)},
  };
  // A braced list runs the reads left to right; after a failure the reader fails every later read
  // without touching memory, so the first failing field is the one to report.
  for (const Field& f : fields)
    if (!f.ok) return truncated(f.name);
  if (!r.at_end()) return invalid("trailing bytes after the last array");
  if (Status s = validate(t, L); !s) return s;
  detail::derive_fast_paths(L);
  return {};
}

Status CookedTopologyReader::rest_geometry_v2(Topology& t, Reader& r, std::span<const unsigned char> bytes) {
  FrameLayout& L = t.mutable_layout();
  struct Field {
    const char* name;
    bool ok;
  };
  const Field fields[] = {
      {"point_ids", r.array(t.point_ids_)},        {"indices", r.array(t.indices_)},
      {"rest_areas", r.array(t.rest_area_)},       {"rest_twice_area", r.array(L.rest_twice_area)},
      {"corner_angles", r.array(t.corner_angle_)}, {"face_order", r.array(L.face_order)},
  };
  for (const Field& f : fields)
    if (!f.ok) return truncated(f.name);
  if (!r.at_end()) return invalid("trailing bytes after the last array");
  // The whole blob's shape is read; now whether any byte changed since it was saved.
  const size_t body = bytes.size() - kChecksumBytes;
  uint32_t stored = 0;
  std::memcpy(&stored, bytes.data() + body, sizeof stored);
  if (stored != detail::crc32c(bytes.first(body)))
    return invalid("checksum mismatch (the bytes changed after they were saved)");
  if (Status s = validate_rest_geometry(t, L); !s) return s;
  L.inv_rest_twice_area.resize(L.rest_twice_area.size());
  for (size_t f = 0; f < L.rest_twice_area.size(); ++f)
    L.inv_rest_twice_area[f] =
        L.rest_twice_area[f] > 0.0f ? 1.0f / L.rest_twice_area[f] : 0.0f;  // as build_rest_geometry
  // The layout, rebuilt by build_topology's own stages from the rest geometry and the face order.
  const size_t slots = L.slot_count, block_faces = L.max_block_faces, block_vertices = L.max_block_vertices,
               block_groups = L.max_block_groups;
  L.slot_count = L.max_block_faces = L.max_block_vertices = L.max_block_groups = 0;
  t.build_point_corners();
  t.build_corner_weights();
  t.build_layout(nullptr, 0, uint32_t(std::max<size_t>(block_faces, 1)));
  if (L.slot_count != slots || L.max_block_faces != block_faces || L.max_block_vertices != block_vertices ||
      L.max_block_groups != block_groups)
    return invalid("header: the scalars are not those of the rebuilt layout");
  return {};
}

}  // namespace wr
