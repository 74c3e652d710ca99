#include "wrinkles/procedural.h"
#include "wrinkles/procedural_maps.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_mesh.h"

namespace wr {
namespace {

TEST(Procedural, TubeCountsAndSeamTwins) {
  const TubeMesh t = make_tube({.rings = 6, .segments = 10});
  EXPECT_EQ(t.vertex_count(), 6u * 11u);
  EXPECT_EQ(t.indices.size(), 3u * 2u * 5u * 10u);
  for (uint32_t r = 0; r < 6; ++r)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(t.positions[3 * t.vertex(r, 0) + k], t.positions[3 * t.vertex(r, 10) + k]);
  EXPECT_EQ(t.uvs[2 * t.vertex(0, 0)], 0.0f);
  EXPECT_EQ(t.uvs[2 * t.vertex(0, 10)], 1.0f);
}

TEST(Procedural, TrianglesFaceOutwards) {
  const TubeMesh t = make_tube({.rings = 3, .segments = 8});
  for (size_t f = 0; f < t.indices.size() / 3; ++f) {
    const float* a = &t.positions[3 * t.indices[3 * f]];
    const float* b = &t.positions[3 * t.indices[3 * f + 1]];
    const float* c = &t.positions[3 * t.indices[3 * f + 2]];
    const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const float nx = e1[1] * e2[2] - e1[2] * e2[1], nz = e1[0] * e2[1] - e1[1] * e2[0];
    const float cx = (a[0] + b[0] + c[0]) / 3, cz = (a[2] + b[2] + c[2]) / 3;
    EXPECT_GT(nx * cx + nz * cz, 0.0f) << "face " << f;
  }
}

TEST(Procedural, BendCompressesTheInnerElbowAndStretchesTheOuter) {
  const TubeMesh tube = make_tube({.rings = 41, .segments = 16});
  std::vector<float> bent(tube.positions.size());
  bend_tube(bent.data(), tube, 90.0f);
  const Topology topo = test::build(tube.indices, tube.positions);
  const auto r = test::weigh(topo, bent);
  const uint32_t mid = 20;  // the elbow ring
  // Column j is at angle -45 + 22.5 j degrees: column 14 at z = -radius (the inner side), column 6
  // at z = +radius; the seam (column 0) is 45 degrees round from the inner side, still compressed.
  EXPECT_FLOAT_EQ(tube.positions[3 * tube.vertex(mid, 14) + 2], -0.1f);
  EXPECT_FLOAT_EQ(tube.positions[3 * tube.vertex(mid, 6) + 2], 0.1f);
  EXPECT_GT(r.vertex[tube.vertex(mid, 14)], 0.1f);
  EXPECT_GT(r.vertex[tube.vertex(mid, 0)], 0.05f);
  EXPECT_EQ(r.vertex[tube.vertex(mid, 0)], r.vertex[tube.vertex(mid, 16)]);  // seam twins agree
  EXPECT_LT(r.vertex[tube.vertex(mid, 6)], -0.1f);
  // Far from the elbow the sleeve is rigid.
  EXPECT_NEAR(r.vertex[tube.vertex(2, 6)], 0.0f, 1e-5);
  EXPECT_NEAR(r.vertex[tube.vertex(38, 14)], 0.0f, 1e-5);
}

TEST(ProceduralMaps, NormalMapsAreUnitAndDeterministic) {
  for (MapPattern p : {MapPattern::sleeve_base, MapPattern::sleeve_stretch, MapPattern::sleeve_compress,
                       MapPattern::sleeve_compress_u}) {
    // 256 texels: the finest pattern (96 weave cycles across) needs more than 64.
    std::vector<uint8_t> a(256 * 256 * 3), b(256 * 256 * 3);
    procedural_normal_map(a.data(), 256, p);
    procedural_normal_map(b.data(), 256, p);
    EXPECT_EQ(a, b);
    size_t tilted = 0;
    for (size_t i = 0; i < a.size(); i += 3) {
      const float x = a[i] / 127.5f - 1, y = a[i + 1] / 127.5f - 1, z = a[i + 2] / 127.5f - 1;
      ASSERT_NEAR(x * x + y * y + z * z, 1.0f, 0.03f);  // 8-bit codes of unit vectors
      ASSERT_GT(z, 0.0f);
      tilted += z < 0.995f;
    }
    EXPECT_GT(tilted, 64u) << "the map has relief: pattern " << int(p);
  }
}

}  // namespace
}  // namespace wr
