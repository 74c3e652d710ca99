// wrinkles_bench: per-frame dynamic wrinkle weights on generated sleeves (procedural.h) of 10k to 4M
// triangles (weights/...), the 1M sleeve with its faces and vertices shuffled as an unoptimised export
// would leave them (weights_shuffled/...). Each case also measures, in the same run, on the same mesh
// and pool, a streaming floor (read one float3, write one float per vertex), the plain kernel (what a
// reader would write in an afternoon: the area ratio per face, then per vertex a CSR gather of its
// point's (face, rest-angle weight) pairs) and the naive reference (the talk done literally, one
// thread), and reports
//   ns_per_triangle   the optimised frame time / triangles
//   ratio_to_floor    optimised frame time / floor time        (lower is better, 1 = the floor)
//   bytes_per_triangle what a frame streams (the layout's per-frame arrays, positions, weights), and
//                     bytes_faces, bytes_gather, bytes_finish, bytes_shared, bytes_io: the same by stage
//   traffic_ms        the time to merely read that many bytes from one buffer, same pool
//   best_to_traffic   best frame / traffic_ms (how far the kernel is from its own bytes' floor)
//   speedup_vs_plain  plain kernel time / optimised frame time (higher is better)
//   speedup_vs_naive  naive frame time / optimised frame time  (higher is better)
//   bit_identical     1 if the result equals the 1-thread result bit for bit
// weights_compact*/... run Precision::compact on the same meshes and add, against the exact frame in the
// same run: speedup_vs_exact (best exact frame / best compact frame, 15 of each in alternating rounds),
// exact_max_diff,
// exact_bytes_per_triangle (and exact_ms).
// Run: build/wrinkles_bench --benchmark_format=json   (or --benchmark_filter=weights/1000000)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstring>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "frame_layout.h"  // the bytes a frame streams (private to the library)
#include "wrinkles/composite.h"
#if WRINKLES_BENCH_HAVE_IO
#include <unistd.h>

#include <filesystem>
#include <unordered_map>

#include "wrinkles/io/gltf.h"
#include "wrinkles/io/gltf_write.h"
#include "wrinkles/io/instance.h"
#endif
#include "wrinkles/masks.h"
#include "wrinkles/procedural.h"
#include "wrinkles/reference.h"
#include "wrinkles/topology.h"
#include "wrinkles/strain.h"
#include "wrinkles/weights.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Scene {
  wr::TubeMesh tube;  // positions and indices only are used; shuffled for the shuffled case
  std::vector<float> deformed;
  wr::Topology topology;
  wr::ReferenceMesh reference;
  std::vector<float> single_thread_result;
};

#if WRINKLES_BENCH_HAVE_IO
// Blender's sleeve (assets/blender/sleeve.glb, its Blender-written vertex and face order) bent at
// t = 1, then split 1 -> 4 at edge midpoints (rest and deformed alike, midpoints shared per edge) until
// it has at least `triangles` faces.
void blender_sleeve(int64_t triangles, wr::TubeMesh& m, std::vector<float>& deformed) {
  wr::io::Scene scene;
  if (!wr::io::load_gltf(std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb", scene))
    std::abort();
  const int node = wr::io::deformed_instances(scene).at(0);
  std::vector<std::string> warnings;
  const wr::io::InstanceMesh mesh =
      wr::io::make_instance_mesh(scene, node, wr::io::BiasSource::attribute, warnings);
  wr::io::Pose pose;
  wr::io::evaluate_pose(scene, 0, 1.0f, pose);
  std::vector<std::vector<float>> parts;
  wr::io::deform_instance(scene, node, pose, parts);
  wr::io::concatenate(parts, deformed);
  m.positions = mesh.rest;
  m.indices = mesh.indices;
  while (int64_t(m.indices.size() / 3) < triangles) {
    std::unordered_map<uint64_t, uint32_t> midpoint;
    auto mid = [&](uint32_t a, uint32_t b) {
      const uint64_t key = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
      auto [it, fresh] = midpoint.try_emplace(key, uint32_t(m.positions.size() / 3));
      if (fresh)
        for (int k = 0; k < 3; ++k) {
          m.positions.push_back(0.5f * (m.positions[3 * a + k] + m.positions[3 * b + k]));
          deformed.push_back(0.5f * (deformed[3 * a + k] + deformed[3 * b + k]));
        }
      return it->second;
    };
    std::vector<uint32_t> next;
    for (size_t f = 0; f < m.indices.size(); f += 3) {
      const uint32_t a = m.indices[f], b = m.indices[f + 1], c = m.indices[f + 2];
      const uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      next.insert(next.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
    }
    m.indices.swap(next);
  }
}
#endif

enum class Order { generated, shuffled, blender };

// Sleeves with 2 * (rings - 1) * segments triangles; shuffled = faces and vertices in random order.
const Scene& scene(int64_t triangles, Order order = Order::generated) {
  static std::map<std::pair<int64_t, Order>, std::unique_ptr<Scene>> cache;
  auto& slot = cache[{triangles, order}];
  if (!slot) {
    uint32_t segments = 50;
    if (triangles >= 100000) segments = 250;
    if (triangles >= 1000000) segments = 500;
    if (triangles >= 4000000) segments = 1000;
    const uint32_t rings = uint32_t(triangles / (2 * segments)) + 1;
    slot = std::make_unique<Scene>();
    slot->tube = wr::make_tube({.rings = rings, .segments = segments});
    if (order == Order::shuffled) wr::shuffle_tube(slot->tube, 7);
    slot->deformed.resize(slot->tube.positions.size());
    wr::bend_tube(slot->deformed.data(), slot->tube, 60.0f);
#if WRINKLES_BENCH_HAVE_IO
    if (order == Order::blender) blender_sleeve(triangles, slot->tube, slot->deformed);
#endif
    if (!wr::build_topology(slot->topology, slot->tube.indices, slot->tube.positions.data(),
                            slot->tube.vertex_count(), 0))
      std::abort();
    slot->reference = wr::make_reference_mesh(slot->tube.indices, slot->tube.positions.data(),
                                              slot->tube.vertex_count(), 0, wr::Smoothing::angle);
    slot->single_thread_result.resize(slot->tube.vertex_count());
    wr::WeightScratch scratch(slot->topology, 1);
    wr::compute_weights(slot->single_thread_result, {}, slot->topology, slot->deformed.data(), 0, {},
                        scratch);
  }
  return *slot;
}

// Best of `repeats` timings of f(), in seconds: the floor and the naive path are timed like this in
// the same run as the optimised case, so ratios compare like with like.
template <class F>
double best_of(int repeats, F&& f) {
  double best = 1e30;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return best;
}

// The streaming floor: read one float3, write one float per vertex (the compulsory traffic).
void streaming_floor(float* out, const float* positions, size_t n, wr::ThreadPool& pool) {
  const size_t chunk = 65536, chunks = (n + chunk - 1) / chunk;
  auto task = [&](size_t c, unsigned) {
    const size_t end = std::min(n, (c + 1) * chunk);
    for (size_t v = c * chunk; v < end; ++v)
      out[v] = positions[3 * v] + positions[3 * v + 1] + positions[3 * v + 2];
  };
  pool.run(chunks, task);
}

// The bytes one frame of compute_weights streams, from the FrameLayout's sizes (docs/architecture.md,
// "Per-frame cost"), stage by stage:
//   faces   corner ids (16-bit in narrow blocks) and rest area (its inverse is divided, not read)
//   gather  the ELL table (window offsets and bases in windowed blocks, else 16-bit faces), its
//           weights and chunk offsets
//   finish  the owned vertices' ids (16-bit offsets in narrow blocks: the bench has no bias) and local
//           groups, the shared groups' partial sums
//   shared  the last pass's lists and slots
//   io      positions in (float3 read as 16 bytes' worth of a line) and weights out
struct FrameBytes {
  double faces = 0, gather = 0, finish = 0, shared = 0, io = 0;
  double total() const { return faces + gather + finish + shared + io; }
};
FrameBytes frame_bytes(const wr::Topology& t, wr::Precision precision = wr::Precision::exact) {
  const wr::FrameLayout& L = t.layout();
  FrameBytes bytes;
  // compact: a 16-bit inverse code a face and an exponent byte per 8 faces; 16-bit corner weights
  const bool compact = precision == wr::Precision::compact;
  const double rest = compact ? 2 + 1.0 / wr::FrameLayout::kCompactBatch : 4, weight = compact ? 2 : 4;
  for (size_t b = 0; b < L.blocks.size(); ++b) {
    const wr::FrameLayout::Block& block = L.blocks[b];
    const double faces = block.face_end - block.face_begin;
    bytes.faces += faces * (L.block_vertex_base[b] == wr::FrameLayout::kWideBlock ? 12 : 6) + faces * rest;
    const size_t chunks = (block.group_count + wr::FrameLayout::kLanes - 1) / wr::FrameLayout::kLanes;
    const double entries = L.ell_offsets[block.chunk_begin + chunks] - L.ell_offsets[block.chunk_begin];
    bytes.gather +=
        entries * (L.windowed_block[b] ? 1 + weight + 2.0 / wr::FrameLayout::kLanes : 2 + weight) +
        4.0 * double(chunks + 1);
    bytes.finish += (L.narrow_finish[b] ? 2.0 : 4.0) * block.owned_vertices +
                    2.0 * (block.owned_vertices - block.owned_groups) +
                    4.0 * (block.group_count - block.owned_groups);
  }
  bytes.shared = 4.0 * double(L.shared_slot_offsets.size() + L.shared_slots.size() +
                              L.shared_vertex_offsets.size() + L.shared_vertices.size()) +
                 4.0 * double(L.slot_count);
  bytes.io = 16.0 * double(t.vertex_count());
  return bytes;
}

// The traffic floor: read `bytes` from one buffer (an integer xor of its words, which the compiler
// vectorises), on the pool: the least time a kernel that streams that many bytes once could take.
double traffic_floor(double bytes, wr::ThreadPool& pool) {
  static std::vector<uint32_t> buffer;
  buffer.assign(size_t(bytes / sizeof(uint32_t)), 1u);
  const size_t chunk = 16384, n = buffer.size(), chunks = (n + chunk - 1) / chunk;
  std::vector<uint32_t> sums(chunks);
  auto task = [&](size_t c, unsigned) {
    uint32_t acc = 0;
    const uint32_t* p = buffer.data();
    for (size_t i = c * chunk, end = std::min(n, (c + 1) * chunk); i < end; ++i) acc ^= p[i];
    sums[c] = acc;
  };
  return best_of(20, [&] {
    pool.run(chunks, task);
    benchmark::DoNotOptimize(sums.data());
    benchmark::ClobberMemory();
  });
}

// The plain kernel, as a reader would write it in an afternoon: per face s_f = max(1 - A'/A, -1)
// with 1/(2A) precomputed (the same as clamp((A - A') / A, -1, 1): areas are never negative), then
// per vertex the sum over its point's corners of (normalised rest-angle weight x s_f), from a CSR
// list built once per vertex (its own row: no vertex -> point -> row indirection) of interleaved
// (face, weight) pairs; gains 1, no bias. Both passes in chunks of 16384 faces or vertices on the
// same pool.
struct Plain {
  struct Entry {
    uint32_t face;
    float weight;
  };
  std::vector<uint32_t> offsets;  // per vertex + 1
  std::vector<Entry> entries;
  std::vector<float> inv_rest, face;
  explicit Plain(const wr::Topology& t) : inv_rest(t.face_count()), face(t.face_count()) {
    const std::span<const uint32_t> point = t.point_ids(), rows = t.point_corner_offsets(),
                                    corners = t.point_corners();
    offsets.reserve(t.vertex_count() + 1);
    offsets.push_back(0);
    for (size_t v = 0; v < t.vertex_count(); ++v) {
      for (uint32_t e = rows[point[v]]; e < rows[point[v] + 1]; ++e)
        entries.push_back({corners[e] / 3, t.corner_weights()[corners[e]]});
      offsets.push_back(uint32_t(entries.size()));
    }
    for (size_t f = 0; f < t.face_count(); ++f)
      inv_rest[f] = t.rest_areas()[f] > 0.0f ? 0.5f / t.rest_areas()[f] : 0.0f;
  }
  void run(float* out, const wr::Topology& t, const float* p, wr::ThreadPool& pool) {
    const size_t chunk = 16384, F = t.face_count(), V = t.vertex_count();
    const uint32_t* idx = t.indices().data();
    const float* inv = inv_rest.data();
    float* face_out = face.data();
    auto faces = [&](size_t c, unsigned) {
      for (size_t f = c * chunk; f < std::min(F, (c + 1) * chunk); ++f) {
        const float* a = p + 3 * idx[3 * f];
        const float* b = p + 3 * idx[3 * f + 1];
        const float* d = p + 3 * idx[3 * f + 2];
        const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                    e2[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
        const float x = e1[1] * e2[2] - e1[2] * e2[1], y = e1[2] * e2[0] - e1[0] * e2[2],
                    z = e1[0] * e2[1] - e1[1] * e2[0];
        // s = 1 - A'/A = 1 - |cross| / (2A), inv_rest = 1 / (2A) precomputed: 0 for a degenerate face
        const float s = 1.0f - std::sqrt(x * x + y * y + z * z) * inv[f];
        face_out[f] = inv[f] > 0.0f ? std::max(s, -1.0f) : 0.0f;
      }
    };
    pool.run((F + chunk - 1) / chunk, faces);
    auto vertices = [&](size_t c, unsigned) {
      for (size_t v = c * chunk; v < std::min(V, (c + 1) * chunk); ++v) {
        float sum = 0.0f;
        for (uint32_t e = offsets[v]; e < offsets[v + 1]; ++e)
          sum += entries[e].weight * face[entries[e].face];
        out[v] = std::clamp(sum, -1.0f, 1.0f);
      }
    };
    pool.run((V + chunk - 1) / chunk, vertices);
  }
};

void BM_weights(benchmark::State& state, Order order, wr::Precision precision) {
  const Scene& s = scene(state.range(0), order);
  const unsigned threads = unsigned(state.range(1));
  wr::ThreadPool pool(threads);
  wr::WeightScratch scratch(s.topology, pool.size());
  std::vector<float> out(s.tube.vertex_count());
  const size_t faces = s.topology.face_count();
  out.resize(s.topology.vertex_count());
  wr::WeightParams params;
  params.precision = precision;
  const bool compact = precision == wr::Precision::compact;
  // compact: the exact frame, same run, is its baseline (time and largest difference), and its own
  // one-thread result the bits it must repeat
  std::vector<float> one_thread = s.single_thread_result, exact_out(out.size());
  double exact_s = 1e30, compact_s = 1e30;
  if (compact) {
    wr::WeightScratch one(s.topology, 1);
    wr::compute_weights(one_thread, {}, s.topology, s.deformed.data(), 0, params, one);
    // Alternating rounds of 5 frames of each, best of all: the two see the same noise.
    for (int round = 0; round < 3; ++round) {
      exact_s =
          std::min(exact_s, best_of(5, [&] {
                     wr::compute_weights(exact_out, {}, s.topology, s.deformed.data(), 0, {}, scratch, &pool);
                     benchmark::ClobberMemory();
                   }));
      compact_s =
          std::min(compact_s, best_of(5, [&] {
                     wr::compute_weights(out, {}, s.topology, s.deformed.data(), 0, params, scratch, &pool);
                     benchmark::ClobberMemory();
                   }));
    }
  }

  const double floor_s = best_of(20, [&] {
    streaming_floor(out.data(), s.deformed.data(), out.size(), pool);
    benchmark::ClobberMemory();
  });
  const FrameBytes stages = frame_bytes(s.topology, precision);
  const double bytes = stages.total();
  const double traffic_s = traffic_floor(bytes, pool);
  Plain plain(s.topology);
  std::vector<float> plain_out(out.size());
  const double plain_s = best_of(15, [&] {
    plain.run(plain_out.data(), s.topology, s.deformed.data(), pool);
    benchmark::ClobberMemory();
  });
  const int naive_repeats = faces >= 1000000 ? 2 : 5;
  std::vector<float> naive_out(out.size());
  const double naive_s = best_of(naive_repeats, [&] {
    wr::reference_weights(naive_out, {}, s.reference, s.deformed.data(), 0, {});
    benchmark::ClobberMemory();
  });

  double total = 0.0, best = 1e30;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    wr::compute_weights(out, {}, s.topology, s.deformed.data(), 0, params, scratch, &pool);
    benchmark::ClobberMemory();
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    total += t;
    best = std::min(best, t);
  }
  const double mean = total / double(state.iterations());
  state.counters["ns_per_triangle"] = mean * 1e9 / double(faces);
  state.counters["ratio_to_floor"] = mean / floor_s;
  state.counters["speedup_vs_naive"] = naive_s / mean;
  state.counters["speedup_vs_plain"] = plain_s / mean;
  state.counters["plain_ms"] = plain_s * 1e3;
  float plain_diff = 0.0f;  // the baseline computes the same weights (gains 1, no bias)
  for (size_t v = 0; v < out.size(); ++v) plain_diff = std::max(plain_diff, std::fabs(plain_out[v] - out[v]));
  state.counters["plain_max_diff"] = plain_diff;
  state.counters["floor_ms"] = floor_s * 1e3;
  state.counters["bytes_per_triangle"] = bytes / double(faces);
  state.counters["bytes_faces"] = stages.faces / double(faces);  // per triangle, stage by stage
  state.counters["bytes_gather"] = stages.gather / double(faces);
  state.counters["bytes_finish"] = stages.finish / double(faces);
  state.counters["bytes_shared"] = stages.shared / double(faces);
  state.counters["bytes_io"] = stages.io / double(faces);
  state.counters["traffic_ms"] = traffic_s * 1e3;
  state.counters["best_to_traffic"] = best / traffic_s;
  state.counters["naive_ms"] = naive_s * 1e3;
  state.counters["best_ms"] = best * 1e3;
  state.counters["bit_identical"] =
      std::memcmp(out.data(), one_thread.data(), out.size() * sizeof(float)) == 0 ? 1 : 0;
  if (compact) {
    float diff = 0.0f;
    for (size_t v = 0; v < out.size(); ++v) diff = std::max(diff, std::fabs(exact_out[v] - out[v]));
    state.counters["exact_ms"] = exact_s * 1e3;
    state.counters["speedup_vs_exact"] = exact_s / compact_s;
    state.counters["exact_max_diff"] = diff;
    state.counters["exact_bytes_per_triangle"] = frame_bytes(s.topology).total() / double(faces);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(faces));
}

BENCHMARK_CAPTURE(BM_weights, generated, Order::generated, wr::Precision::exact)
    ->Name("weights")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{10000, 100000, 1000000, 4000000}, {1, 2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_weights, shuffled, Order::shuffled, wr::Precision::exact)
    ->Name("weights_shuffled")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{1000000}, {2}})
    ->Unit(benchmark::kMillisecond);
#if WRINKLES_BENCH_HAVE_IO
BENCHMARK_CAPTURE(BM_weights, blender, Order::blender, wr::Precision::exact)
    ->Name("weights_blender")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{1000000}, {2}})
    ->Unit(benchmark::kMillisecond);
#endif
// Precision::compact on the same meshes: speedup_vs_exact, exact_max_diff and exact_bytes_per_triangle
// compare it with the exact frame in the same run.
BENCHMARK_CAPTURE(BM_weights, compact, Order::generated, wr::Precision::compact)
    ->Name("weights_compact")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{10000, 1000000, 4000000}, {2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_weights, compact_shuffled, Order::shuffled, wr::Precision::compact)
    ->Name("weights_compact_shuffled")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{1000000}, {2}})
    ->Unit(benchmark::kMillisecond);
#if WRINKLES_BENCH_HAVE_IO
BENCHMARK_CAPTURE(BM_weights, compact_blender, Order::blender, wr::Precision::compact)
    ->Name("weights_compact_blender")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{1000000}, {2}})
    ->Unit(benchmark::kMillisecond);
#endif

#if WRINKLES_BENCH_HAVE_IO
// The previous formulation of skinning, kept here as the same-run reference: float sums of float
// products, positions relative to the skeleton root (joint matrices as io::skinning_pose gives them
// but without the anchor), one float rounding per operation.
void float_skinning(const wr::io::Scene& scene, int node, const wr::io::SkinningPose& pose,
                    std::vector<float>& out) {
  const wr::io::Mesh& mesh = scene.meshes[size_t(scene.nodes[size_t(node)].mesh)];
  out.clear();
  for (const wr::io::Primitive& prim : mesh.primitives)
    for (size_t v = 0; v < prim.vertex_count; ++v) {
      const float x = prim.positions[3 * v], y = prim.positions[3 * v + 1], z = prim.positions[3 * v + 2];
      float r[3] = {0, 0, 0};
      for (uint32_t k = 0; k < prim.influences; ++k) {
        const float w = prim.weights[v * prim.influences + k];
        const uint16_t j = prim.joints[v * prim.influences + k];
        if (w == 0 || j >= pose.joint_matrices.size()) continue;
        const wr::io::Mat4& m = pose.joint_matrices[j];
        for (size_t c = 0; c < 3; ++c) r[c] += w * (m[c] * x + m[4 + c] * y + m[8 + c] * z + m[12 + c]);
      }
      for (size_t c = 0; c < 3; ++c) out.push_back(r[c] * pose.inv_scale);
    }
}

// CPU deformation of Blender's character at t = 0.5 (every deformed node): io::deform_instance
// (double per vertex, relative to each mesh's anchor) against the float formulation above and against
// the weights frame of the same meshes, same run, one thread.
void BM_deform(benchmark::State& state) {
  wr::io::Scene scene;
  if (!wr::io::load_gltf(std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/character.glb", scene))
    std::abort();
  wr::io::Pose pose;
  wr::io::evaluate_pose(scene, 0, 0.5f, pose);
  const std::vector<int> nodes = wr::io::deformed_instances(scene);
  std::vector<wr::io::SkinningPose> poses;
  std::vector<wr::Topology> topologies(nodes.size());
  std::vector<std::vector<float>> deformed(nodes.size()), weights(nodes.size());
  size_t vertices = 0;
  for (size_t i = 0; i < nodes.size(); ++i) {
    poses.push_back(wr::io::skinning_pose(scene, nodes[i], pose));
    std::vector<std::string> warnings;
    const wr::io::InstanceMesh inst =
        wr::io::make_instance_mesh(scene, nodes[i], wr::io::BiasSource::none, warnings);
    if (!wr::build_topology(topologies[i], inst.indices, inst.rest.data(), inst.vertex_count(), 0))
      std::abort();
    weights[i].resize(inst.vertex_count());
    vertices += inst.vertex_count();
  }
  std::vector<wr::WeightScratch> scratches;
  for (const wr::Topology& t : topologies) scratches.emplace_back(t, 1);
  std::vector<std::vector<float>> parts;
  const double float_s = best_of(50, [&] {
    for (size_t i = 0; i < nodes.size(); ++i) float_skinning(scene, nodes[i], poses[i], deformed[i]);
    benchmark::ClobberMemory();
  });
  const double weights_s = best_of(50, [&] {
    for (size_t i = 0; i < nodes.size(); ++i)
      wr::compute_weights(weights[i], {}, topologies[i], deformed[i].data(), 0, {}, scratches[i]);
    benchmark::ClobberMemory();
  });
  double best = 1e30;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (int node : nodes) wr::io::deform_instance(scene, node, pose, parts);
    benchmark::ClobberMemory();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  state.counters["vertices"] = double(vertices);
  state.counters["best_us"] = best * 1e6;
  state.counters["float_reference_us"] = float_s * 1e6;
  state.counters["ratio_to_float"] = best / float_s;
  state.counters["weights_frame_us"] = weights_s * 1e6;
}
BENCHMARK(BM_deform)->Name("deform_character")->Unit(benchmark::kMicrosecond);
#endif

// ---- the cost of each option beyond the talk (strain.h) --------------------------------------------
#if WRINKLES_BENCH_HAVE_IO
// weights_io_order/1000000/threads:2: the 1M sleeve written to .glb twice, in make_tube's vertex
// order and shuffled (faces and vertices, as an unoptimised export leaves them), each loaded by
// load_gltf as the tool loads it (VertexOrder::when_scattered: the ordered file stays as it is, the
// shuffled one is reordered for the kernel), and the shuffled one also with the file's order kept. The three frames are timed in the same loop: shuffled_to_ordered is what a
// shuffled export costs through io, kept_to_ordered what it cost without the reordering.
void BM_io_order(benchmark::State& state) {
  const int64_t triangles = state.range(0);
  wr::ThreadPool pool(unsigned(state.range(1)));
  const uint32_t segments = 500, rings = uint32_t(triangles / (2 * segments)) + 1;
  struct Case {
    wr::io::InstanceMesh mesh;
    std::vector<float> deformed;
    wr::Topology topology;
    std::unique_ptr<wr::WeightScratch> scratch;
    std::vector<float> out;
    double total = 0;
  };
  Case cases[3];  // ordered, shuffled (reordered on load: the default), shuffled in the file's order
  const std::string dir =
      std::filesystem::temp_directory_path() / ("wrinkles-bench-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 3; ++i) {
    wr::TubeMesh tube = wr::make_tube({.rings = rings, .segments = segments});
    if (i > 0) wr::shuffle_tube(tube, 7);
    std::vector<float> bent(tube.positions.size());
    wr::bend_tube(bent.data(), tube, 60.0f);
    wr::io::ExportScene e;
    e.positions = tube.positions;
    e.indices = tube.indices;
    const std::string path = dir + "/tube" + std::to_string(i) + ".glb";
    wr::io::Scene scene;
    if (!wr::io::write_glb(path, e) ||
        !wr::io::load_gltf(
            path, scene,
            {.vertex_order = i < 2 ? wr::io::VertexOrder::when_scattered : wr::io::VertexOrder::file}))
      std::abort();
    std::vector<std::string> warnings;
    Case& c = cases[i];
    c.mesh = wr::io::make_instance_mesh(scene, 0, wr::io::BiasSource::none, warnings);
    const std::vector<uint32_t> order = wr::io::file_order(scene, c.mesh);
    c.deformed.resize(bent.size());
    for (size_t k = 0; k < order.size(); ++k)
      for (int a = 0; a < 3; ++a) c.deformed[3 * order[k] + a] = bent[3 * k + a];
    if (!wr::build_topology(c.topology, c.mesh.indices, c.mesh.rest.data(), c.mesh.vertex_count(), 0))
      std::abort();
    c.scratch = std::make_unique<wr::WeightScratch>(c.topology, pool.size());
    c.out.resize(c.mesh.vertex_count());
  }
  std::filesystem::remove_all(dir);
  for (auto _ : state)
    for (Case& c : cases) {
      const auto t0 = Clock::now();
      wr::compute_weights(c.out, {}, c.topology, c.deformed.data(), 0, {}, *c.scratch, &pool);
      benchmark::ClobberMemory();
      c.total += std::chrono::duration<double>(Clock::now() - t0).count();
    }
  const double n = double(state.iterations());
  state.counters["ordered_ms"] = cases[0].total / n * 1e3;
  state.counters["shuffled_ms"] = cases[1].total / n * 1e3;
  state.counters["kept_ms"] = cases[2].total / n * 1e3;
  state.counters["shuffled_to_ordered"] = cases[1].total / cases[0].total;
  state.counters["kept_to_ordered"] = cases[2].total / cases[0].total;
}
BENCHMARK(BM_io_order)
    ->Name("weights_io_order")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{1000000}, {2}})
    ->Unit(benchmark::kMillisecond);
#endif

// strain/<option>/<triangles>/threads:<n>: compute_strain with one option set, against the plain
// `area` frame (compute_weights) on the same mesh and pool, the two alternated in one loop:
// ratio_to_area = mean option frame / mean area frame. Temporal smoothing steps at 1/60 s.
// strain_shuffled/iterations_<n>/...: the iterations on the shuffled sleeve (the core API in a random
// vertex order, where the iterations' corner rows find no windows), against its own area frame.
const wr::StrainOptions kStrainCases[] = {
    {.measure = wr::Measure::area, .iterations = 1},
    {.measure = wr::Measure::area, .iterations = 4},
    {.measure = wr::Measure::area, .power = 0.5f},
    {.measure = wr::Measure::area, .attack = 0.05f, .release = 0.3f},
    {.measure = wr::Measure::edge},
    {.measure = wr::Measure::directional},
};
const char* const kStrainCaseNames[] = {"iterations_1", "iterations_4", "power",
                                        "temporal",     "edge",         "directional"};

void BM_strain(benchmark::State& state, int which, Order order) {
  const Scene& s = scene(state.range(0), order);
  const wr::StrainOptions& o = kStrainCases[which];
  wr::ThreadPool pool(unsigned(state.range(1)));
  wr::WeightScratch plain_scratch(s.topology, pool.size());
  wr::StrainTopology strain;
  if (!wr::build_strain(strain, s.topology, s.tube.positions.data(), 0, s.tube.uvs.data(), o.measure))
    std::abort();
  wr::StrainScratch scratch(s.topology, strain, pool.size());
  wr::TemporalState temporal;
  std::vector<float> out(s.tube.vertex_count() * strain.channels()), plain(s.tube.vertex_count());
  double option_total = 0, area_total = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    wr::compute_weights(plain, {}, s.topology, s.deformed.data(), 0, {}, plain_scratch, &pool);
    benchmark::ClobberMemory();
    auto t1 = Clock::now();
    wr::compute_strain(out, s.topology, strain, s.deformed.data(), 0, {}, o, scratch, &temporal, 1.0f / 60,
                       &pool);
    benchmark::ClobberMemory();
    auto t2 = Clock::now();
    area_total += std::chrono::duration<double>(t1 - t0).count();
    option_total += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t1).count());
  }
  const double n = double(state.iterations());
  state.counters["area_ms"] = area_total / n * 1e3;
  state.counters["option_ms"] = option_total / n * 1e3;
  state.counters["ratio_to_area"] = option_total / area_total;
  state.SetLabel(kStrainCaseNames[which]);
}

void register_strain_benchmarks() {
  for (int which = 0; which < int(std::size(kStrainCases)); ++which)
    benchmark::RegisterBenchmark((std::string("strain/") + kStrainCaseNames[which]).c_str(), BM_strain, which,
                                 Order::generated)
        ->ArgNames({"", "threads"})
        ->Args({1000000, 2})
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
  for (int which : {0, 1})  // iterations_1, iterations_4
    benchmark::RegisterBenchmark((std::string("strain_shuffled/") + kStrainCaseNames[which]).c_str(),
                                 BM_strain, which, Order::shuffled)
        ->ArgNames({"", "threads"})
        ->Args({1000000, 2})
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
}
const bool kStrainRegistered = (register_strain_benchmarks(), true);

// ---- preprocessing: build_topology, and loading the same topology cooked (topology.h) -------------
// topology/<triangles>: build_topology on the generated sleeve (ordered) or its shuffled copy, with
// counters load_ms (load_topology of its cooked bytes, same run) and cooked_mb.
void BM_topology(benchmark::State& state, Order order) {
  const Scene& s = scene(state.range(0), order);
  const std::vector<unsigned char> cooked = wr::save_topology(s.topology);
  wr::Topology loaded;
  const double load_s = best_of(3, [&] {
    if (!wr::load_topology(loaded, cooked)) std::abort();
    benchmark::ClobberMemory();
  });
  double total = 0.0;
  for (auto _ : state) {
    wr::Topology t;
    const auto t0 = Clock::now();
    if (!wr::build_topology(t, s.tube.indices, s.tube.positions.data(), s.tube.vertex_count(), 0))
      std::abort();
    benchmark::ClobberMemory();
    total += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  state.counters["build_ms"] = total / double(state.iterations()) * 1e3;
  state.counters["load_ms"] = load_s * 1e3;
  state.counters["cooked_mb"] = double(cooked.size()) / 1e6;
  state.counters["cooked_bytes_per_face"] = double(cooked.size()) / double(s.topology.face_count());
}
BENCHMARK_CAPTURE(BM_topology, generated, Order::generated)
    ->Name("topology")
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_topology, shuffled, Order::shuffled)
    ->Name("topology_shuffled")
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond);

// ---- composite -----------------------------------------------------------------------------------
// A 2048 x 2048 bake: RGB8 base, stretch and compress maps, two RGBA8 masks (8 regions), 8-bit RGB out.
// composite/<size>/threads:<n>: masks are 8 soft blobs (a face rig's regions) covering about a third
// of the texels; composite_full/...: every texel inside every region (the worst case).
// Counters: mtexel_per_s, and ratio_to_memcpy = composite time / time to memcpy the same bytes (every
// input and the output) on the same pool (as many threads), measured in the same run.
struct Bake {
  uint32_t size;
  std::vector<uint8_t> base, stretch, compress, masks[2], out;
};

const Bake& bake(uint32_t size, bool full) {
  static std::map<std::pair<uint32_t, bool>, std::unique_ptr<Bake>> cache;
  auto& slot = cache[{size, full}];
  if (slot) return *slot;
  slot = std::make_unique<Bake>();
  Bake& b = *slot;
  b.size = size;
  const size_t n = size_t(size) * size;
  b.base.resize(3 * n);
  b.stretch.resize(3 * n);
  b.compress.resize(3 * n);
  b.out.resize(3 * n);
  b.masks[0].resize(4 * n);
  b.masks[1].resize(4 * n);
  uint32_t state = 12345;
  auto noise = [&] {
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1 << 24) - 0.5f;
  };
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x) {
      const size_t i = size_t(y) * size + x;
      uint32_t c[3];
      wr::encode_normal(wr::normalize_or_up({0.3f * noise(), 0.3f * noise(), 1.0f}), 255, c);  // pores
      for (int k = 0; k < 3; ++k) b.base[3 * i + k] = uint8_t(c[k]);
      const float fold = std::sin(float(y) * 0.05f);  // folds across (compress), lines along (stretch)
      wr::encode_normal(wr::normalize_or_up({0.0f, 0.8f * fold, 1.0f}), 255, c);
      for (int k = 0; k < 3; ++k) b.compress[3 * i + k] = uint8_t(c[k]);
      wr::encode_normal(wr::normalize_or_up({0.4f * std::sin(float(x) * 0.3f), 0.0f, 1.0f}), 255, c);
      for (int k = 0; k < 3; ++k) b.stretch[3 * i + k] = uint8_t(c[k]);
      for (int r = 0; r < 8; ++r) {
        const float cx = float(size) * (0.2f + 0.2f * float(r % 4)),
                    cy = float(size) * (0.3f + 0.4f * float(r / 4));
        const float d2 = ((float(x) - cx) * (float(x) - cx) + (float(y) - cy) * (float(y) - cy)) /
                         (0.012f * float(size) * float(size));
        const float m = full ? 1.0f : std::max(0.0f, 1.0f - d2);
        b.masks[r / 4][4 * i + r % 4] = uint8_t(m * 255.0f + 0.5f);
      }
    }
  return b;
}

void BM_composite(benchmark::State& state, bool full) {
  const uint32_t size = uint32_t(state.range(0));
  const Bake& b = bake(size, full);
  wr::ThreadPool pool(unsigned(state.range(1)));
  const float weights[8] = {0.8f, -0.6f, 1.0f, -1.0f, 0.3f, -0.2f, 0.5f, 0.9f};
  float a[16];
  for (int r = 0; r < 8; ++r) wr::signed_weight_to_map_weights(weights[r], &a[2 * r]);
  const wr::ImageView maps[2] = {{b.stretch.data(), size, size, 3, 8, 0},
                                 {b.compress.data(), size, size, 3, 8, 0}};
  const wr::ImageView masks[2] = {{b.masks[0].data(), size, size, 4, 8, 0},
                                  {b.masks[1].data(), size, size, 4, 8, 0}};
  const wr::CompositeDesc desc{{b.base.data(), size, size, 3, 8, 0}, maps, masks, a};
  std::vector<uint8_t> out(b.out.size());
  const wr::OutputImage target{out.data(), size, size, 3, 8, 0};

  const size_t bytes = b.base.size() * 3 + b.masks[0].size() * 2 + out.size();
  std::vector<uint8_t> from(bytes, 1), to(bytes);
  // The floor on the same pool as the bake: memcpy in 1 MiB pieces spread over its threads.
  const size_t piece = size_t(1) << 20;
  auto copy = [&](size_t c, unsigned) {
    std::memcpy(to.data() + c * piece, from.data() + c * piece, std::min(piece, bytes - c * piece));
  };
  const double memcpy_s = best_of(10, [&] {
    pool.run((bytes + piece - 1) / piece, copy);
    benchmark::ClobberMemory();
  });
  double total = 0.0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    wr::composite(target, desc, &pool);
    benchmark::ClobberMemory();
    total += std::chrono::duration<double>(Clock::now() - t0).count();
  }
  const double mean = total / double(state.iterations());
  state.counters["mtexel_per_s"] = double(size) * size / mean / 1e6;
  state.counters["ratio_to_memcpy"] = mean / memcpy_s;
  state.counters["memcpy_ms"] = memcpy_s * 1e3;
}

BENCHMARK_CAPTURE(BM_composite, masked, false)
    ->Name("composite")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{2048}, {1, 2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_composite, full, true)
    ->Name("composite_full")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{2048}, {1, 2}})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
