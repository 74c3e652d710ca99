// GPU deformation: morph targets, then linear blend skinning, then the skeleton root's scale
// normalisation; the operations of wr::io::deform_instance (src/io/gltf_pose.cpp) in the same order,
// `precise` so that no compiler fuses them differently.
#ifndef WR_DEFORM_GLSL
#define WR_DEFORM_GLSL

layout(std430, WR_SET_SSBO binding = WR_SSBO_VERTICES) readonly buffer Vertices { VertexIn vertices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_MORPH_DELTAS) readonly buffer MorphDeltas { float morph_deltas[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_JOINT_MATRICES) readonly buffer JointMatrices { mat4 joint_matrices[]; };
layout(std430, WR_SET_SSBO binding = WR_SSBO_MORPH_WEIGHTS) readonly buffer MorphWeights { float morph_weights[]; };

uint wr_joint(uint v, uint k) { return k < 4u ? vertices[v].joints0[k] : vertices[v].joints1[k - 4u]; }
float wr_joint_weight(uint v, uint k) { return k < 4u ? vertices[v].weights0[k] : vertices[v].weights1[k - 4u]; }

vec3 wr_morphed_position(uint v) {
  precise vec3 p = vertices[v].rest.xyz;
  for (uint t = 0u; t < mesh.morph_count; ++t) {
    float w = morph_weights[t];
    if (w == 0.0) continue;
    uint o = 3u * (t * mesh.vertex_count + v);
    precise vec3 d = vec3(morph_deltas[o], morph_deltas[o + 1u], morph_deltas[o + 2u]);
    p += w * d;
  }
  return p;
}

vec3 wr_deform_position(uint v) {
  precise vec3 p = wr_morphed_position(v);
  if (mesh.skinned == 0u || vertices[v].influences == 0u) return p;
  precise vec3 r = vec3(0.0);
  for (uint k = 0u; k < vertices[v].influences; ++k) {
    float w = wr_joint_weight(v, k);
    uint j = wr_joint(v, k);
    if (w == 0.0 || j >= mesh.joint_count) continue;
    mat4 m = joint_matrices[j];
    precise vec3 q = m[0].xyz * p.x + m[1].xyz * p.y + m[2].xyz * p.z + m[3].xyz;
    r += w * q;
  }
  precise vec3 out_p = r * mesh.inv_scale;
  return out_p;
}

// Directions (normal, tangent) by the same blend of the joints' linear parts.
vec3 wr_deform_direction(uint v, vec3 d) {
  if (mesh.skinned == 0u || vertices[v].influences == 0u) return d;
  vec3 r = vec3(0.0);
  for (uint k = 0u; k < vertices[v].influences; ++k) {
    float w = wr_joint_weight(v, k);
    uint j = wr_joint(v, k);
    if (w == 0.0 || j >= mesh.joint_count) continue;
    r += w * (mat3(joint_matrices[j]) * d);
  }
  return r;
}

#endif
