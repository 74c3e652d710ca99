#version 450
// The beyond-the-talk iterations, step 1 per face: t_f = the mean of its three corners' point weights (both
// channels; the second is the directional measure's s_v).
#include "common.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_INDICES) readonly buffer Indices { uint indices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_POINTS_IN) readonly buffer PointsIn { vec2 points_in[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_STRAIN_FACES) writeonly buffer StrainFaces { vec4 strain_faces[]; };

void main() {
  uint f = gl_GlobalInvocationID.x;
  if (f >= mesh.face_count) return;
  precise vec2 sum = points_in[indices[3u * f]] + points_in[indices[3u * f + 1u]] + points_in[indices[3u * f + 2u]];
  strain_faces[f] = vec4(sum / mesh.three, 1.0, 0.0);  // the CPU's division by 3
}
