#version 450
// The compute path's per-vertex gather (gather_weights.glsl) in the compact precision: corner k's
// 16-bit weight q (two a word, WR_SSBO_CORNER_WEIGHTS16) times 1.0f / 65535.0f, the CPU's float.
#include "common.glsl"
layout(std430, WR_SET_SSBO binding = WR_SSBO_CORNER_WEIGHTS16) readonly buffer CornerWeights16 { uint corner_weights16[]; };
float wr_corner_weight(uint k) {
  uint q = (corner_weights16[k >> 1u] >> ((k & 1u) * 16u)) & 0xffffu;
  return float(q) * uintBitsToFloat(WR_COMPACT_WEIGHT_SCALE);
}
#include "gather_weights.glsl"
