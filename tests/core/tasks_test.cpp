// The frame as tasks for a caller's job system (weights.h, WeightTasks), and threads owned by the
// caller: every result is compared with compute_weights on one thread, bit for bit (the contract is
// bit-identical for any thread count, order and worker numbering).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

#include "wrinkles/procedural.h"
#include "wrinkles/strain.h"
#include "wrinkles/weights.h"

namespace wr {
namespace {

struct Case {
  TubeMesh tube;
  Topology topology;
  std::vector<float> bent;
};

// Small blocks (512 faces) so that a mesh of a few thousand faces has many tasks and shared groups.
Case make_case(uint32_t rings, uint32_t segments, float degrees) {
  Case c;
  c.tube = make_tube({.rings = rings, .segments = segments});
  EXPECT_TRUE(build_topology(c.topology, c.tube.indices, c.tube.positions.data(), c.tube.vertex_count(), 0,
                             {.block_faces = 512}));
  c.bent.resize(c.tube.positions.size());
  bend_tube(c.bent.data(), c.tube, degrees);
  return c;
}

std::vector<float> serial(const Case& c, const std::vector<float>& deformed,
                          std::vector<float>* faces = nullptr) {
  WeightScratch scratch(c.topology, 1);
  std::vector<float> out(c.topology.vertex_count());
  std::vector<float> face(faces ? c.topology.face_count() : 0);
  compute_weights(out, face, c.topology, deformed.data(), 0, {.gain_stretch = 0.7f}, scratch);
  if (faces) *faces = face;
  return out;
}

TEST(WeightTasks, AnyOrderAndWorkerNumberingGivesTheSameBits) {
  const Case c = make_case(60, 40, 70.0f);
  std::vector<float> want_faces;
  const std::vector<float> want = serial(c, c.bent, &want_faces);
  WeightScratch scratch(c.topology, 3);
  std::vector<float> got(c.topology.vertex_count(), -7.0f), faces(c.topology.face_count());
  const WeightTasks tasks =
      begin_weights(got, faces, c.topology, c.bent.data(), 0, {.gain_stretch = 0.7f}, scratch);
  ASSERT_GT(tasks.block_count(), 4u);
  std::vector<size_t> order(tasks.block_count());
  std::iota(order.begin(), order.end(), size_t(0));
  std::shuffle(order.begin(), order.end(), std::mt19937(5));
  for (size_t i = 0; i < order.size(); ++i) tasks.run_block(order[i], unsigned(i % 3));
  std::vector<size_t> shared(tasks.shared_count());
  std::iota(shared.begin(), shared.end(), size_t(0));
  std::reverse(shared.begin(), shared.end());
  for (size_t s : shared) tasks.run_shared(s);
  const FrameStats stats = tasks.finish();
  EXPECT_EQ(got, want);
  EXPECT_EQ(faces, want_faces);
  EXPECT_EQ(stats.skipped_faces, 0u);
}

// An engine-like job system: its own threads take task indices from a shared counter.
template <class F>
void parallel_for(unsigned threads, size_t count, F&& f) {
  std::atomic<size_t> next{0};
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < threads; ++w)
    pool.emplace_back([&, w] {
      for (size_t i; (i = next.fetch_add(1)) < count;) f(i, w);
    });
  for (std::thread& t : pool) t.join();
}

TEST(WeightTasks, OnTheCallersOwnThreads) {
  const Case c = make_case(80, 48, 95.0f);
  const std::vector<float> want = serial(c, c.bent);
  WeightScratch scratch(c.topology, 4);
  std::vector<float> got(c.topology.vertex_count());
  for (int frame = 0; frame < 20; ++frame) {
    std::fill(got.begin(), got.end(), 0.0f);
    const WeightTasks tasks =
        begin_weights(got, {}, c.topology, c.bent.data(), 0, {.gain_stretch = 0.7f}, scratch);
    parallel_for(4, tasks.block_count(), [&](size_t i, unsigned worker) { tasks.run_block(i, worker); });
    parallel_for(4, tasks.shared_count(), [&](size_t i, unsigned) { tasks.run_shared(i); });
    tasks.finish();
    ASSERT_EQ(got, want) << "frame " << frame;
  }
}

TEST(WeightTasks, NonFiniteFrameIsFinishedLikeComputeWeights) {
  const Case c = make_case(30, 20, 40.0f);
  std::vector<float> deformed = c.bent;
  deformed[3 * 17 + 1] = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> want = serial(c, deformed);
  WeightScratch scratch(c.topology, 2);
  std::vector<float> got(c.topology.vertex_count());
  const WeightTasks tasks =
      begin_weights(got, {}, c.topology, deformed.data(), 0, {.gain_stretch = 0.7f}, scratch);
  parallel_for(2, tasks.block_count(), [&](size_t i, unsigned worker) { tasks.run_block(i, worker); });
  parallel_for(2, tasks.shared_count(), [&](size_t i, unsigned) { tasks.run_shared(i); });
  const FrameStats stats = tasks.finish();
  EXPECT_EQ(stats.nonfinite_positions, 1u);
  EXPECT_EQ(got, want);
}

// Distinct topologies and scratches on different threads at once (the embedding contract, docs/architecture.md), and two
// threads sharing one ThreadPool, each with its own scratch.
TEST(WeightTasks, DistinctTopologiesOnDifferentThreadsAtOnce) {
  const Case a = make_case(70, 30, 60.0f), b = make_case(50, 44, -35.0f);
  const std::vector<float> want_a = serial(a, a.bent), want_b = serial(b, b.bent);
  ThreadPool shared_pool(2);
  std::atomic<int> mismatches{0};
  auto worker = [&](const Case& c, const std::vector<float>& want, bool use_pool) {
    WeightScratch scratch(c.topology, use_pool ? shared_pool.size() : 1);
    std::vector<float> out(c.topology.vertex_count());
    for (int frame = 0; frame < 60; ++frame) {
      compute_weights(out, {}, c.topology, c.bent.data(), 0, {.gain_stretch = 0.7f}, scratch,
                      use_pool ? &shared_pool : nullptr);
      mismatches += out != want;
    }
  };
  std::thread t1(worker, std::cref(a), std::cref(want_a), false),
      t2(worker, std::cref(b), std::cref(want_b), false);
  std::thread t3(worker, std::cref(a), std::cref(want_a), true),
      t4(worker, std::cref(b), std::cref(want_b), true);
  t1.join();
  t2.join();
  t3.join();
  t4.join();
  EXPECT_EQ(mismatches.load(), 0);
}

// The beyond-the-talk frame as tasks: for every measure and option, several frames (temporal
// smoothing carries state from frame to frame) on four threads of the caller's, each stage's tasks in
// whatever order the threads take them, against compute_strain on one thread, bit for bit.
TEST(StrainTasks, EveryOptionOnTheCallersOwnThreadsGivesComputeStrainsBits) {
  const Case c = make_case(60, 40, 70.0f);
  const StrainOptions cases[] = {
      {},  // plain: compute_weights' own tasks
      {.iterations = 2},
      {.power = 0.5f},
      {.attack = 0.05f, .release = 0.2f},
      {.measure = Measure::edge},
      {.measure = Measure::edge, .iterations = 1, .power = 0.7f},
      {.measure = Measure::directional},
      {.measure = Measure::directional, .iterations = 3, .attack = 0.1f},
  };
  const WeightParams params{.gain_stretch = 0.7f, .gain_compress = 1.4f};
  for (const StrainOptions& o : cases) {
    StrainTopology strain;
    ASSERT_TRUE(build_strain(strain, c.topology, c.tube.positions.data(), 0, c.tube.uvs.data(), o.measure));
    const size_t n = c.topology.vertex_count() * strain.channels();
    StrainScratch one(c.topology, strain, 1), four(c.topology, strain, 4);
    TemporalState want_state, got_state;
    std::vector<float> want(n), got(n), deformed(c.bent.size());
    for (int frame = 0; frame < 4; ++frame) {
      bend_tube(deformed.data(), c.tube, 20.0f * float(frame + 1));
      const float dt = frame ? 1.0f / 60.0f : 0.0f;
      const FrameStats want_stats =
          compute_strain(want, c.topology, strain, deformed.data(), 0, params, o, one, &want_state, dt);
      std::fill(got.begin(), got.end(), -7.0f);
      const StrainTasks tasks =
          begin_strain(got, c.topology, strain, deformed.data(), 0, params, o, four, &got_state, dt);
      for (size_t stage = 0; stage < tasks.stage_count(); ++stage)
        parallel_for(4, tasks.task_count(stage),
                     [&](size_t i, unsigned worker) { tasks.run(stage, i, worker); });
      const FrameStats got_stats = tasks.finish();
      ASSERT_EQ(got, want) << "measure " << to_string(o.measure) << ", iterations " << o.iterations
                           << ", frame " << frame;
      EXPECT_EQ(got_stats.skipped_faces, want_stats.skipped_faces);
      EXPECT_EQ(got_stats.nonfinite_positions, want_stats.nonfinite_positions);
    }
  }
}

TEST(StrainTasks, StagesFollowTheOptions) {
  const Case c = make_case(20, 16, 30.0f);
  StrainTopology edge;
  ASSERT_TRUE(build_strain(edge, c.topology, c.tube.positions.data(), 0, nullptr, Measure::edge));
  StrainScratch scratch(c.topology, edge, 1);
  std::vector<float> out(c.topology.vertex_count());
  // The edge measure (2 stages), 3 iterations (2 each), the response (1).
  EXPECT_EQ(begin_strain(out, c.topology, edge, c.bent.data(), 0, {},
                         {.measure = Measure::edge, .iterations = 3}, scratch, nullptr, 0)
                .stage_count(),
            9u);
  // Plain options on an area strain topology: compute_weights' two stages and its finish.
  StrainTopology area;
  ASSERT_TRUE(build_strain(area, c.topology, c.tube.positions.data(), 0, nullptr, Measure::area));
  StrainScratch area_scratch(c.topology, area, 1);
  const StrainTasks plain =
      begin_strain(out, c.topology, area, c.bent.data(), 0, {}, {}, area_scratch, nullptr, 0);
  EXPECT_EQ(plain.stage_count(), 3u);
  EXPECT_EQ(plain.task_count(2), 1u);
  // A measure that is not the strain topology's stops (Contract.StrainOptionsOfAnotherMeasureOrOutOfRangeStop).
}

TEST(WeightTasks, EmptyTopologyHasNoTasks) {
  Topology t;
  ASSERT_TRUE(build_topology(t, {}, nullptr, 0, 0));
  WeightScratch scratch(t, 1);
  const WeightTasks tasks = begin_weights({}, {}, t, nullptr, 0, {}, scratch);
  EXPECT_EQ(tasks.block_count(), 0u);
  EXPECT_EQ(tasks.shared_count(), 0u);
  EXPECT_EQ(tasks.finish().skipped_faces, 0u);
}

}  // namespace
}  // namespace wr
