// Camera matrices with GLM (camera.h).
#include "wrinkles/gl/camera.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace wr::gl {
namespace {

Mat4 to_array(const glm::mat4& m) {
  Mat4 out;
  std::copy_n(glm::value_ptr(m), 16, out.begin());
  return out;
}

}  // namespace

Mat4 multiply(const Mat4& a, const Mat4& b) {
  return to_array(glm::make_mat4(a.data()) * glm::make_mat4(b.data()));
}

Mat4 look_at(const float eye[3], const float target[3], const float up[3]) {
  return to_array(glm::lookAtRH(glm::make_vec3(eye), glm::make_vec3(target), glm::make_vec3(up)));
}

Mat4 perspective(float fov_y, float aspect, float n, float f) {
  return to_array(glm::perspectiveRH_NO(fov_y, aspect, n, f));
}

void orbit_direction(float yaw_degrees, float pitch_degrees, float dir[3]) {
  const float yaw = yaw_degrees * std::numbers::pi_v<float> / 180,
              pitch = pitch_degrees * std::numbers::pi_v<float> / 180;
  dir[0] = std::sin(yaw) * std::cos(pitch), dir[1] = std::sin(pitch),
  dir[2] = std::cos(yaw) * std::cos(pitch);
}

Camera frame_box(const float lo[3], const float hi[3], float yaw_degrees, float pitch_degrees,
                 float fov_y_degrees) {
  Camera cam;
  float radius = 0;
  for (int k = 0; k < 3; ++k) {
    cam.target[k] = 0.5f * (lo[k] + hi[k]);
    radius += 0.25f * (hi[k] - lo[k]) * (hi[k] - lo[k]);
  }
  radius = std::max(std::sqrt(radius), 1e-4f);
  const float distance = radius / std::sin(fov_y_degrees * std::numbers::pi_v<float> / 360) * 1.05f;
  float dir[3];
  orbit_direction(yaw_degrees, pitch_degrees, dir);
  for (int k = 0; k < 3; ++k) cam.eye[k] = cam.target[k] + distance * dir[k];
  cam.fov_y_degrees = fov_y_degrees;
  cam.near_plane = std::max(distance - 2 * radius, distance * 0.01f);
  cam.far_plane = distance + 2 * radius;
  return cam;
}

}  // namespace wr::gl
