// glTF node transforms with GLM: the matrices are GLM's column-major mat4, which is glTF's layout.
#include "wrinkles/io/transform.h"

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>

namespace wr::io {
namespace {

Mat4 to_array(const glm::mat4& m) {
  Mat4 out;
  std::copy_n(glm::value_ptr(m), 16, out.begin());
  return out;
}

}  // namespace

Mat4 identity4() { return to_array(glm::mat4(1.0f)); }

Mat4 multiply(const Mat4& a, const Mat4& b) {
  return to_array(glm::make_mat4(a.data()) * glm::make_mat4(b.data()));
}

Mat4 compose_trs(const float t[3], const float q[4], const float s[3]) {
  // R's columns scaled by S, then T in the last column: T * R * S without multiplying by the zeros
  // and ones of T and S (no 0 * inf, and the same bits as the textbook product of finite values).
  glm::mat4 m = glm::mat4_cast(glm::quat(q[3], q[0], q[1], q[2]));  // glm::quat is (w, x, y, z)
  for (int c = 0; c < 3; ++c) m[c] *= s[c];
  m[3] = glm::vec4(t[0], t[1], t[2], 1.0f);
  return to_array(m);
}

}  // namespace wr::io
