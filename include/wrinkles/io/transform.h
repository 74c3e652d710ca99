// Node transforms as glTF stores them: column-major 4x4 float matrices, and the TRS composition
// glTF defines (T * R * S, R from a unit quaternion). Plain arrays in the API, so an engine's own math
// types convert with a copy; GLM does the arithmetic inside (docs/architecture.md, "Dependencies").
#pragma once

#include <array>

namespace wr::io {

using Mat4 = std::array<float, 16>;  // column-major, as glTF stores it
Mat4 identity4();
Mat4 multiply(const Mat4& a, const Mat4& b);                             // a * b
Mat4 compose_trs(const float t[3], const float r[4], const float s[3]);  // r = quaternion (x, y, z, w)

}  // namespace wr::io
