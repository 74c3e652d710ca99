// How close the float pipeline (evaluate_pose -> skinning_pose -> deform_instance -> compute_weights)
// comes to the same weights computed in double from the same file: an independent oracle written
// here from SPEC.md section 3 (world matrices, linear blend skinning, areas and rest corner angles all
// in double). It measures the float rounding that SPEC asks us to keep small on real rigs: Blender's
// character (metre vertex data under a centimetre armature) and a Mixamo-style rig built here
// (centimetre vertex data and inverse bind matrices under a 0.01 armature scale, walking 50 m away).
// Measured (WRINKLES_TEST_VERBOSE=1): character 4.5e-6, centimetre rig 6.5e-6; skinning in world space
// instead of relative to the root gave 8.6e-6 and 3.3e-4.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "../temp_folder.h"
#include "gltf_builder.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"

namespace wr::io {
namespace {

using M4 = std::array<double, 16>;

M4 mul(const M4& a, const M4& b) {
  M4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row)
      for (int k = 0; k < 4; ++k) r[size_t(c * 4 + row)] += a[size_t(k * 4 + row)] * b[size_t(c * 4 + k)];
  return r;
}

M4 local(const Node& n) {
  M4 m{};
  if (n.has_matrix) {
    for (size_t k = 0; k < 16; ++k) m[k] = n.matrix[k];
    return m;
  }
  const double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 2 * (x * y - z * w), 1 - 2 * (x * x + z * z),
                       2 * (y * z + x * w), 2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) m[size_t(4 * c + k)] = r[3 * c + k] * n.scale[c];
  for (int k = 0; k < 3; ++k) m[size_t(12 + k)] = n.translation[k];
  m[15] = 1;
  return m;
}

M4 world(const Scene& scene, const Pose& pose, int node) {
  const int parent = scene.nodes[size_t(node)].parent;
  return parent >= 0 ? mul(world(scene, pose, parent), local(pose.nodes[size_t(node)])) : local(pose.nodes[size_t(node)]);
}

double det_scale(const M4& m) {
  return std::cbrt(std::fabs(m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) + m[8] * (m[1] * m[6] - m[5] * m[2])));
}

struct D3 {
  double x, y, z;
};
D3 sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double norm(D3 a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }
double angle(D3 at, D3 u, D3 v) {
  const D3 a = sub(u, at), b = sub(v, at);
  return std::atan2(norm(cross(a, b)), a.x * b.x + a.y * b.y + a.z * b.z);
}

// The largest |float pipeline - double oracle| over the deformed nodes at `time`.
double residual(const Scene& scene, float time) {
  Pose pose;
  evaluate_pose(scene, 0, time, pose);
  double worst = 0;
  for (int node : deformed_instances(scene)) {
    std::vector<std::string> warnings;
    const InstanceMesh inst = make_instance_mesh(scene, node, BiasSource::attribute, warnings);
    Topology topo;
    EXPECT_TRUE(build_topology(topo, inst.indices, inst.rest.data(), inst.vertex_count(), 0));
    std::vector<std::vector<float>> per;
    deform_instance(scene, node, pose, per);
    std::vector<float> deformed, fast(inst.vertex_count());
    concatenate(per, deformed);
    WeightScratch scratch(topo, 1);
    compute_weights(fast, {}, topo, deformed.data(), 0, {}, scratch);

    // The oracle: deformed positions in double.
    const Node& n = scene.nodes[size_t(node)];
    const Mesh& mesh = scene.meshes[size_t(n.mesh)];
    std::vector<D3> rest, now;
    std::vector<M4> joints;
    double scale = 1;
    if (n.skin >= 0) {
      const Skin& skin = scene.skins[size_t(n.skin)];
      size_t root = skin.joints.size();
      for (size_t j = 0; j < skin.joints.size() && skin.skeleton >= 0; ++j)
        if (skin.joints[j] == skin.skeleton) root = j;
      for (size_t j = 0; j < skin.joints.size() && root == skin.joints.size(); ++j) {
        bool below = false;
        for (int p = scene.nodes[size_t(skin.joints[j])].parent; p >= 0 && !below; p = scene.nodes[size_t(p)].parent)
          below = std::find(skin.joints.begin(), skin.joints.end(), p) != skin.joints.end();
        if (!below) root = j;
      }
      for (size_t j = 0; j < skin.joints.size(); ++j) {
        M4 ibm;
        for (size_t k = 0; k < 16; ++k) ibm[k] = skin.inverse_bind[j][k];
        joints.push_back(mul(world(scene, pose, skin.joints[j]), ibm));
        if (j == root) scale = det_scale(world(scene, pose, skin.joints[j])) * det_scale(ibm);
      }
    }
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const Primitive& prim = mesh.primitives[p];
      for (uint32_t v = 0; v < prim.vertex_count; ++v) {
        D3 q{prim.positions[3 * v], prim.positions[3 * v + 1], prim.positions[3 * v + 2]};
        rest.push_back(q);
        for (size_t t = 0; t < prim.morph_positions.size(); ++t) {
          const double w = pose.morph[size_t(node)][t];
          q.x += w * prim.morph_positions[t][3 * v], q.y += w * prim.morph_positions[t][3 * v + 1], q.z += w * prim.morph_positions[t][3 * v + 2];
        }
        if (!joints.empty() && prim.influences) {
          D3 r{0, 0, 0};
          for (uint32_t k = 0; k < prim.influences; ++k) {
            const double w = prim.weights[v * prim.influences + k];
            if (w == 0) continue;
            const M4& m = joints[prim.joints[v * prim.influences + k]];
            r.x += w * (m[0] * q.x + m[4] * q.y + m[8] * q.z + m[12]);
            r.y += w * (m[1] * q.x + m[5] * q.y + m[9] * q.z + m[13]);
            r.z += w * (m[2] * q.x + m[6] * q.y + m[10] * q.z + m[14]);
          }
          q = {r.x / scale, r.y / scale, r.z / scale};
        }
        now.push_back(q);
      }
    }
    // Face weights and the angle-weighted average per point, in double.
    std::vector<double> sum(topo.point_count(), 0), den(topo.point_count(), 0);
    for (size_t f = 0; f < topo.face_count(); ++f) {
      if (topo.rest_areas()[f] == 0.0f) continue;  // degenerate or sliver: the rule itself is tested elsewhere
      const uint32_t* i = &inst.indices[3 * f];
      const double a0 = norm(cross(sub(rest[i[1]], rest[i[0]]), sub(rest[i[2]], rest[i[0]])));
      const double a1 = norm(cross(sub(now[i[1]], now[i[0]]), sub(now[i[2]], now[i[0]])));
      const double s = std::clamp((a0 - a1) / a0, -1.0, 1.0);
      for (int c = 0; c < 3; ++c) {
        const double theta = angle(rest[i[c]], rest[i[(c + 1) % 3]], rest[i[(c + 2) % 3]]);
        sum[topo.point_ids()[i[c]]] += theta * s, den[topo.point_ids()[i[c]]] += theta;
      }
    }
    for (size_t v = 0; v < inst.vertex_count(); ++v) {
      const uint32_t p = topo.point_ids()[v];
      const double oracle = den[p] > 0 ? sum[p] / den[p] : 0;
      worst = std::max(worst, std::fabs(double(fast[v]) - oracle));
    }
  }
  return worst;
}

TEST(Precision, BlendersCharacterAgreesWithTheDoubleOracle) {
  Scene scene;
  ASSERT_EQ(load_gltf(std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/character.glb", scene).message, "");
  double worst = 0;
  for (float t : {0.0f, 0.5f, 1.04f}) worst = std::max(worst, residual(scene, t));
  if (std::getenv("WRINKLES_TEST_VERBOSE")) std::printf("character: largest residual against double %g\n", worst);
  EXPECT_LT(worst, 2e-5);
}

TEST(Precision, CentimetreRigFarFromTheOriginAgreesWithTheDoubleOracle) {
  // A Mixamo-style rig: a strip of about 1 cm quads at heights 100..110 cm, vertex data and inverse bind
  // matrices in centimetres, under an armature scaled by 0.01 and walked 50 m along x. Joint 1 lifts
  // the top rows by 0.5 cm over the animation.
  test::GltfBuilder b;
  std::vector<float> pos;
  std::vector<uint16_t> idx;
  std::vector<uint8_t> joints;
  std::vector<float> weights;
  const int cols = 12, rows = 11;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      // Not whole numbers (those survive any float sum exactly): a slightly skewed, wavy grid.
      pos.insert(pos.end(), {30.123f + 0.9731f * float(c) + 0.0173f * float(r), 100.377f + 0.9917f * float(r) + 0.0137f * float(c),
                             5.31f + 0.05f * std::sin(float(c + 2 * r))});
      const float w = std::clamp((float(r) - 3.0f) / 4.0f, 0.0f, 1.0f);
      joints.insert(joints.end(), {0, 1, 0, 0});
      weights.insert(weights.end(), {1 - w, w, 0, 0});
    }
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      const uint16_t a = uint16_t(r * cols + c), bb = uint16_t(a + 1), d = uint16_t(a + cols), e = uint16_t(d + 1);
      idx.insert(idx.end(), {a, bb, d, d, bb, e});
    }
  const int p = b.vec3(pos), ix = b.indices(idx);
  const int jo = b.accessor(b.view(joints.data(), joints.size()), 5121, joints.size() / 4, "VEC4");
  const int we = b.floats(weights, "VEC4", 4);
  b.j["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", p}, {"JOINTS_0", jo}, {"WEIGHTS_0", we}}}, {"indices", ix}}}}}};
  // Joints: hips at 100 cm, tip at 105 cm (child); inverse binds in centimetres.
  const std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -100, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -105, 0, 1};
  const int ibm_a = b.floats(ibm, "MAT4", 16);
  b.node({{"name", "strip"}, {"mesh", 0}, {"skin", 0}});                              // 0
  b.node({{"name", "hips"}, {"translation", {0, 100, 0}}, {"children", {2}}});       // 1
  b.node({{"name", "tip"}, {"translation", {0, 5, 0}}});                             // 2
  b.node({{"name", "armature"}, {"scale", {0.01, 0.01, 0.01}}, {"children", {0, 1}}});  // 3
  b.scene({3});
  b.j["skins"] = {{{"joints", {1, 2}}, {"inverseBindMatrices", ibm_a}, {"skeleton", 1}}};
  const std::vector<float> times = {0, 1}, walk = {0, 100, 0, 5000, 100, 0}, lift = {0, 5, 0, 0, 5.5f, 0.3f};
  const int ti = b.floats(times, "SCALAR", 1), wa = b.floats(walk, "VEC3", 3), li = b.floats(lift, "VEC3", 3);
  b.j["animations"] = {{{"samplers", {{{"input", ti}, {"output", wa}}, {{"input", ti}, {"output", li}}}},
                        {"channels", {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}},
                                      {{"sampler", 1}, {"target", {{"node", 2}, {"path", "translation"}}}}}}}};
  test::TempFolder dir;
  Scene scene;
  ASSERT_EQ(load_gltf(b.write_glb(dir.path.string(), "cm"), scene).message, "");
  double worst = 0;
  for (float t : {0.0f, 0.5f, 1.0f}) worst = std::max(worst, residual(scene, t));
  if (std::getenv("WRINKLES_TEST_VERBOSE")) std::printf("centimetre rig 50 m away: largest residual against double %g\n", worst);
  EXPECT_LT(worst, 2e-5);
}

}  // namespace
}  // namespace wr::io
