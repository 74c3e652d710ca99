#version 450
// The beyond-the-talk edge measure per vertex: the plain mean of clamp((l - l') / l, -1, 1) over the edges of its
// welded group, between the groups' representative vertices (src/core/strain.cpp, edge_measure: the
// same operations in the same order).
#include "common.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_DEFORMED) readonly buffer Deformed { DeformedVertex deformed[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_EDGE_GROUPS) readonly buffer EdgeGroups { uint edge_groups[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_EDGE_REPS) readonly buffer EdgeReps { uint edge_reps[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_EDGE_OFFSETS) readonly buffer EdgeOffsets { uint edge_offsets[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_EDGES) readonly buffer Edges { vec2 edges[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_POINTS_OUT) writeonly buffer PointsOut { vec2 points_out[]; };

void main() {
  uint v = gl_GlobalInvocationID.x;
  if (v >= mesh.vertex_count) return;
  uint g = edge_groups[v];
  vec3 p = deformed[edge_reps[g]].position.xyz;
  precise float sum = 0.0;
  uint n = 0u;
  for (uint k = edge_offsets[g]; k < edge_offsets[g + 1u]; ++k) {
    vec2 e = edges[k];
    float l = e.y;
    if (!(l > 0.0)) continue;
    vec3 q = deformed[edge_reps[floatBitsToUint(e.x)]].position.xyz;
    precise float dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
    precise float now = sqrt(dx * dx + dy * dy + dz * dz);
    if (isnan(now) || isinf(now)) continue;  // a non-finite position: the edge contributes nothing
    sum += clamp((l - now) / l, -1.0, 1.0);
    ++n;
  }
  points_out[v] = vec2(n > 0u ? sum / float(n) : 0.0, 0.0);
}
