// Caller mistakes that a cheap check can see stop the program with a message naming the rule, in
// every build type (the library is built without assert() in Release: these checks do not use it).
// Each death test runs the mistake in a forked child and matches its stderr line (the "fast" style:
// no re-exec, so it runs under qemu-user too).
#include <gtest/gtest.h>

#include <vector>

#include "wrinkles/procedural.h"
#include "wrinkles/strain.h"
#include "wrinkles/weights.h"

namespace wr {
namespace {

struct Mesh {
  TubeMesh tube;
  Topology topology;
};

Mesh make_mesh(uint32_t rings, uint32_t segments, uint32_t block_faces) {
  Mesh m;
  m.tube = make_tube({.rings = rings, .segments = segments});
  EXPECT_TRUE(build_topology(m.topology, m.tube.indices, m.tube.positions.data(), m.tube.vertex_count(), 0,
                             {.block_faces = block_faces}));
  return m;
}

TEST(Contract, AWorkerBeyondTheScratchStops) {
  const Mesh m = make_mesh(40, 30, 512);
  WeightScratch scratch(m.topology, 2);
  std::vector<float> out(m.topology.vertex_count());
  const WeightTasks tasks = begin_weights(out, {}, m.topology, m.tube.positions.data(), 0, {}, scratch);
  ASSERT_GT(tasks.block_count(), 1u);
  tasks.run_block(0, 1);  // the last worker the scratch has: fine
  EXPECT_DEATH(tasks.run_block(0, 5), "run_block: caller error: worker index beyond the scratch");
  EXPECT_DEATH(tasks.run_block(tasks.block_count(), 0), "block task index beyond block_count");
  EXPECT_DEATH(tasks.run_shared(tasks.shared_count()), "shared task index beyond shared_count");
}

TEST(Contract, AScratchOfAnotherTopologyStops) {
  const Mesh small = make_mesh(4, 6, 0), large = make_mesh(60, 40, 512);
  WeightScratch scratch(small.topology, 2);
  std::vector<float> out(large.topology.vertex_count());
  EXPECT_FALSE(scratch.fits(large.topology));
  EXPECT_DEATH(begin_weights(out, {}, large.topology, large.tube.positions.data(), 0, {}, scratch),
               "scratch was sized for another topology");
  EXPECT_DEATH(compute_weights(out, {}, large.topology, large.tube.positions.data(), 0, {}, scratch),
               "scratch was sized for another topology");
  WeightScratch none;
  EXPECT_DEATH(compute_weights(out, {}, large.topology, large.tube.positions.data(), 0, {}, none),
               "scratch was sized for another topology");
  // A scratch is only memory: one built for a topology of the same block structure serves it too.
  const Mesh twin = make_mesh(60, 40, 512);
  WeightScratch twin_scratch(twin.topology, 1);
  EXPECT_TRUE(twin_scratch.fits(large.topology));
}

TEST(Contract, SpansOfAnotherSizeStop) {
  const Mesh m = make_mesh(8, 8, 0);
  WeightScratch scratch(m.topology, 1);
  std::vector<float> short_out(m.topology.vertex_count() - 1), out(m.topology.vertex_count()), faces(3);
  EXPECT_DEATH(compute_weights(short_out, {}, m.topology, m.tube.positions.data(), 0, {}, scratch),
               "vertex_weights must hold topology.vertex_count");
  EXPECT_DEATH(compute_weights(out, faces, m.topology, m.tube.positions.data(), 0, {}, scratch),
               "face_weights must be empty or hold");
  EXPECT_DEATH(compute_weights(out, {}, m.topology, m.tube.positions.data(), 6, {}, scratch),
               "position stride");
  EXPECT_DEATH(compute_weights(out, {}, m.topology, m.tube.positions.data(), 0, {.bias_stride = 2}, scratch),
               "bias stride");
  EXPECT_DEATH(compute_weights(out, {}, m.topology, nullptr, 0, {}, scratch), "deformed positions are null");
}

TEST(Contract, TooFewThreadsForThePoolStops) {
  const Mesh m = make_mesh(8, 8, 0);
  WeightScratch scratch(m.topology, 1);
  std::vector<float> out(m.topology.vertex_count());
  EXPECT_DEATH(
      {
        ThreadPool pool(2);
        compute_weights(out, {}, m.topology, m.tube.positions.data(), 0, {}, scratch, &pool);
      },
      "fewer threads than the pool");
}

TEST(Contract, AStrainScratchOfAnotherTopologyStops) {
  const Mesh small = make_mesh(4, 6, 0), large = make_mesh(12, 10, 0);
  StrainTopology strain_small, strain_large;
  ASSERT_TRUE(
      build_strain(strain_small, small.topology, small.tube.positions.data(), 0, nullptr, Measure::edge));
  ASSERT_TRUE(
      build_strain(strain_large, large.topology, large.tube.positions.data(), 0, nullptr, Measure::edge));
  StrainScratch scratch(small.topology, strain_small, 1);
  std::vector<float> out(large.topology.vertex_count());
  const StrainOptions options{.measure = Measure::edge};
  EXPECT_DEATH(compute_strain(out, large.topology, strain_large, large.tube.positions.data(), 0, {}, options,
                              scratch, nullptr, 0.0f),
               "strain scratch was sized for another topology");
  StrainScratch right(large.topology, strain_large, 1);
  EXPECT_DEATH(compute_strain(out, large.topology, strain_small, large.tube.positions.data(), 0, {}, options,
                              right, nullptr, 0.0f),
               "strain topology was built for another topology");
  // The same mesh in another smoothing mode has other groups: its strain topology indexes them.
  Topology by_vertex;
  ASSERT_TRUE(build_topology(by_vertex, large.tube.indices, large.tube.positions.data(),
                             large.tube.vertex_count(), 0, {.smoothing = Smoothing::vertex_index}));
  StrainScratch by_vertex_scratch(by_vertex, strain_large, 1);
  EXPECT_DEATH(compute_strain(out, by_vertex, strain_large, large.tube.positions.data(), 0, {},
                              {.measure = Measure::edge, .iterations = 1}, by_vertex_scratch, nullptr, 0.0f),
               "strain topology was built for another topology");
}

// Options of another measure than the strain topology's, out of range, or an output of another size
// are the caller's mistakes too: they stop, as compute_weights' do (once they gave zeros).
TEST(Contract, StrainOptionsOfAnotherMeasureOrOutOfRangeStop) {
  const Mesh m = make_mesh(6, 6, 0);
  StrainTopology edge;
  ASSERT_TRUE(build_strain(edge, m.topology, m.tube.positions.data(), 0, nullptr, Measure::edge));
  StrainScratch scratch(m.topology, edge, 1);
  std::vector<float> out(m.topology.vertex_count()), short_out(m.topology.vertex_count() - 1);
  EXPECT_DEATH(compute_strain(out, m.topology, edge, m.tube.positions.data(), 0, {},
                              {.measure = Measure::area}, scratch, nullptr, 0.0f),
               "options.measure is not the measure the strain topology was built for");
  EXPECT_DEATH(compute_strain(out, m.topology, edge, m.tube.positions.data(), 0, {},
                              {.measure = Measure::edge, .power = -1.0f}, scratch, nullptr, 0.0f),
               "the options are out of range");
  EXPECT_DEATH(compute_strain(short_out, m.topology, edge, m.tube.positions.data(), 0, {},
                              {.measure = Measure::edge}, scratch, nullptr, 0.0f),
               "out must hold vertex_count");
  EXPECT_DEATH(begin_strain(out, m.topology, edge, m.tube.positions.data(), 0, {},
                            {.measure = Measure::directional}, scratch, nullptr, 0.0f),
               "options.measure is not the measure the strain topology was built for");
}

}  // namespace
}  // namespace wr
