// Evaluating a glTF scene at a time: animation sampling (glTF 2.0 spec, "Animations" and appendix
// "Interpolation"), node transforms, morph targets, then linear blend skinning.
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include "wrinkles/curves.h"
#include "wrinkles/io/gltf.h"

namespace wr::io {
namespace {

// Key segment for time t: keys i, i + 1 and the fraction u; clamps outside the range.
void segment(const std::vector<float>& times, float t, size_t& i, float& u) {
  if (times.size() < 2 || !(t > times.front())) {
    i = 0;
    u = 0;
    return;
  }
  if (t >= times.back()) {
    i = times.size() - 1;
    u = 0;
    return;
  }
  i = size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  const float dt = times[i + 1] - times[i];
  u = dt > 0 ? (t - times[i]) / dt : 0;
}

// A unit quaternion in place; a zero one becomes the identity (0, 0, 0, 1).
void normalize_quaternion(float* q) {
  float len = 0;
  for (int k = 0; k < 4; ++k) len += q[k] * q[k];
  len = std::sqrt(len);
  for (int k = 0; k < 4; ++k) q[k] = len > 0 ? q[k] / len : (k == 3 ? 1.0f : 0.0f);
}

// Spherical interpolation along the short arc (glTF: "the shortest path"), linear (then renormalised)
// where the two are within about 1.8 degrees. Written out rather than glm::slerp: GLM falls back to
// linear only below 1 - epsilon, where acos has already lost most of its digits.
void slerp_short(const float* a, const float* b, float u, float* out) {
  float d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  float bb[4] = {b[0], b[1], b[2], b[3]};
  if (d < 0) d = -d, bb[0] = -bb[0], bb[1] = -bb[1], bb[2] = -bb[2], bb[3] = -bb[3];  // the short arc
  float wa = 1 - u, wb = u;
  if (d < 0.9995f) {
    const float theta = std::acos(std::min(d, 1.0f)), s = std::sin(theta);
    wa = std::sin((1 - u) * theta) / s;
    wb = std::sin(u * theta) / s;
  }
  for (int k = 0; k < 4; ++k) out[k] = wa * a[k] + wb * bb[k];
  normalize_quaternion(out);
}

// The sampler's value at t into out[0..width).
void sample(const AnimationSampler& s, size_t width, bool rotation, float t, float* out) {
  if (s.input.empty()) return;
  size_t i;
  float u;
  segment(s.input, t, i, u);
  if (s.interpolation == AnimationInterpolation::cubic_spline) {
    // Each key holds (in-tangent, value, out-tangent), width values each.
    auto value = [&](size_t key, size_t part, size_t k) { return s.output[(3 * key + part) * width + k]; };
    if (u == 0 || i + 1 >= s.input.size()) {
      for (size_t k = 0; k < width; ++k) out[k] = value(i, 1, k);
    } else {
      const float dt = s.input[i + 1] - s.input[i];
      for (size_t k = 0; k < width; ++k)
        out[k] = hermite(value(i, 1, k), value(i, 2, k), value(i + 1, 1, k), value(i + 1, 0, k), u, dt);
    }
    if (rotation) normalize_quaternion(out);
    return;
  }
  const float* a = &s.output[i * width];
  if (s.interpolation == AnimationInterpolation::step || u == 0 || i + 1 >= s.input.size()) {
    std::copy(a, a + width, out);
    return;
  }
  const float* b = &s.output[(i + 1) * width];
  if (rotation) return slerp_short(a, b, u, out);
  for (size_t k = 0; k < width; ++k) out[k] = a[k] + (b[k] - a[k]) * u;
}

Mat4 local_matrix(const Node& n) {
  return n.has_matrix ? n.matrix : compose_trs(n.translation, n.rotation, n.scale);
}

// Column-major 4x4 in double: the joint chain is composed in double so that a character far from
// the origin, or a centimetre rig under a 0.01 scale, keeps its precision (docs/conventions.md).
using Mat4d = glm::dmat4;

Mat4d to_double(const Mat4& m) { return Mat4d(glm::make_mat4(m.data())); }

Mat4d local_matrix_d(const Node& n) {
  if (n.has_matrix) return to_double(n.matrix);
  // As compose_trs (transform.cpp), in double: R's columns scaled by S, T in the last column.
  Mat4d m = glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
  for (int c = 0; c < 3; ++c) m[c] *= double(n.scale[c]);
  m[3] = glm::dvec4(n.translation[0], n.translation[1], n.translation[2], 1.0);
  return m;
}

// World transform of `node` at the pose, in double, memoised in `cache` (valid[] marks entries).
// Iterative (a chain of 10^5 nodes would overflow the stack recursing).
const Mat4d& world_d(const Scene& scene, const Pose& pose, int node, std::vector<Mat4d>& cache,
                     std::vector<unsigned char>& valid) {
  thread_local std::vector<int> chain;
  chain.clear();
  for (int k = node; k >= 0 && !valid[size_t(k)]; k = scene.nodes[size_t(k)].parent) chain.push_back(k);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const int k = *it, parent = scene.nodes[size_t(k)].parent;
    const Mat4d local = local_matrix_d(pose.nodes[size_t(k)]);
    cache[size_t(k)] = parent >= 0 ? cache[size_t(parent)] * local : local;
    valid[size_t(k)] = 1;
  }
  return cache[size_t(node)];
}

// Uniform scale of a transform: the cube root of |det| of its 3x3 part.
double uniform_scale_d(const Mat4d& m) { return std::cbrt(std::fabs(glm::determinant(glm::dmat3(m)))); }

}  // namespace

void evaluate_pose(const Scene& scene, int animation, float time, Pose& pose) {
  pose.nodes = scene.nodes;
  pose.morph.assign(scene.nodes.size(), {});
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    const Node& n = scene.nodes[i];
    if (n.mesh >= 0)
      pose.morph[i] = n.weights.empty() ? scene.meshes[size_t(n.mesh)].default_weights : n.weights;
    if (n.mesh >= 0) pose.morph[i].resize(scene.meshes[size_t(n.mesh)].default_weights.size(), 0.0f);
  }
  if (animation >= 0 && size_t(animation) < scene.animations.size()) {
    const Animation& anim = scene.animations[size_t(animation)];
    for (const AnimationChannel& ch : anim.channels) {
      Node& n = pose.nodes[size_t(ch.node)];
      const AnimationSampler& s = anim.samplers[size_t(ch.sampler)];
      n.has_matrix = false;  // an animated node is driven by TRS (glTF: animated nodes have no matrix)
      switch (ch.path) {
        case AnimationPath::translation:
          sample(s, 3, false, time, n.translation);
          break;
        case AnimationPath::rotation:
          sample(s, 4, true, time, n.rotation);
          break;
        case AnimationPath::scale:
          sample(s, 3, false, time, n.scale);
          break;
        case AnimationPath::weights: {
          std::vector<float>& w = pose.morph[size_t(ch.node)];
          sample(s, w.size(), false, time, w.data());
          break;
        }
      }
    }
  }
  // World transforms, parents first (the hierarchy was checked acyclic at load time).
  pose.world.assign(scene.nodes.size(), identity4());
  std::vector<unsigned char> done(scene.nodes.size(), 0);
  std::vector<int> chain;
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    chain.clear();
    for (int k = int(i); k >= 0 && !done[size_t(k)]; k = scene.nodes[size_t(k)].parent) chain.push_back(k);
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const int k = *it, parent = scene.nodes[size_t(k)].parent;
      const Mat4 local = local_matrix(pose.nodes[size_t(k)]);
      pose.world[size_t(k)] = parent >= 0 ? multiply(pose.world[size_t(parent)], local) : local;
      done[size_t(k)] = 1;
    }
  }
}

std::vector<int> deformed_instances(const Scene& scene) {
  std::vector<int> out;
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    const Node& n = scene.nodes[i];
    if (n.mesh < 0) continue;
    const Mesh& mesh = scene.meshes[size_t(n.mesh)];
    bool morphs = !mesh.default_weights.empty(), skinned = n.skin >= 0;
    bool has_triangles = false;
    for (const Primitive& p : mesh.primitives) has_triangles |= !p.indices.empty();
    if ((morphs || skinned) && has_triangles) out.push_back(int(i));
  }
  return out;
}

SkinningPose skinning_pose(const Scene& scene, int node_index, const Pose& pose) {
  const Node& node = scene.nodes[size_t(node_index)];
  const Mesh& mesh = scene.meshes[size_t(node.mesh)];
  SkinningPose out;
  std::copy_n(mesh.anchor, 3, out.rest_origin);
  const Skin* skin = node.skin >= 0 ? &scene.skins[size_t(node.skin)] : nullptr;
  if (!skin) {  // positions stay in mesh space, relative to the anchor
    out.display = pose.world[size_t(node_index)];
    for (size_t k = 0; k < 3; ++k)
      out.display[12 + k] =
          float(double(out.display[k]) * mesh.anchor[0] + double(out.display[4 + k]) * mesh.anchor[1] +
                double(out.display[8 + k]) * mesh.anchor[2] + double(out.display[12 + k]));
    return out;
  }
  out.skinned = true;
  double scale = 1.0;
  // The root: the skin's skeleton when it is one of the joints, else the first joint with no
  // joint above it. Its bind transform is the inverse of its inverse bind matrix, so its scale
  // now relative to the bind pose is scale(world) * scale(IBM).
  size_t root = skin->joints.size();
  if (skin->skeleton >= 0) {
    const auto it = std::find(skin->joints.begin(), skin->joints.end(), skin->skeleton);
    if (it != skin->joints.end()) root = size_t(it - skin->joints.begin());
  }
  for (size_t j = 0; j < skin->joints.size() && root == skin->joints.size(); ++j) {
    bool below_a_joint = false;
    for (int p = scene.nodes[size_t(skin->joints[j])].parent; p >= 0 && !below_a_joint;
         p = scene.nodes[size_t(p)].parent)
      below_a_joint = std::find(skin->joints.begin(), skin->joints.end(), p) != skin->joints.end();
    if (!below_a_joint) root = j;
  }
  // Joint matrices relative to the mesh's anchor where it stands now, composed in double and rounded
  // once: M_j = T(-origin) * world(joint j) * inverseBind(j). Translation changes no area, so the
  // weights are the same; the floats that skinning then works with stay small near the part.
  std::vector<Mat4d> cache(scene.nodes.size());
  std::vector<unsigned char> valid(scene.nodes.size(), 0);
  double origin[3] = {0, 0, 0};
  if (root < skin->joints.size()) {
    const Mat4d& root_world = world_d(scene, pose, skin->joints[root], cache, valid);
    for (int k = 0; k < 3; ++k) origin[k] = root_world[3][k];
    scale = uniform_scale_d(root_world) * uniform_scale_d(to_double(skin->inverse_bind[root]));
  }
  if (mesh.anchor_joint >= 0 && size_t(mesh.anchor_joint) < skin->joints.size()) {
    const size_t a = size_t(mesh.anchor_joint);
    const Mat4d m = world_d(scene, pose, skin->joints[a], cache, valid) * to_double(skin->inverse_bind[a]);
    const glm::dvec4 at = m * glm::dvec4(mesh.anchor[0], mesh.anchor[1], mesh.anchor[2], 1.0);
    for (int k = 0; k < 3; ++k) origin[k] = at[k];
  }
  if (!(scale > 0) || !std::isfinite(scale)) scale = 1.0;
  out.inv_scale = float(1.0 / scale);
  out.joint_matrices.resize(skin->joints.size());
  for (size_t j = 0; j < skin->joints.size(); ++j) {
    // Applied to rest positions relative to the anchor: T(-origin) * world * inverseBind * T(anchor).
    Mat4d m = world_d(scene, pose, skin->joints[j], cache, valid) * to_double(skin->inverse_bind[j]);
    m[3] = m * glm::dvec4(mesh.anchor[0], mesh.anchor[1], mesh.anchor[2], 1.0);
    for (int k = 0; k < 3; ++k) m[3][k] -= origin[k];
    const glm::mat4 rounded(m);  // rounded once, to float
    std::copy_n(glm::value_ptr(rounded), 16, out.joint_matrices[j].begin());
  }
  // Where the deformed positions go for display: back to the root's place and scale.
  out.display = identity4();
  for (int k = 0; k < 3; ++k) {
    out.display[size_t(5 * k)] = float(scale);
    out.display[size_t(12 + k)] = float(origin[k]);
  }
  return out;
}

void deform_instance(const Scene& scene, int node_index, const Pose& pose,
                     std::vector<std::vector<float>>& positions) {
  const Node& node = scene.nodes[size_t(node_index)];
  const Mesh& mesh = scene.meshes[size_t(node.mesh)];
  positions.assign(mesh.primitives.size(), {});
  const std::vector<float>& morph = pose.morph[size_t(node_index)];
  const SkinningPose skinning = skinning_pose(scene, node_index, pose);
  const std::vector<Mat4>& joint_matrix = skinning.joint_matrices;
  for (size_t p = 0; p < mesh.primitives.size(); ++p) {
    const Primitive& prim = mesh.primitives[p];
    std::vector<float>& out = positions[p];
    out.resize(prim.positions.size());
    const bool skinned = skinning.skinned && prim.influences;
    const double inv_scale = skinning.inv_scale;
    for (size_t v = 0; v < prim.vertex_count; ++v) {
      // In double from the float inputs, rounded once: a vertex's own rounding is then half a float
      // step of its deformed position, independent of how far the joints carried it.
      double q[3];
      for (size_t c = 0; c < 3; ++c)
        q[c] = double(prim.positions[3 * v + c]) - double(skinning.rest_origin[c]);
      for (size_t t = 0; t < prim.morph_positions.size() && t < morph.size(); ++t) {
        const double w = morph[t];
        if (w == 0) continue;
        for (size_t c = 0; c < 3; ++c) q[c] += w * double(prim.morph_positions[t][3 * v + c]);
      }
      if (skinned) {
        double r[3] = {0, 0, 0};
        for (uint32_t k = 0; k < prim.influences; ++k) {
          const double w = prim.weights[v * prim.influences + k];
          const uint16_t j = prim.joints[v * prim.influences + k];
          if (w == 0 || j >= joint_matrix.size()) continue;
          const Mat4& m = joint_matrix[j];
          for (size_t c = 0; c < 3; ++c)
            r[c] += w * (double(m[c]) * q[0] + double(m[4 + c]) * q[1] + double(m[8 + c]) * q[2] +
                         double(m[12 + c]));
        }
        for (size_t c = 0; c < 3; ++c) q[c] = r[c] * inv_scale;
      }
      for (size_t c = 0; c < 3; ++c) out[3 * v + c] = float(q[c]);
    }
  }
}

}  // namespace wr::io
