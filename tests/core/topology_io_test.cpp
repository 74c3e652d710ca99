// Cooked topology (topology.h: save_topology / load_topology): a round trip gives the same weights bit
// for bit, and a corrupt or hostile blob is an error that names what is wrong, never undefined
// behaviour (ASan + UBSan run this file in CI; fuzz/topology_fuzz.cpp goes further).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <fstream>
#include <iterator>

#include "layout.h"  // detail::crc32c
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
    // The rebuilt layout is the built one, array for array.
    const FrameLayout &a = loaded.layout(), &b = built.layout();
    EXPECT_EQ(a.blocks.size(), b.blocks.size());
    EXPECT_EQ(a.corner_vertex, b.corner_vertex);
    EXPECT_EQ(a.rest_twice_area, b.rest_twice_area);
    EXPECT_EQ(a.inv_rest_twice_area, b.inv_rest_twice_area);
    EXPECT_EQ(a.local_vertex, b.local_vertex);
    EXPECT_EQ(a.ell_face, b.ell_face);
    EXPECT_EQ(a.ell_weight, b.ell_weight);
    EXPECT_EQ(a.shared_slots, b.shared_slots);
    EXPECT_EQ(a.shared_vertices, b.shared_vertices);
    // The compact precision's tables are derived on load as on build: a cooked file serves both.
    EXPECT_EQ(a.ell_weight16, b.ell_weight16);
    EXPECT_EQ(a.compact_inverse, b.compact_inverse);
    EXPECT_EQ(a.compact_exponent, b.compact_exponent);
    EXPECT_EQ(a.compact_batch_begin, b.compact_batch_begin);
    EXPECT_EQ(loaded.corner_weights().size(), built.corner_weights().size());
    EXPECT_TRUE(std::equal(loaded.corner_weights().begin(), loaded.corner_weights().end(),
                           built.corner_weights().begin()));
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
  EXPECT_TRUE(
      build_topology(t, tube.indices, tube.positions.data(), tube.vertex_count(), 0, {.block_faces = 64}));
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
  bad[8] = 3;  // version 3
  const Status v = load_topology(t, bad);
  EXPECT_EQ(v.code, Result::unsupported);
  EXPECT_EQ(v.message, "cooked topology of version 3 (this build reads versions 1 and 2)");
  for (size_t cut : {size_t(9), size_t(20), good.size() / 2, good.size() - 1}) {
    const Status s = load_topology(t, std::span(good).first(cut));
    EXPECT_EQ(s.code, Result::data_too_short) << cut;
    EXPECT_NE(s.message.find("truncated (in "), std::string::npos) << s.message;
  }
  bad = good;
  bad.push_back(0);
  EXPECT_EQ(load_topology(t, bad).code, Result::invalid_data);
}

TEST(CookedTopology, Crc32cMatchesItsCheckValue) {
  // The standard check value of CRC-32C (RFC 3720, iSCSI): the CRC of the ASCII digits 1-9.
  const std::string digits = "123456789";
  EXPECT_EQ(detail::crc32c({reinterpret_cast<const unsigned char*>(digits.data()), digits.size()}),
            0xE3069283u);
  EXPECT_EQ(detail::crc32c({}), 0u);
  // The instruction path (where the CPU has it) and the table agree, at every length mod 8.
  const Bytes blob = cooked_tube();
  for (size_t n : {size_t(0), size_t(1), size_t(7), size_t(8), size_t(13), blob.size()})
    EXPECT_EQ(detail::crc32c(std::span(blob).first(n)), detail::crc32c_portable(std::span(blob).first(n)))
        << n;
}

// Overwrites the u32 at byte `at`, and the checksum after it, so the change reaches the validation.
void poke(Bytes& b, size_t at, uint32_t value) { std::memcpy(b.data() + at, &value, 4); }
void reseal(Bytes& b) {
  const uint32_t crc = detail::crc32c(std::span(b).first(b.size() - 4));
  std::memcpy(b.data() + b.size() - 4, &crc, 4);
}

// Where array `index` (0 = point_ids, 1 = indices, 2 = rest areas, 3 = rest twice-areas, 4 = corner
// angles, 5 = face order: version 2's order, all 4-byte elements) starts: its u64 count.
size_t array_at(const Bytes& b, int index) {
  size_t at = 8 + 4 + 4 + 10 * 8;
  for (int i = 0; i < index; ++i) {
    uint64_t n;
    std::memcpy(&n, b.data() + at, 8);
    at += 8 + size_t(n) * 4;
  }
  return at;
}

uint32_t bits(float x) {
  uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}

TEST(CookedTopology, OutOfRangeValuesAreErrorsAndLeaveTheTargetAlone) {
  const Bytes good = cooked_tube();
  Topology target;
  ASSERT_TRUE(load_topology(target, good));
  const size_t vertices = target.vertex_count();
  struct Poke {
    int array;  // index in save order
    uint32_t value;
    const char* expect;  // a piece of the message
  };
  const Poke pokes[] = {
      {0, 0xffffffffu, "point_ids"},         // a point id out of range
      {1, uint32_t(vertices), "indices"},    // an index == vertex_count
      {2, bits(-1.0f), "rest_areas"},        // a negative area
      {3, bits(1e-40f), "rest_twice_area"},  // a subnormal twice-area (its inverse is infinite)
      {3, 0u, "rest_twice_area"},            // 0 where the area is not
      {4, bits(4.0f), "corner_angles"},      // an angle above pi
  };
  for (const Poke& p : pokes) {
    Bytes bad = good;
    poke(bad, array_at(bad, p.array) + 8, p.value);
    reseal(bad);
    Topology t = target;
    const Status s = load_topology(t, bad);
    EXPECT_EQ(s.code, Result::invalid_data) << p.expect;
    EXPECT_NE(s.message.find(p.expect), std::string::npos) << s.message;
    EXPECT_EQ(save_topology(t), good) << "the target changed";
  }
  // Header scalars that are not the rebuilt layout's (slot count, the largest block's vertices).
  for (size_t scalar : {6u, 8u}) {
    Bytes bad = good;
    poke(bad, 16 + 8 * scalar, 1u);
    reseal(bad);
    const Status s = load_topology(target, bad);
    EXPECT_EQ(s.code, Result::invalid_data);
    EXPECT_NE(s.message.find("header: the scalars"), std::string::npos) << s.message;
  }
  // The same change without resealing: the checksum names it.
  Bytes unsealed = good;
  poke(unsealed, array_at(unsealed, 1) + 8, uint32_t(vertices));
  const Status s = load_topology(target, unsealed);
  EXPECT_EQ(s.code, Result::invalid_data);
  EXPECT_NE(s.message.find("checksum mismatch"), std::string::npos) << s.message;
  // A count far beyond the bytes: an error before anything is allocated.
  Bytes huge = good;
  const uint64_t big = uint64_t(1) << 60;
  std::memcpy(huge.data() + array_at(huge, 1), &big, 8);
  EXPECT_EQ(load_topology(target, huge).code, Result::data_too_short);
}

TEST(CookedTopology, EverySingleByteChangeIsRefused) {
  // A CRC-32 detects every error burst of up to 32 bits, so each byte changed to any other value is
  // refused (by the checksum, or earlier by a count that no longer fits). Three values a byte here.
  const Bytes good = cooked_tube();
  size_t tried = 0, accepted = 0;
  for (size_t i = 0; i < good.size(); ++i)
    for (uint8_t flip : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xff)}) {
      Bytes bad = good;
      bad[i] ^= flip;
      Topology t;
      accepted += load_topology(t, bad).ok();
      ++tried;
    }
  EXPECT_EQ(accepted, 0u) << "of " << tried;
}

TEST(CookedTopology, RandomBitFlipsInTheRestGeometryAreRefusedOrStillSafe) {
  // With the checksum resealed, a flipped bit reaches the validation: each is refused or, when
  // accepted (a float that stays in range, a point id that names another valid point), is a topology
  // that saves back to the same bytes and runs a frame to weights in [-1, 1] (ASan/UBSan watch the
  // memory). 400 seeded flips past the signature and version.
  const Bytes good = cooked_tube();
  const TubeMesh tube = make_tube({.rings = 12, .segments = 9});
  std::mt19937 rng(11);
  size_t refused = 0;
  for (int i = 0; i < 400; ++i) {
    Bytes bad = good;
    bad[12 + rng() % (bad.size() - 16)] ^= uint8_t(1u << (rng() % 8));
    reseal(bad);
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

TEST(CookedTopology, Version1StillLoadsToTheSameWeights) {
  // tests/core/data/tube_shuffled_v1.topo: this tube, shuffled with seed 7, built with 64-face blocks
  // and saved by the version 1 writer (so it has a face order and four blocks).
  std::ifstream file(std::string(WRINKLES_TEST_DATA_DIR) + "/tube_shuffled_v1.topo", std::ios::binary);
  ASSERT_TRUE(file);
  const Bytes v1((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  uint32_t version = 0;
  std::memcpy(&version, v1.data() + 8, 4);
  ASSERT_EQ(version, 1u);
  TubeMesh tube = make_tube({.rings = 12, .segments = 10});
  shuffle_tube(tube, 7);
  Topology built, loaded, again;
  ASSERT_TRUE(build_topology(built, tube.indices, tube.positions.data(), tube.vertex_count(), 0,
                             {.block_faces = 64}));
  const Status s = load_topology(loaded, v1);
  ASSERT_TRUE(s) << s.message;
  EXPECT_EQ(loaded.layout().face_order.size(), tube.indices.size() / 3);
  EXPECT_EQ(weigh_tube(loaded, tube, 70.0f, 2), weigh_tube(built, tube, 70.0f, 2));
  // Saved again it is version 2, the same bytes as the fresh build's, and loads to the same weights.
  const Bytes v2 = save_topology(loaded);
  EXPECT_EQ(v2, save_topology(built));
  ASSERT_TRUE(load_topology(again, v2));
  EXPECT_EQ(weigh_tube(again, tube, 70.0f, 2), weigh_tube(built, tube, 70.0f, 2));
}

TEST(CookedTopology, AtMost48BytesAFace) {
  // Version 2 stores per face 3 indices, 2 areas and 3 angles (32 bytes), a face-order entry when the
  // kernel reorders (4), and per vertex a point id (4; a tube has about half as many vertices as
  // faces: 34 and 38 bytes a face). Version 1 stored the whole layout: about 100 bytes a face.
  for (bool shuffled : {false, true}) {
    TubeMesh tube = make_tube({.rings = 120, .segments = 80});
    if (shuffled) shuffle_tube(tube, 3);
    Topology t;
    ASSERT_TRUE(build_topology(t, tube.indices, tube.positions.data(), tube.vertex_count(), 0));
    const double per_face = double(save_topology(t).size()) / double(t.face_count());
    EXPECT_LE(per_face, 48.0) << (shuffled ? "shuffled" : "ordered");
    EXPECT_GE(per_face, 32.0);
    std::printf("cooked topology: %.1f bytes a face (%s, %zu faces)\n", per_face,
                shuffled ? "shuffled" : "ordered", t.face_count());
  }
}

}  // namespace
}  // namespace wr
