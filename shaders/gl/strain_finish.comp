#version 450
// The beyond-the-talk response (gains, then power), temporal smoothing and bias per vertex and channel (strain.h;
// the CPU's StrainFrame::finish). Temporal: y = y_prev + a (x - y_prev), a = 1 - exp(-dt / tau), tau =
// attack while |x| > |y_prev|, release otherwise; the first frame takes y = x. Channel 2 (the
// directional measure's s_v) goes to VERTEX_WEIGHTS_V.
#include "common.glsl"
layout(local_size_x = WR_GROUP_SIZE) in;
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTICES) readonly buffer Vertices { VertexIn vertices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_POINTS_IN) readonly buffer PointsIn { vec2 points_in[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_TEMPORAL) buffer Temporal { vec2 temporal[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTEX_WEIGHTS) writeonly buffer VertexWeights { float vertex_weights[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTEX_WEIGHTS_V) writeonly buffer VertexWeightsV { float vertex_weights_v[]; };

float finish(float s, float bias, inout float state) {
  bool smooth_time = mesh.attack > 0.0 || mesh.release > 0.0;
  if (mesh.power == 1.0 && !smooth_time) return wr_finish_weight(s, bias);
  precise float y = (s < 0.0 ? mesh.gain_stretch : mesh.gain_compress) * s;
  if (mesh.power != 1.0) y = (y < 0.0 ? -1.0 : 1.0) * pow(abs(y), mesh.power);
  if (smooth_time) {
    if (mesh.temporal_started != 0u) {
      float tau = abs(y) > abs(state) ? mesh.attack : mesh.release;
      float a = tau > 0.0 ? 1.0 - exp(-mesh.dt / tau) : 1.0;
      y = state + a * (y - state);
    }
    state = y;
  }
  precise float x = y + bias;
  float lower = -1.0 < x ? x : -1.0;
  return lower < 1.0 ? lower : 1.0;
}

void main() {
  uint v = gl_GlobalInvocationID.x;
  if (v >= mesh.vertex_count) return;
  vec2 s = points_in[v];
  float bias = vertices[v].rest.w;
  vec2 state = temporal[v];
  vertex_weights[v] = finish(s.x, bias, state.x);
  if (mesh.channels == 2u) vertex_weights_v[v] = finish(s.y, bias, state.y);
  temporal[v] = state;
}
