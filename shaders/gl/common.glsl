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
  uint color_rg;    // COLOR_0 as packHalf2x16 (r, g), (b, a): multiplies the base colour (white: none)
  uint color_ba;
  uint pad0;
  vec2 color_uv;    // the UV set the base colour texture reads
  uvec2 pad1;
};

struct DeformedVertex {
  vec4 position;  // xyz; w = 1
  vec4 normal;    // xyz
  vec4 tangent;   // xyz, w = handedness
};

layout(std140, WR_SET_UBO binding = WR_UBO_MESH) uniform MeshParams {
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
  uint strain;              // 1: the gather writes point weights for the beyond-the-talk passes
  uint temporal_started;    // 1: temporal smoothing has a previous frame
  float power;              // the beyond-the-talk response power
  float dt;                 // seconds since the previous frame
  float attack;             // temporal time constants
  float release;
  uint channels;            // weights per vertex: 1, or 2 for the directional measure (s_u, s_v)
  float three;              // 3: what the faces' mean divides by (HLSL compilers turn a division by the constant into * 1/3)
  vec4 rest_origin;         // xyz: subtracted from rest positions before morphs and skinning (the mesh's anchor)
} mesh;

// The definition's response and bias, NaN-safe like wr::finish_weight (weights.h).
float wr_finish_weight(float point_weight, float bias) {
  float gain = point_weight < 0.0 ? mesh.gain_stretch : mesh.gain_compress;
  precise float x = gain * point_weight + bias;
  float lower = -1.0 < x ? x : -1.0;
  return lower < 1.0 ? lower : 1.0;
}

bool wr_finite(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

// Largest absolute component.
float wr_max_abs(vec3 v) { return max(max(abs(v.x), abs(v.y)), abs(v.z)); }

// The exponent e with m = f 2^e, 0.5 <= f < 1, of a finite m > 0 (frexp's), read from its bits, so
// that the shader translates to HLSL and MSL as it is (their frexp and ldexp differ from GLSL's).
int wr_exponent(float m) {
  int biased = (floatBitsToInt(m) >> 23) & 0xff;
  if (biased != 0) return biased - 126;
  return ((floatBitsToInt(m * 16777216.0) >> 23) & 0xff) - 150;  // subnormal: scaled by 2^24 first (exact)
}

// 2^k for -126 <= k <= 127, exactly.
float wr_pow2(int k) { return intBitsToFloat((k + 127) << 23); }

// x 2^k (ldexp's) for |k| <= 300: three exact steps of at most 2^100 (overflow gives inf as ldexp does).
vec3 wr_ldexp(vec3 x, int k) {
  int a = k / 3;
  int b = (k - a) / 2;
  return x * wr_pow2(a) * wr_pow2(b) * wr_pow2(k - a - b);
}
float wr_ldexp(float x, int k) { return wr_ldexp(vec3(x), k).x; }

// v times the power of two that brings its largest component into [0.5, 1) (exact; 0 stays 0), and
// that power's exponent: the direction without overflow or underflow in later products.
vec3 wr_power_scaled(vec3 v, out int exponent) {
  exponent = 0;
  float m = wr_max_abs(v);
  if (m == 0.0) return v;
  exponent = wr_exponent(m);
  return wr_ldexp(v, -exponent);
}

// |cross(b - a, c - a)|: where |cross|^2 is a normal float, the operations of src/core/area.h in the
// same order (so the rest pose gives exactly 0, as on the CPU). Otherwise (overflow, underflow, a
// collapsed triangle) the CPU redoes it in double; here, float-only so that Vulkan and HLSL need no
// Float64: the corners are scaled by a power of two that brings the largest coordinate below 1, then
// each edge by its own power of two, so nothing overflows or underflows, and the scales are put back
// by powers of two (exact). Within a few float roundings of the double result (tests/gl/weights_gpu_test.cpp,
// ExtremeScalesMatchTheCpuWithoutFloat64). Returns -1 when an input is not finite.
float wr_twice_area(vec3 a, vec3 b, vec3 c) {
  precise vec3 e1 = b - a;
  precise vec3 e2 = c - a;
  precise float cx = e1.y * e2.z - e1.z * e2.y;
  precise float cy = e1.z * e2.x - e1.x * e2.z;
  precise float cz = e1.x * e2.y - e1.y * e2.x;
  precise float len2 = cx * cx + cy * cy + cz * cz;
  if (len2 >= 1.17549435e-38 && len2 <= 3.40282347e38) return sqrt(len2);
  if (!wr_finite(a) || !wr_finite(b) || !wr_finite(c)) return -1.0;
  float largest = max(max(wr_max_abs(a), wr_max_abs(b)), wr_max_abs(c));
  if (largest == 0.0) return 0.0;
  int scale = wr_exponent(largest);  // largest = m * 2^scale, 0.5 <= m < 1
  precise vec3 f1 = wr_ldexp(b, -scale) - wr_ldexp(a, -scale);
  precise vec3 f2 = wr_ldexp(c, -scale) - wr_ldexp(a, -scale);
  int k1, k2;
  precise vec3 g1 = wr_power_scaled(f1, k1);
  precise vec3 g2 = wr_power_scaled(f2, k2);
  if (g1 == vec3(0.0) || g2 == vec3(0.0)) return 0.0;
  precise vec3 n = cross(g1, g2);
  precise float len = sqrt(dot(n, n));
  return wr_ldexp(len, k1 + k2 + 2 * scale);
}

// Texel of a bin (a point id, or a vertex id in vertex-index mode) in the geometry path's target.
ivec2 wr_bin_texel(uint bin) { return ivec2(int(bin % mesh.accumulation_width), int(bin / mesh.accumulation_width)); }

#endif
