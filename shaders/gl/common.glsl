// Blocks and functions shared by the pipeline's shaders (src/gl/renderer.cpp runs them). Included after
// wrinkles_gpu.h. The C++ side of every block is include/wrinkles/gl/gpu_types.h; a test compares
// the offsets the GL reports with the C++ offsetof.
#ifndef WR_COMMON_GLSL
#define WR_COMMON_GLSL
#include "wrinkles_gpu.h"
#include "wrinkles_shared.h"
#include "wrinkles.glsl"

// One vertex of the mesh as uploaded once (rest pose, attributes, skin, smoothing group).
struct VertexIn {
  vec4 rest;      // xyz rest position, w = rest-pose bias in [-1, 1]
  vec4 normal;    // xyz rest normal, w = 1 when the vertex shares its point with another vertex
  vec4 tangent;   // xyz rest tangent, w = handedness (+1 / -1)
  vec2 uv;
  uint group;     // what the per-frame average runs over (topology.h vertex_groups)
  uint point;     // the welded point id
  uvec4 joints0, joints1;
  vec4 weights0, weights1;
  uint influences;  // 0: not skinned (its primitive has no skin weights)
  uint pad0, pad1, pad2;
};

struct DeformedVertex {
  vec4 position;  // xyz; w = 1
  vec4 normal;    // xyz
  vec4 tangent;   // xyz, w = handedness
};

layout(std140, binding = WR_UBO_MESH) uniform MeshParams {
  uint vertex_count;
  uint face_count;
  uint morph_count;
  uint influences;          // 0, 4 or 8 joints per vertex
  uint joint_count;
  uint skinned;             // 1: linear blend skinning, 0: morphs only (mesh space)
  uint smoothing;           // WR_SMOOTH_*
  uint accumulation_width;  // texels per row of the geometry path's target
  float inv_scale;          // 1 / skeleton root scale relative to bind (io/gltf.h skinning_pose)
  float gain_stretch;
  float gain_compress;
  uint weight_path;         // WR_PATH_*
} mesh;

// SPEC.md section 3's response and bias, NaN-safe like wr::finish_weight (weights.h).
float wr_finish_weight(float point_weight, float bias) {
  float gain = point_weight < 0.0 ? mesh.gain_stretch : mesh.gain_compress;
  precise float x = gain * point_weight + bias;
  float lower = -1.0 < x ? x : -1.0;
  return lower < 1.0 ? lower : 1.0;
}

bool wr_finite(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

// |cross(b - a, c - a)|, the operations of src/core/area.h in the same order (float where |cross|^2 is
// a normal float, else double). Returns -1 when an input is not finite.
float wr_twice_area(vec3 a, vec3 b, vec3 c) {
  precise vec3 e1 = b - a;
  precise vec3 e2 = c - a;
  precise float cx = e1.y * e2.z - e1.z * e2.y;
  precise float cy = e1.z * e2.x - e1.x * e2.z;
  precise float cz = e1.x * e2.y - e1.y * e2.x;
  precise float len2 = cx * cx + cy * cy + cz * cz;
  if (len2 >= 1.17549435e-38 && len2 <= 3.40282347e38) return sqrt(len2);
  if (!wr_finite(a) || !wr_finite(b) || !wr_finite(c)) return -1.0;
  precise dvec3 d1 = dvec3(b) - dvec3(a);
  precise dvec3 d2 = dvec3(c) - dvec3(a);
  precise double x = d1.y * d2.z - d1.z * d2.y;
  precise double y = d1.z * d2.x - d1.x * d2.z;
  precise double z = d1.x * d2.y - d1.y * d2.x;
  return float(sqrt(x * x + y * y + z * z));
}

// Texel of a bin (a point id, or a vertex id in vertex-index mode) in the geometry path's target.
ivec2 wr_bin_texel(uint bin) { return ivec2(int(bin % mesh.accumulation_width), int(bin / mesh.accumulation_width)); }

#endif
