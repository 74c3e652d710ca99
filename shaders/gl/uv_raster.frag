#version 450
// Step 2: the per-face weight into the render target, with coverage 1 where a face contributes.
#include "common.glsl"
layout(std430, WR_SET_SSBO binding = WR_SSBO_FACE_WEIGHTS) readonly buffer FaceWeights { vec2 face_weights[]; };
layout(location = 0) out vec2 weight;
void main() {
  vec2 fw = face_weights[gl_PrimitiveID];
  weight = vec2(fw.x * fw.y, fw.y);
}
