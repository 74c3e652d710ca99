// The camera of a draw and the matrices made from it: column-major, OpenGL's conventions (a
// right-handed view looking down -Z, clip depth in [-1, 1]). GLM does the arithmetic inside
// (docs/architecture.md, "Dependencies"); the API keeps plain arrays.
#pragma once

#include <array>

namespace wr::gl {

// A 4 x 4 matrix, column-major (the same type as io::Mat4: glTF's order).
using Mat4 = std::array<float, 16>;
inline constexpr Mat4 kIdentity4 = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
Mat4 multiply(const Mat4& a, const Mat4& b);  // a * b

struct Camera {
  float eye[3] = {0, 0, 3}, target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
  float fov_y_degrees = 30.0f, near_plane = 0.01f, far_plane = 100.0f;
};

// The view matrix of a camera at `eye` looking at `target` (gluLookAt's).
Mat4 look_at(const float eye[3], const float target[3], const float up[3]);
// The projection (gluPerspective's); fov_y in radians.
Mat4 perspective(float fov_y_radians, float aspect, float near_plane, float far_plane);

// The unit vector from the target towards the eye of a camera at (yaw, pitch) degrees around +Y:
// yaw 0, pitch 0 is +Z (the camera looks along -Z, at the glTF front); pitch > 0 looks down from above.
void orbit_direction(float yaw_degrees, float pitch_degrees, float dir[3]);

// A camera that frames the axis-aligned box [lo, hi] from (yaw, pitch) degrees (orbit_direction),
// with the given vertical field of view.
Camera frame_box(const float lo[3], const float hi[3], float yaw_degrees, float pitch_degrees,
                 float fov_y_degrees = 30);

}  // namespace wr::gl
