#include "wrinkles/masks.h"

#include <gtest/gtest.h>

namespace wr {
namespace {

TEST(Masks, SignedWeightPicksTheMapByItsSign) {
  float a[2];
  signed_weight_to_map_weights(1.0f, a);
  EXPECT_EQ(a[kCompressMap], 1.0f);
  EXPECT_EQ(a[kStretchMap], 0.0f);
  signed_weight_to_map_weights(-0.25f, a);
  EXPECT_EQ(a[kStretchMap], 0.25f);
  EXPECT_EQ(a[kCompressMap], 0.0f);
  signed_weight_to_map_weights(0.0f, a);
  EXPECT_EQ(a[0] + a[1], 0.0f);
}

TEST(Masks, InfluenceIsTheDotOfMasksAndWeightsSaturated) {
  // Two maps, three regions: i_k = saturate(sum_r m_r a_{r,k}).
  const float masks[3] = {0.5f, 1.0f, 0.25f};
  const float a[6] = {0.2f, 0.0f,   // region 0
                      0.0f, 0.6f,   // region 1
                      0.8f, 1.0f};  // region 2
  float i[2];
  influences(i, masks, a, 3, 2);
  EXPECT_FLOAT_EQ(i[0], 0.5f * 0.2f + 0.25f * 0.8f);
  EXPECT_FLOAT_EQ(i[1], 0.6f + 0.25f);
}

TEST(Masks, OverlappingMasksSaturateAtOne) {
  const float masks[2] = {1.0f, 1.0f};
  const float a[2] = {0.7f, 0.7f};  // one map, two regions
  float i;
  influences(&i, masks, a, 2, 1);
  EXPECT_EQ(i, 1.0f);
}

TEST(Masks, WrinkleNormalOfNoInfluenceIsFlatAndOfFullInfluenceIsTheMap) {
  const Vec3 maps[2] = {normalize_or_up({0.5f, 0.0f, 0.8f}), normalize_or_up({0.0f, -0.6f, 0.7f})};
  const float none[2] = {0, 0}, stretch[2] = {1, 0}, compress[2] = {0, 1};
  const Vec3 flat = wrinkle_normal(none, maps, 2);
  EXPECT_EQ(flat.z, 1.0f);
  EXPECT_EQ(flat.x, 0.0f);
  const Vec3 s = wrinkle_normal(stretch, maps, 2), c = wrinkle_normal(compress, maps, 2);
  EXPECT_FLOAT_EQ(s.x, maps[0].x);
  EXPECT_FLOAT_EQ(s.z, maps[0].z);
  EXPECT_FLOAT_EQ(c.y, maps[1].y);
  // Half influence: normalize((0,0,1) + 0.5 (W - (0,0,1))) = normalize(0.5 W + (0,0,0.5)).
  const float half[2] = {0.5f, 0};
  const Vec3 h = wrinkle_normal(half, maps, 2),
             expected = normalize_or_up({0.5f * maps[0].x, 0.5f * maps[0].y, 0.5f * maps[0].z + 0.5f});
  EXPECT_FLOAT_EQ(h.x, expected.x);
  EXPECT_FLOAT_EQ(h.z, expected.z);
}

TEST(Masks, WrinkleNormalIsOrderIndependent) {
  const Vec3 a = normalize_or_up({0.3f, 0.1f, 0.9f}), b = normalize_or_up({-0.2f, 0.5f, 0.8f});
  const Vec3 ab[2] = {a, b}, ba[2] = {b, a};
  const float iab[2] = {0.3f, 0.6f}, iba[2] = {0.6f, 0.3f};
  const Vec3 x = wrinkle_normal(iab, ab, 2), y = wrinkle_normal(iba, ba, 2);
  EXPECT_FLOAT_EQ(x.x, y.x);
  EXPECT_FLOAT_EQ(x.y, y.y);
  EXPECT_FLOAT_EQ(x.z, y.z);
}

}  // namespace
}  // namespace wr
