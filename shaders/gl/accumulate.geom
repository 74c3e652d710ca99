#version 450
// The talk's geometry shader: rest and skinned triangle areas give the face weight
// s = clamp((A - A') / A, -1, 1); three 1x1 points go to the bins of the triangle's vertices with
// RGB = s * corner weight, A = corner weight, and additive blending sums them. The corner weight is
// the rest corner angle (`angle`, `vertex-index`), 1 (`uniform`), or the precomputed 0/1 of
// `none` (the first face of each vertex carries it).
#include "common.glsl"
layout(triangles) in;
layout(points, max_vertices = 3) out;
layout(location = 0) in VertexData {
  vec3 rest;
  vec3 deformed;
  flat uint bin;
} gs_in[];
layout(location = 0) out vec4 accumulated;
layout(std430, WR_SET_SSBO binding = WR_SSBO_CORNER_WEIGHTS) readonly buffer CornerWeights { float corner_weights[]; };
// Rest twice area per face from the topology: 0 marks a degenerate or ill-conditioned face (the sliver
// rule of docs/definition.md, decided once in double precision on the CPU).
layout(std430, WR_SET_SSBO binding = WR_SSBO_FACE_REST) readonly buffer FaceRest { vec2 face_rest[]; };

// The angle at p; each edge scaled by a power of two first (the angle does not change), so that
// the products cannot overflow or underflow at any scale of coordinates.
float corner_angle(vec3 p, vec3 q, vec3 r) {
  int k1, k2;
  vec3 e1 = wr_power_scaled(q - p, k1), e2 = wr_power_scaled(r - p, k2);
  return atan(length(cross(e1, e2)), dot(e1, e2));
}

void main() {
  // The rest twice area the CPU computed once (the kernel's formula, area.h): 0 when degenerate or
  // ill-conditioned at rest. Not finite now: contributes nothing either.
  float rest = face_rest[gl_PrimitiveIDIn].x;
  float now = wr_twice_area(gs_in[0].deformed, gs_in[1].deformed, gs_in[2].deformed);
  if (rest == 0.0 || now < 0.0) return;
  float s = clamp((rest - now) / rest, -1.0, 1.0);
  for (int c = 0; c < 3; ++c) {
    float w = 1.0;
    if (mesh.smoothing == WR_SMOOTH_ANGLE || mesh.smoothing == WR_SMOOTH_VERTEX_INDEX)
      w = corner_angle(gs_in[c].rest, gs_in[(c + 1) % 3].rest, gs_in[(c + 2) % 3].rest);
    else if (mesh.smoothing == WR_SMOOTH_NONE)
      w = corner_weights[3 * gl_PrimitiveIDIn + c];
    ivec2 texel = wr_bin_texel(gs_in[c].bin);
    ivec2 size = ivec2(mesh.accumulation_width, (mesh.vertex_count + mesh.accumulation_width - 1u) / mesh.accumulation_width);
    gl_Position = vec4((vec2(texel) + 0.5) / vec2(size) * 2.0 - 1.0, 0.0, 1.0);
    gl_PointSize = 1.0;
    accumulated = vec4(vec3(s * w), w);
    EmitVertex();
    EndPrimitive();
  }
}
