#version 450
// The beyond-the-talk directional point average per vertex: the corner-weighted average of (s_fu, s_fv) over
// its group's corners whose faces contribute, divided by their weight (as the CPU's average).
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
  precise float su = 0.0, sv = 0.0, den = 0.0;
  for (uint i = group_offsets[g]; i < group_offsets[g + 1u]; ++i) {
    uint k = group_corners[i];
    vec4 s = strain_faces[k / 3u];
    if (s.z == 0.0) continue;
    float w = corner_weights[k];
    su += w * s.x;
    sv += w * s.y;
    den += w;
  }
  points_out[v] = den > 0.0 ? vec2(su / den, sv / den) : vec2(0.0);
}
