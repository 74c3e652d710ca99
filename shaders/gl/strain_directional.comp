#version 450
// The beyond-the-talk directional measure per face: T' = a e1 + b e2 and B' = c e1 + d e2 from the deformed
// positions with the rest UV coefficients, s_fu = clamp(1 - |T'| / |T|, -1, 1), s_fv likewise; a face
// without coefficients (zero UV area) or with a non-finite position contributes nothing
// (src/core/strain.cpp, directional_measure: the same operations).
#include "common.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_DEFORMED) readonly buffer Deformed { DeformedVertex deformed[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_INDICES) readonly buffer Indices { uint indices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_FACE_UV) readonly buffer FaceUv { vec4 face_uv[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_STRAIN_FACES) writeonly buffer StrainFaces { vec4 strain_faces[]; };

void main() {
  uint f = gl_GlobalInvocationID.x;
  if (f >= mesh.face_count) return;
  vec4 k = face_uv[2u * f];
  vec2 inv = face_uv[2u * f + 1u].xy;
  strain_faces[f] = vec4(0.0);
  if (!(inv.x > 0.0)) return;
  vec3 p0 = deformed[indices[3u * f]].position.xyz, p1 = deformed[indices[3u * f + 1u]].position.xyz,
       p2 = deformed[indices[3u * f + 2u]].position.xyz;
  precise float T2 = 0.0, B2 = 0.0;
  for (int c = 0; c < 3; ++c) {
    precise float e1 = p1[c] - p0[c], e2 = p2[c] - p0[c];
    precise float tc = k.x * e1 + k.y * e2, bc = k.z * e1 + k.w * e2;
    T2 += tc * tc;
    B2 += bc * bc;
  }
  if (isnan(T2) || isinf(T2) || isnan(B2) || isinf(B2)) return;
  precise float su = 1.0 - sqrt(T2) * inv.x, sv = 1.0 - sqrt(B2) * inv.y;
  strain_faces[f] = vec4(clamp(su, -1.0, 1.0), clamp(sv, -1.0, 1.0), 1.0, 0.0);
}
