// Camera matrices (src/gl/camera.cpp) with values derived on paper: gluLookAt's and gluPerspective's
// definitions, and a box framed from the front.
#include "wrinkles/gl/camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace wr::gl {
namespace {

TEST(Camera, LookAtFromPlusZIsATranslation) {
  // Eye at (0, 0, 3) looking at the origin, +Y up: the view is a translation by -3 along z.
  const float eye[3] = {0, 0, 3}, target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
  const Mat4 v = look_at(eye, target, up);
  const float expected[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -3, 1};
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(v[size_t(k)], expected[k], 1e-6f) << k;
  // From (4, 0, 0): forward f = -X, right = f x up = -X x Y = -Z. A point at world (0, 0, -1) is
  // then 1 to the camera's right (view x = +1) and 4 in front of it (view z = -4).
  const float side[3] = {4, 0, 0};
  const Mat4 s = look_at(side, target, up);
  const float p[3] = {0, 0, -1};
  const float x = s[0] * p[0] + s[4] * p[1] + s[8] * p[2] + s[12];
  const float z = s[2] * p[0] + s[6] * p[1] + s[10] * p[2] + s[14];
  EXPECT_NEAR(x, 1.0f, 1e-6f);
  EXPECT_NEAR(z, -4.0f, 1e-6f);
}

TEST(Camera, PerspectiveOnPaper) {
  // fov 90 degrees, aspect 2: f = 1 / tan(45) = 1; m00 = f / aspect, m11 = f,
  // m22 = (far + near) / (near - far), m23 = -1, m32 = 2 far near / (near - far).
  const float n = 0.5f, f = 10.0f;
  const Mat4 m = perspective(float(M_PI) / 2, 2.0f, n, f);
  EXPECT_NEAR(m[0], 0.5f, 1e-6f);
  EXPECT_NEAR(m[5], 1.0f, 1e-6f);
  EXPECT_NEAR(m[10], (f + n) / (n - f), 1e-6f);
  EXPECT_EQ(m[11], -1.0f);
  EXPECT_NEAR(m[14], 2 * f * n / (n - f), 1e-5f);
  EXPECT_EQ(m[15], 0.0f);
}

TEST(Camera, OrbitDirectionAndFrameBox) {
  float d[3];
  orbit_direction(0, 0, d);
  EXPECT_NEAR(d[0], 0.0f, 1e-7f);
  EXPECT_NEAR(d[1], 0.0f, 1e-7f);
  EXPECT_NEAR(d[2], 1.0f, 1e-7f);
  orbit_direction(90, 0, d);
  EXPECT_NEAR(d[0], 1.0f, 1e-6f);
  EXPECT_NEAR(d[2], 0.0f, 1e-6f);
  orbit_direction(0, 90, d);
  EXPECT_NEAR(d[1], 1.0f, 1e-6f);
  // A 2 x 2 x 2 box at the origin: radius sqrt(3); at fov 30 the distance is 1.05 r / sin(15 deg).
  const float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
  const Camera c = frame_box(lo, hi, 0, 0, 30);
  const float r = std::sqrt(3.0f), distance = r / std::sin(float(M_PI) / 12) * 1.05f;
  EXPECT_NEAR(c.eye[2], distance, 1e-4f);
  EXPECT_NEAR(c.eye[0], 0.0f, 1e-5f);
  EXPECT_EQ(c.target[0], 0.0f);
  EXPECT_NEAR(c.near_plane, distance - 2 * r, 1e-4f);
  EXPECT_NEAR(c.far_plane, distance + 2 * r, 1e-4f);
}

}  // namespace
}  // namespace wr::gl
