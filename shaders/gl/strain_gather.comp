#version 450
// The beyond-the-talk iterations, step 2 per vertex: the corner-weighted sum of t_f over its group's corners
// (the rest weights, normalised per group; ascending corners, as the CPU), both channels.
#include "common.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTICES) readonly buffer Vertices { VertexIn vertices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_GROUP_OFFSETS) readonly buffer GroupOffsets { uint group_offsets[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_GROUP_CORNERS) readonly buffer GroupCorners { uint group_corners[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_CORNER_WEIGHTS) readonly buffer CornerWeights { float corner_weights[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_STRAIN_FACES) readonly buffer StrainFaces { vec4 strain_faces[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_POINTS_OUT) writeonly buffer PointsOut { vec2 points_out[]; };

void main() {
  uint v = gl_GlobalInvocationID.x;
  if (v >= mesh.vertex_count) return;
  uint g = vertices[v].group;
  precise vec2 sum = vec2(0.0);
  for (uint i = group_offsets[g]; i < group_offsets[g + 1u]; ++i) {
    uint k = group_corners[i];
    sum += corner_weights[k] * strain_faces[k / 3u].xy;
  }
  points_out[v] = sum;
}
