// GPU deformation: morph targets, then linear blend skinning, then the skeleton root's scale
// normalisation; the operations of wr::io::deform_instance (src/io/gltf_pose.cpp) in the same order
// and in double, `precise` so that no compiler fuses them differently.
#ifndef WR_DEFORM_GLSL
#define WR_DEFORM_GLSL

layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTICES) readonly buffer Vertices { VertexIn vertices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_MORPH_DELTAS) readonly buffer MorphDeltas { float morph_deltas[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_JOINT_MATRICES) readonly buffer JointMatrices { vec4 joint_columns[]; };

// Joint j's matrix (column-major, 4 columns a joint). Read as columns, not as a mat4 array: the HLSL
// that spirv-cross makes of a mat4 array loads a uint matrix, which glslang's HLSL front end turns into
// SPIR-V that spirv-val refuses.
mat4 wr_joint_matrix(uint j) {
  return mat4(joint_columns[4u * j], joint_columns[4u * j + 1u], joint_columns[4u * j + 2u], joint_columns[4u * j + 3u]);
}
layout(std430, WR_SET_SSBO binding = WR_SSBO_MORPH_WEIGHTS) readonly buffer MorphWeights { float morph_weights[]; };

uint wr_joint(uint v, uint k) { return k < 4u ? vertices[v].joints0[k] : vertices[v].joints1[k - 4u]; }
float wr_joint_weight(uint v, uint k) { return k < 4u ? vertices[v].weights0[k] : vertices[v].weights1[k - 4u]; }

// Positions are computed in double from the float inputs and rounded to float once, as the CPU does:
// a vertex's own rounding is then half a float step of its deformed position, however far the joints
// carried it (small triangles far from the skeleton's root keep their areas). A host without 64-bit
// floats (a Vulkan device without shaderFloat64, Metal) defines WR_DEFORM_FLOAT: the same operations
// in float, relative to the same anchor (the positions stay small), within float roundings of the
// CPU's bits instead of equal to them.
#ifdef WR_DEFORM_FLOAT
#define WR_REAL float
#define WR_REAL3 vec3
#define WR_REAL4X4 mat4
#else
#define WR_REAL double
#define WR_REAL3 dvec3
#define WR_REAL4X4 dmat4
#endif

WR_REAL3 wr_morphed_position_d(uint v) {
  precise WR_REAL3 p = WR_REAL3(vertices[v].rest.xyz) - WR_REAL3(mesh.rest_origin.xyz);
  for (uint t = 0u; t < mesh.morph_count; ++t) {
    float w = morph_weights[t];
    if (w == 0.0) continue;
    uint o = 3u * (t * mesh.vertex_count + v);
    precise WR_REAL3 d = WR_REAL3(morph_deltas[o], morph_deltas[o + 1u], morph_deltas[o + 2u]);
    p += WR_REAL(w) * d;
  }
  return p;
}

vec3 wr_deform_position(uint v) {
  precise WR_REAL3 p = wr_morphed_position_d(v);
  if (mesh.skinned == 0u || vertices[v].influences == 0u) return vec3(p);
  precise WR_REAL3 r = WR_REAL3(0.0);
  for (uint k = 0u; k < vertices[v].influences; ++k) {
    float w = wr_joint_weight(v, k);
    uint j = wr_joint(v, k);
    if (w == 0.0 || j >= mesh.joint_count) continue;
    WR_REAL4X4 m = WR_REAL4X4(wr_joint_matrix(j));
    precise WR_REAL3 q = m[0].xyz * p.x + m[1].xyz * p.y + m[2].xyz * p.z + m[3].xyz;
    r += WR_REAL(w) * q;
  }
  precise WR_REAL3 out_p = r * WR_REAL(mesh.inv_scale);
  return vec3(out_p);
}

// Directions (normal, tangent) by the same blend of the joints' linear parts.
vec3 wr_deform_direction(uint v, vec3 d) {
  if (mesh.skinned == 0u || vertices[v].influences == 0u) return d;
  vec3 r = vec3(0.0);
  for (uint k = 0u; k < vertices[v].influences; ++k) {
    float w = wr_joint_weight(v, k);
    uint j = wr_joint(v, k);
    if (w == 0.0 || j >= mesh.joint_count) continue;
    r += w * (mat3(wr_joint_matrix(j)) * d);
  }
  return r;
}

#endif
