// The body of the compute path's per-vertex gather (gather_weights.comp, gather_weights_compact.comp),
// over its group's corners in the CPU's order (a fixed order: no atomics, the same result every run):
// by the CPU's block of faces, each block's run summed from 0 and the runs' sums added in order
// (WR_GATHER_END ends a run), as the CPU adds its blocks' partial sums. Corner weights are normalised
// per group, so the sum is the average; if some face dropped out this frame the sum is divided by the
// weight that is left. The including shader defines wr_corner_weight(k), corner k's weight.
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTICES) readonly buffer Vertices { VertexIn vertices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_FACE_WEIGHTS) readonly buffer FaceWeights { vec2 face_weights[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_GROUP_OFFSETS) readonly buffer GroupOffsets { uint group_offsets[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_GATHER_CORNERS) readonly buffer GatherCorners { uint gather_corners[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTEX_WEIGHTS) writeonly buffer VertexWeights { float vertex_weights[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_POINTS_OUT) writeonly buffer PointsOut { vec2 points_out[]; };

void main() {
  uint v = gl_GlobalInvocationID.x;
  if (v >= mesh.vertex_count) return;
  uint g = vertices[v].group;
  precise float sum = 0.0;
  precise float den = 0.0;
  precise float run_sum = 0.0;
  precise float run_den = 0.0;
  bool all_contribute = true;
  for (uint i = group_offsets[g]; i < group_offsets[g + 1u]; ++i) {
    uint entry = gather_corners[i];
    uint k = entry & ~WR_GATHER_END;
    float w = wr_corner_weight(k);
    vec2 fw = face_weights[k / 3u];
    run_sum += w * fw.x;
    run_den += w * fw.y;
    all_contribute = all_contribute && (fw.y != 0.0 || w == 0.0);
    if ((entry & WR_GATHER_END) != 0u) {
      sum += run_sum;
      den += run_den;
      run_sum = 0.0;
      run_den = 0.0;
    }
  }
  float value = all_contribute ? sum : (den > 0.0 ? sum / den : 0.0);
  // The beyond-the-talk passes (strain_*.comp) finish the point weight, clamped as the CPU's gain-1 pass leaves it.
  if (mesh.strain != 0u) points_out[v] = vec2(clamp(value, -1.0, 1.0), 0.0);
  else vertex_weights[v] = wr_finish_weight(value, vertices[v].rest.w);
}
