#version 450
// The compute path's per-vertex gather (gather_weights.glsl) with the float corner weights.
#include "common.glsl"
layout(std430, WR_SET_SSBO binding = WR_SSBO_CORNER_WEIGHTS) readonly buffer CornerWeights { float corner_weights[]; };
float wr_corner_weight(uint k) { return corner_weights[k]; }
#include "gather_weights.glsl"
