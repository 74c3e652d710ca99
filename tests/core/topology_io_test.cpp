// Cooked topology (topology.h: save_topology / load_topology): a round trip gives the same weights bit
// for bit, and a corrupt or hostile blob is an error that names what is wrong, never undefined
// behaviour (ASan + UBSan run this file in CI; fuzz/topology_fuzz.cpp goes further).
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "test_mesh.h"
#include "wrinkles/procedural.h"
#include "wrinkles/weights.h"

namespace wr {
namespace {

using Bytes = std::vector<unsigned char>;

std::vector<float> weigh_tube(const Topology& t, const TubeMesh& tube, float degrees, unsigned threads) {
  std::vector<float> bent(tube.positions.size());
  bend_tube(bent.data(), tube, degrees);
  ThreadPool pool(threads);
  WeightScratch scratch(t, threads);
  std::vector<float> out(t.vertex_count());
  compute_weights(out, {}, t, bent.data(), 0, {.gain_stretch = 0.5f, .gain_compress = 2.0f}, scratch, &pool);
  return out;
}

TEST(CookedTopology, RoundTripGivesTheSameWeightsForEverySmoothing) {
  const TubeMesh tube = make_tube({.rings = 40, .segments = 30});
  for (const auto& [mode, name] : kSmoothingNames) {
    Topology built, loaded;
    ASSERT_TRUE(build_topology(built, tube.indices, tube.positions.data(), tube.vertex_count(), 0,
                               {.smoothing = mode, .block_faces = 600}));
    const Bytes bytes = save_topology(built);
    const Status status = load_topology(loaded, bytes);
    ASSERT_TRUE(status) << status.message;
    EXPECT_EQ(loaded.vertex_count(), built.vertex_count());
    EXPECT_EQ(loaded.point_count(), built.point_count());
    EXPECT_EQ(loaded.seam_vertex_count(), built.seam_vertex_count());
    EXPECT_EQ(loaded.smoothing(), mode);
    EXPECT_EQ(weigh_tube(loaded, tube, 80.0f, 2), weigh_tube(built, tube, 80.0f, 2)) << to_string(mode);
    EXPECT_EQ(save_topology(loaded), bytes);  // the loaded one saves to the same bytes
  }
}

TEST(CookedTopology, DegenerateFacesAndUnusedVerticesSurvive) {
  // Face 1 is collinear (degenerate); vertex 4 is used by no face.
  const std::vector<uint32_t> indices = {0, 1, 2, 0, 1, 3};
  const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 5, 5, 5};
  Topology built = test::build(indices, rest), loaded;
  ASSERT_TRUE(load_topology(loaded, save_topology(built)));
  EXPECT_EQ(loaded.degenerate_face_count(), 1u);
  const std::vector<float> deformed = test::scaled(rest, 0.5f);
  EXPECT_EQ(test::weigh(loaded, deformed).vertex, test::weigh(built, deformed).vertex);
}

Bytes cooked_tube() {
  const TubeMesh tube = make_tube({.rings = 12, .segments = 9});
  Topology t;
  EXPECT_TRUE(build_topology(t, tube.indices, tube.positions.data(), tube.vertex_count(), 0, {.block_faces = 64}));
  return save_topology(t);
}

TEST(CookedTopology, WrongSignatureVersionAndTruncationAreNamed) {
  const Bytes good = cooked_tube();
  Topology t;
  Bytes bad = good;
  bad[0] = 'X';
  EXPECT_EQ(load_topology(t, bad).code, Result::unknown_format);
  EXPECT_EQ(load_topology(t, {}).code, Result::unknown_format);
  bad = good;
  bad[8] = 2;  // version 2
  const Status v = load_topology(t, bad);
  EXPECT_EQ(v.code, Result::unsupported);
  EXPECT_EQ(v.message, "cooked topology of version 2 (this build reads version 1)");
  for (size_t cut : {size_t(9), size_t(20), good.size() / 2, good.size() - 1}) {
    const Status s = load_topology(t, std::span(good).first(cut));
    EXPECT_EQ(s.code, Result::data_too_short) << cut;
    EXPECT_NE(s.message.find("truncated (in "), std::string::npos) << s.message;
  }
  bad = good;
  bad.push_back(0);
  EXPECT_EQ(load_topology(t, bad).code, Result::invalid_data);
}

// Overwrites the u32 at byte `at`.
void poke(Bytes& b, size_t at, uint32_t value) { std::memcpy(b.data() + at, &value, 4); }

// Where array `index` (0 = point_ids, 1 = indices, ...) starts: its u64 count.
size_t array_at(const Bytes& b, int index, size_t element) {
  size_t at = 8 + 4 + 4 + 10 * 8;
  for (int i = 0; i < index; ++i) {
    uint64_t n;
    std::memcpy(&n, b.data() + at, 8);
    at += 8 + size_t(n) * element;
  }
  return at;
}

TEST(CookedTopology, OutOfRangeValuesAreErrorsAndLeaveTheTargetAlone) {
  const Bytes good = cooked_tube();
  Topology target;
  ASSERT_TRUE(load_topology(target, good));
  const size_t vertices = target.vertex_count();
  struct Poke {
    int array;       // index in save order
    size_t element;  // element size of the arrays before it (all 4 bytes up to blocks)
    uint32_t value;
    const char* expect;  // a piece of the message
  };
  const Poke pokes[] = {
      {0, 4, 0xffffffffu, "point_ids"},           // a point id out of range
      {1, 4, uint32_t(vertices), "indices"},      // an index == vertex_count
      {4, 4, 7u, "point_corner_offsets"},         // offsets not starting at 0
      {5, 4, 0x7fffffffu, "point_corners"},       // a corner out of range
      {6, 4, 0xfffffff0u, "vertex_groups"},       // a group out of range
  };
  for (const Poke& p : pokes) {
    Bytes bad = good;
    poke(bad, array_at(bad, p.array, p.element) + 8, p.value);
    Topology t = target;
    const Status s = load_topology(t, bad);
    EXPECT_EQ(s.code, Result::invalid_data) << p.expect;
    EXPECT_NE(s.message.find(p.expect), std::string::npos) << s.message;
    EXPECT_EQ(save_topology(t), good) << "the target changed";
  }
  // A count far beyond the bytes: an error before anything is allocated.
  Bytes huge = good;
  const uint64_t big = uint64_t(1) << 60;
  std::memcpy(huge.data() + array_at(huge, 1, 4), &big, 8);
  EXPECT_EQ(load_topology(target, huge).code, Result::data_too_short);
}

TEST(CookedTopology, RandomByteFlipsAreRefusedOrStillSafe) {
  // Every single-bit change either is refused or, when accepted (about half are: a float that stays
  // in range, a point id that names another valid point), is a topology that saves back to the same
  // bytes and runs a frame to weights in [-1, 1] (ASan/UBSan watch the memory). 400 seeded flips.
  const Bytes good = cooked_tube();
  const TubeMesh tube = make_tube({.rings = 12, .segments = 9});
  std::mt19937 rng(11);
  size_t refused = 0;
  for (int i = 0; i < 400; ++i) {
    Bytes bad = good;
    bad[rng() % bad.size()] ^= uint8_t(1u << (rng() % 8));
    Topology t;
    if (!load_topology(t, bad)) {
      ++refused;
      continue;
    }
    EXPECT_EQ(save_topology(t), bad);
    if (t.vertex_count() != tube.vertex_count()) continue;
    for (float w : weigh_tube(t, tube, 30.0f, 1)) ASSERT_TRUE(w >= -1.0f && w <= 1.0f) << w;
  }
  EXPECT_GT(refused, 0u);
}

}  // namespace
}  // namespace wr
