#version 450
// The compute path's per-face pass: s_f = max((A - A') / A, -1) as (A - A') * (1 / A), the
// operations of src/core/kernels.cpp, and whether the face contributes this frame.
#include "common.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_DEFORMED) readonly buffer Deformed { DeformedVertex deformed[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_INDICES) readonly buffer Indices { uint indices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_FACE_REST) readonly buffer FaceRest { vec2 face_rest[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_FACE_WEIGHTS) writeonly buffer FaceWeights { vec2 face_weights[]; };

void main() {
  uint f = gl_GlobalInvocationID.x;
  if (f >= mesh.face_count) return;
  vec3 a = deformed[indices[3u * f]].position.xyz;
  vec3 b = deformed[indices[3u * f + 1u]].position.xyz;
  vec3 c = deformed[indices[3u * f + 2u]].position.xyz;
  float len = wr_twice_area(a, b, c);
  vec2 rest = face_rest[f];  // twice area, 1 / twice area; 0 = degenerate
  bool contributes = rest.x != 0.0 && len >= 0.0;
  precise float s = max((rest.x - len) * rest.y, -1.0);
  face_weights[f] = contributes ? vec2(s, 1.0) : vec2(0.0);
}
