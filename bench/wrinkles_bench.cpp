// wrinkles_bench: per-frame dynamic wrinkle weights on generated sleeves (procedural.h) of 10k to 4M
// triangles. Each weights/<triangles>/threads:<n> case also measures, in the same run and on the same
// mesh, a streaming floor (read one float3, write one float per vertex, on the same threads) and the
// naive reference (the talk done literally, one thread), and reports
//   ns_per_triangle   the optimised frame time / triangles
//   ratio_to_floor    optimised frame time / floor time        (lower is better, 1 = the floor)
//   speedup_vs_naive  naive frame time / optimised frame time  (higher is better)
//   bit_identical     1 if the result equals the 1-thread result bit for bit
// Run: build/wrinkles_bench --benchmark_format=json   (or --benchmark_filter=weights/1000000)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

#include "wrinkles/composite.h"
#include "wrinkles/masks.h"
#include "wrinkles/procedural.h"
#include "wrinkles/reference.h"
#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Scene {
  wr::TubeMesh tube;
  std::vector<float> deformed;
  wr::Topology topology;
  wr::ReferenceMesh reference;
  std::vector<float> single_thread_result;
};

// Sleeves with 2 * (rings - 1) * segments triangles.
const Scene& scene(int64_t triangles) {
  static std::map<int64_t, std::unique_ptr<Scene>> cache;
  auto& slot = cache[triangles];
  if (!slot) {
    uint32_t segments = 50;
    if (triangles >= 100000) segments = 250;
    if (triangles >= 1000000) segments = 500;
    if (triangles >= 4000000) segments = 1000;
    const uint32_t rings = uint32_t(triangles / (2 * segments)) + 1;
    slot = std::make_unique<Scene>();
    slot->tube = wr::make_tube({.rings = rings, .segments = segments});
    slot->deformed.resize(slot->tube.positions.size());
    wr::bend_tube(slot->deformed.data(), slot->tube, 60.0f);
    wr::build_topology(slot->topology, slot->tube.indices, slot->tube.positions.data(), slot->tube.vertex_count(), 0);
    slot->reference = wr::make_reference_mesh(slot->tube.indices, slot->tube.positions.data(),
                                              slot->tube.vertex_count(), 0, wr::Smoothing::angle);
    slot->single_thread_result.resize(slot->tube.vertex_count());
    wr::WeightScratch scratch(slot->topology, 1);
    wr::compute_weights(slot->single_thread_result, {}, slot->topology, slot->deformed.data(), 0, {}, scratch);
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

void BM_weights(benchmark::State& state) {
  const Scene& s = scene(state.range(0));
  const unsigned threads = unsigned(state.range(1));
  wr::ThreadPool pool(threads);
  wr::WeightScratch scratch(s.topology, pool.size());
  std::vector<float> out(s.tube.vertex_count());
  const size_t faces = s.topology.face_count();

  const double floor_s = best_of(20, [&] {
    streaming_floor(out.data(), s.deformed.data(), out.size(), pool);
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
    wr::compute_weights(out, {}, s.topology, s.deformed.data(), 0, {}, scratch, &pool);
    benchmark::ClobberMemory();
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    total += t;
    best = std::min(best, t);
  }
  const double mean = total / double(state.iterations());
  state.counters["ns_per_triangle"] = mean * 1e9 / double(faces);
  state.counters["ratio_to_floor"] = mean / floor_s;
  state.counters["speedup_vs_naive"] = naive_s / mean;
  state.counters["floor_ms"] = floor_s * 1e3;
  state.counters["naive_ms"] = naive_s * 1e3;
  state.counters["best_ms"] = best * 1e3;
  state.counters["bit_identical"] =
      std::memcmp(out.data(), s.single_thread_result.data(), out.size() * sizeof(float)) == 0 ? 1 : 0;
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(faces));
}

BENCHMARK(BM_weights)
    ->Name("weights")
    ->ArgNames({"", "threads"})
    ->ArgsProduct({{10000, 100000, 1000000, 4000000}, {1, 2}})
    ->Unit(benchmark::kMillisecond);

// ---- composite -----------------------------------------------------------------------------------
// A 2048 x 2048 bake: RGB8 base, stretch and compress maps, two RGBA8 masks (8 regions), 8-bit RGB out.
// composite/<size>/threads:<n>: masks are 8 soft blobs (a face rig's regions) covering about a third
// of the texels; composite_full/...: every texel inside every region (the worst case).
// Counters: mtexel_per_s, and ratio_to_memcpy = composite time / time to memcpy the same bytes (every
// input and the output), measured in the same run.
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
  b.base.resize(3 * n), b.stretch.resize(3 * n), b.compress.resize(3 * n), b.out.resize(3 * n);
  b.masks[0].resize(4 * n), b.masks[1].resize(4 * n);
  uint32_t state = 12345;
  auto noise = [&] { state = state * 1664525u + 1013904223u; return float(state >> 8) / float(1 << 24) - 0.5f; };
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
        const float cx = float(size) * (0.2f + 0.2f * float(r % 4)), cy = float(size) * (0.3f + 0.4f * float(r / 4));
        const float d2 = ((float(x) - cx) * (float(x) - cx) + (float(y) - cy) * (float(y) - cy)) / (0.012f * float(size) * float(size));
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
  const wr::ImageView maps[2] = {{b.stretch.data(), size, size, 3, 8, 0}, {b.compress.data(), size, size, 3, 8, 0}};
  const wr::ImageView masks[2] = {{b.masks[0].data(), size, size, 4, 8, 0}, {b.masks[1].data(), size, size, 4, 8, 0}};
  const wr::CompositeDesc desc{{b.base.data(), size, size, 3, 8, 0}, maps, masks, a};
  std::vector<uint8_t> out(b.out.size());
  const wr::OutputImage target{out.data(), size, size, 3, 8, 0};

  const size_t bytes = b.base.size() * 3 + b.masks[0].size() * 2 + out.size();
  std::vector<uint8_t> from(bytes, 1), to(bytes);
  const double memcpy_s = best_of(10, [&] {
    std::memcpy(to.data(), from.data(), bytes);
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
