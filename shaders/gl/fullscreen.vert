#version 450
// One triangle that covers the target.
#include "wrinkles_gpu.h"
layout(location = 0) out vec2 uv;
void main() {
  vec2 p = vec2(float((WR_VERTEX_ID << 1) & 2), float(WR_VERTEX_ID & 2));
  uv = p;
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
