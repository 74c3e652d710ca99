#version 450
// The compute path's per-face pass in the compact precision: s_f = max(1 - A' x, -1), x the face's
// compact inverse rest twice-area (WR_SSBO_FACE_INVERSE; 0: it contributes nothing), the operations of
// src/core/kernels.cpp's compact path, and whether the face contributes this frame.
#include "common.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_DEFORMED) readonly buffer Deformed { DeformedVertex deformed[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_INDICES) readonly buffer Indices { uint indices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_FACE_INVERSE) readonly buffer FaceInverse { float face_inverse[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_FACE_WEIGHTS) writeonly buffer FaceWeights { vec2 face_weights[]; };

void main() {
  uint f = gl_GlobalInvocationID.x;
  if (f >= mesh.face_count) return;
  vec3 a = deformed[indices[3u * f]].position.xyz;
  vec3 b = deformed[indices[3u * f + 1u]].position.xyz;
  vec3 c = deformed[indices[3u * f + 2u]].position.xyz;
  float len = wr_twice_area(a, b, c);
  float x = face_inverse[f];
  bool contributes = x != 0.0 && len >= 0.0;
  precise float s = max(1.0 - len * x, -1.0);
  face_weights[f] = contributes ? vec2(s, 1.0) : vec2(0.0);
}
