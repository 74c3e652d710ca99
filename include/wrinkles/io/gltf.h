// glTF 2.0 characters in: meshes and their primitives, skins, morph
// targets, the node hierarchy and animations, read with Debian's tinygltf and validated here once.
// After load_gltf() succeeds every index in the Scene is in range, every accessor was inside its
// buffer and every float is finite, so evaluation can trust the data.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "wrinkles/io/transform.h"
#include "wrinkles/status.h"

namespace wr::io {

struct Primitive {
  uint32_t vertex_count = 0;
  std::vector<float> positions;     // 3 per vertex (POSITION, the bind pose)
  std::vector<float> normals;       // 3 per vertex, or empty
  std::vector<float> tangents;      // 4 per vertex, or empty
  std::vector<float> uv0, uv1;      // 2 per vertex, or empty
  std::vector<float> color0;        // 4 per vertex (RGB gets alpha 1), or empty
  std::vector<float> wrinkle_bias;  // 1 per vertex (_WRINKLE_BIAS, clamped to [-1, 1]), or empty
  std::vector<uint16_t> joints;     // 4 per influence set per vertex (JOINTS_0, then JOINTS_1)
  std::vector<float> weights;       // matching WEIGHTS_n, renormalised to sum 1
  uint32_t influences = 0;          // 0, 4 or 8 joints per vertex
  std::vector<uint32_t> indices;    // triangle list (strips and fans converted)
  std::vector<std::vector<float>> morph_positions;  // per target: 3 per vertex (deltas)
  // load_gltf may reorder a triangle primitive's vertices for the weights kernel (LoadOptions): vertex i
  // here is the file's vertex file_vertex[i]. Empty: the file's own order. Every array above is in
  // this order (indices refer to it); io's outputs that name vertices (`wrinkles weights`' rows, the
  // Python module's arrays) map back to the file's order through it (file_order in instance.h).
  std::vector<uint32_t> file_vertex;
  int material = -1;
  int mode = 4;  // the glTF mode as given
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;      // triangle primitives only (points and lines are skipped)
  std::vector<float> default_weights;     // morph weights (mesh.weights, or zeros)
  std::vector<std::string> target_names;  // morph target names (mesh.extras.targetNames), or empty
  uint32_t skipped_primitives = 0;
  // Where skinning puts the origin of this mesh's deformed positions (skinning_pose): the centre of its
  // rest bounding box, carried by the joint slot with the largest summed skin weight (-1: none).
  float anchor[3] = {0, 0, 0};
  int anchor_joint = -1;
};

struct Node {
  std::string name;
  int mesh = -1, skin = -1, parent = -1;
  std::vector<int> children;
  float translation[3] = {0, 0, 0};
  float rotation[4] = {0, 0, 0, 1};
  float scale[3] = {1, 1, 1};
  bool has_matrix = false;
  Mat4 matrix = identity4();
  std::vector<float> weights;  // morph weights override, or empty
};

struct Skin {
  std::string name;
  std::vector<int> joints;
  std::vector<Mat4> inverse_bind;  // one per joint (identity when the file gives none)
  int skeleton = -1;               // the skeleton root as given, or -1
};

enum class AnimationPath : uint8_t { translation, rotation, scale, weights };
enum class AnimationInterpolation : uint8_t { step, linear, cubic_spline };

struct AnimationSampler {
  std::vector<float> input;   // key times, non-decreasing
  std::vector<float> output;  // values: components per key (x3 for CUBICSPLINE: in, value, out)
  AnimationInterpolation interpolation = AnimationInterpolation::linear;
};

struct AnimationChannel {
  int sampler = -1, node = -1;
  AnimationPath path = AnimationPath::translation;
};

struct Animation {
  std::string name;
  std::vector<AnimationSampler> samplers;
  std::vector<AnimationChannel> channels;
  float duration = 0;  // the largest key time
};

struct ImageRef {
  std::string name, uri, mime_type;
  int buffer_view = -1;
  bool embedded = false;       // data URI or buffer view
  std::vector<uint8_t> bytes;  // the encoded file (PNG, JPEG...), when it could be read
};

struct Material {
  std::string name;
  int normal_texture = -1;  // texture index
  int normal_image = -1;    // that texture's image
  float normal_scale = 1;
  // The normal texture's KHR_texture_transform as a 2 x 3 matrix (uv' = M * (u, v, 1)), identity when
  // it has none: M = T(offset) * R(rotation) * S(scale), as the extension defines it.
  float normal_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};
  int normal_texcoord = 0;  // the TEXCOORD_n the normal texture reads (the extension's texCoord wins)
  float base_color[4] = {1, 1, 1, 1};                  // pbrMetallicRoughness.baseColorFactor (linear)
  int base_color_texture = -1;                         // baseColorTexture's texture index, or -1
  int base_color_image = -1;                           // that texture's image, or -1
  float base_color_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};  // baseColorTexture's KHR_texture_transform
  int base_color_texcoord = 0;                         // the TEXCOORD_n it reads
  // occlusionTexture: its red channel darkens the indirect light, 1 + strength * (red - 1).
  int occlusion_texture = -1, occlusion_image = -1;   // texture and image indices, or -1
  float occlusion_strength = 1;                       // in [0, 1]
  float occlusion_uv[2][3] = {{1, 0, 0}, {0, 1, 0}};  // its KHR_texture_transform
  int occlusion_texcoord = 0;                         // the TEXCOORD_n it reads
  // The UV set and transform the mesh's other texture-space data (a rig's wrinkle maps, masks and
  // layers, a rig's base normal map) is read through: the normal texture's when the material has one,
  // else the base colour texture's, else TEXCOORD_0 untransformed.
  const float (&map_uv() const)[2][3] {
    return normal_texture >= 0 || base_color_texture < 0 ? normal_uv : base_color_uv;
  }
  int map_texcoord() const {
    return normal_texture >= 0 || base_color_texture < 0 ? normal_texcoord : base_color_texcoord;
  }
};

struct Scene {
  std::string path;
  std::vector<Mesh> meshes;
  std::vector<Node> nodes;
  std::vector<Skin> skins;
  std::vector<Animation> animations;
  std::vector<ImageRef> images;
  std::vector<int> texture_images;  // image of each texture (-1 if none)
  std::vector<Material> materials;
  std::vector<int> roots;  // nodes of the default scene (or every parentless node)
  std::vector<std::string> extensions_used, extensions_required;
  std::vector<std::string> warnings;
};

// Bounded loading: nothing is allocated beyond what the file's bytes justify, except
// the values of accessors without a bufferView (zeros, or sparse) and of morph targets without
// POSITION, which the file asks for without storing: at most this many per file (16M values; a
// character with 50 sparse morph targets on 100k vertices needs 15M). EXT_meshopt_compression's
// decoded bytes are bounded too (src/io/gltf_extensions.h: 64 times the compressed bytes, 1 GiB).
inline constexpr uint64_t kMaxUnstoredValues = uint64_t(1) << 24;

// Loads a .gltf (with its .bin files and images) or a .glb. Returns ok, or a code and one line
// "PATH: cause" (status.h): file_not_found / io_error (cannot read it), unknown_format (not glTF),
// unsupported (a required extension, a .glb version), data_too_short (truncated), too_large (over a
// limit above), else invalid_data (tinygltf's parse errors, a node cycle, an accessor outside its
// buffer, a joint or index out of range, a non-finite value...). Things that can be repaired are repaired and listed in
// scene.warnings: skin weights that do not sum to 1 are renormalised, unsupported primitive modes are
// skipped.
// How load_gltf orders a triangle primitive's vertices. Reordered, they come in the order a spatial
// sort of its faces first uses them (meshoptimizer's spatial sort and vertex-fetch remap; the faces
// keep the file's order and Primitive::file_vertex maps back), so a mesh exported in a scattered
// vertex order is read by the weights kernel as if it were ordered.
enum class VertexOrder : uint8_t {
  when_scattered,  // the default: reordered when the file's order reads each position's bytes more
                   // than kScatteredOverfetch times over (meshoptimizer's vertex fetch simulation)
  file,            // the file's order, always
  always,          // reordered, always
};
inline constexpr float kScatteredOverfetch = 2.0f;
struct LoadOptions {
  VertexOrder vertex_order = VertexOrder::when_scattered;
};

Status load_gltf(const std::string& path, Scene& scene, const LoadOptions& options = {});

// The same from bytes in memory; `name` is what messages call it, external files resolve against
// base_dir.
Status load_gltf_memory(std::span<const uint8_t> bytes, const std::string& name, const std::string& base_dir,
                        Scene& scene, const LoadOptions& options = {});

// ---- evaluation at a time -------------------------------------------------------------------------
struct Pose {
  std::vector<Node> nodes;                // local TRS after the animation
  std::vector<Mat4> world;                // global transform of every node
  std::vector<std::vector<float>> morph;  // morph weights per node (of its mesh)
};

// Samples `animation` (-1: none, the rest pose of the file) at `time` (clamped to the animation's
// range): STEP, LINEAR (rotations by normalised slerp on the short arc) and CUBICSPLINE.
void evaluate_pose(const Scene& scene, int animation, float time, Pose& pose);

// The deformed positions of mesh instance `node` (morph targets, then linear blend skinning), one
// packed float3 array per primitive. For a skinned mesh, lengths are divided by the uniform scale of
// the skeleton root relative to its bind pose, so moving, rotating or uniformly
// scaling the whole character changes no area ratio. A mesh without a skin stays in mesh space.
void deform_instance(const Scene& scene, int node, const Pose& pose,
                     std::vector<std::vector<float>>& positions);

// The skinning transforms of mesh instance `node` at a pose. Positions are taken relative to the
// mesh's anchor (Mesh::anchor, its rest bounding-box centre): q = p - anchor. Joint matrix j =
// T(-origin) * world(joint j) * inverseBind(j) * T(anchor) (the whole chain composed in double,
// rounded to float once), where origin is the anchor carried by its joint to where it stands now (the
// skeleton root's world position when the mesh has no anchor joint); inv_scale is 1 / (the skeleton
// root's uniform scale relative to its bind pose), by which deformed positions are multiplied. So
// deformed positions are small numbers near the part itself, in the root's bind-pose units: a
// character that walks far from the origin, a centimetre rig under a 0.01 scale, or a small part
// with sub-millimetre triangles far from the root loses no precision; `display` puts them back where
// the character stands. deform_instance() computes each vertex in double from the float inputs and
// rounds once:
//   p' = float(inv_scale * sum_k w_k * (M_jk * (p - anchor + sum_t m_t d_t)))
// (targets t and influences k in order, zero weights skipped, each product and sum in double); a mesh
// without a skin gives p - anchor + sum_t m_t d_t. The GPU path (src/gl) repeats those operations in
// the same order.
struct SkinningPose {
  bool skinned = false;  // the node has a skin
  std::vector<Mat4>
      joint_matrices;  // T(-origin) * world(joint) * inverseBind * T(anchor), composed in double
  float inv_scale = 1.0f;
  float rest_origin[3] = {0, 0, 0};  // the anchor, subtracted from rest positions first
  Mat4 display = identity4();        // deformed positions back to the world: T(origin) * S(1 / inv_scale),
                                     // or world(node) * T(anchor) without a skin
};
SkinningPose skinning_pose(const Scene& scene, int node, const Pose& pose);

// The nodes that instance a deformed mesh (skinned or with morph targets), in node order.
std::vector<int> deformed_instances(const Scene& scene);

}  // namespace wr::io
