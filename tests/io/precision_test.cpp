// How close the float pipeline (evaluate_pose -> skinning_pose -> deform_instance -> compute_weights)
// comes to the same weights computed in double from the same file: an independent oracle written
// here from the definition (world matrices, skin weights normalised in double, linear blend skinning,
// areas and rest corner angles all in double). It measures the float rounding that must stay small
// on real rigs: Blender's character (metre vertex data under a centimetre armature), a Mixamo-style
// rig built here (centimetre vertex data and inverse bind matrices under a 0.01 armature scale,
// walking 50 m away), and sub-millimetre triangles on small parts a metre from the root.
// Measured (WRINKLES_TEST_VERBOSE=1): character 5.7e-7, centimetre rig 1.1e-7, badge 3.8e-6, finger
// 8.1e-7. Skinning in float relative to the skeleton root instead (the previous formulation) gave
// 4.6e-6, 6.5e-6, 4.0e-4 and 9.9e-4.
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
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                       2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                       2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) m[size_t(4 * c + k)] = r[3 * c + k] * n.scale[c];
  for (int k = 0; k < 3; ++k) m[size_t(12 + k)] = n.translation[k];
  m[15] = 1;
  return m;
}

M4 world(const Scene& scene, const Pose& pose, int node) {
  const int parent = scene.nodes[size_t(node)].parent;
  return parent >= 0 ? mul(world(scene, pose, parent), local(pose.nodes[size_t(node)]))
                     : local(pose.nodes[size_t(node)]);
}

double det_scale(const M4& m) {
  return std::cbrt(std::fabs(m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
                             m[8] * (m[1] * m[6] - m[5] * m[2])));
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
        for (int p = scene.nodes[size_t(skin.joints[j])].parent; p >= 0 && !below;
             p = scene.nodes[size_t(p)].parent)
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
          q.x += w * prim.morph_positions[t][3 * v], q.y += w * prim.morph_positions[t][3 * v + 1],
              q.z += w * prim.morph_positions[t][3 * v + 2];
        }
        if (!joints.empty() && prim.influences) {
          // The weights normalised in double (the file's sum is 1 only within a float step; a
          // position 3 m from the origin times 6e-8 is a 0.2 um error on a 0.2 mm edge).
          double sum_w = 0;
          for (uint32_t k = 0; k < prim.influences; ++k) sum_w += prim.weights[v * prim.influences + k];
          D3 r{0, 0, 0};
          for (uint32_t k = 0; k < prim.influences; ++k) {
            const double w = prim.weights[v * prim.influences + k] / sum_w;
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
      if (topo.rest_areas()[f] == 0.0f)
        continue;  // degenerate or sliver: the rule itself is tested elsewhere
      const uint32_t* i = &inst.indices[3 * f];
      const double a0 = norm(cross(sub(rest[i[1]], rest[i[0]]), sub(rest[i[2]], rest[i[0]])));
      const double a1 = norm(cross(sub(now[i[1]], now[i[0]]), sub(now[i[2]], now[i[0]])));
      const double s = std::clamp((a0 - a1) / a0, -1.0, 1.0);
      for (int c = 0; c < 3; ++c) {
        const double theta = angle(rest[i[c]], rest[i[(c + 1) % 3]], rest[i[(c + 2) % 3]]);
        sum[topo.point_ids()[i[c]]] += theta * s;
        den[topo.point_ids()[i[c]]] += theta;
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
  if (std::getenv("WRINKLES_TEST_VERBOSE"))
    std::printf("character: largest residual against double %g\n", worst);
  EXPECT_LT(worst, 2e-5);
}

TEST(Precision, EveryRealFileAgreesWithTheDoubleOracle) {
  // Every file of the project from a real exporter or compressor (Blender 3.4, gltfpack, draco's
  // transcoder), every deformed node, at the start, middle and end of its first animation: within
  // the 2e-4 aim (the definition asks 1e-3). WRINKLES_TEST_VERBOSE=1 prints each file's figure.
  for (const char* name : {"blender/character.glb", "blender/character_no_morphs.glb", "blender/sleeve.glb",
                           "blender/sleeve_scaled.glb", "blender/sleeve_tangents.glb", "blender/squash.glb",
                           "compressed/character_draco.glb", "compressed/character_meshopt.glb",
                           "compressed/character_quantized.glb", "compressed/sleeve_draco.glb",
                           "compressed/sleeve_meshopt.glb", "compressed/sleeve_meshopt_cc.gltf",
                           "compressed/sleeve_meshopt_cf.glb", "compressed/sleeve_quantized.glb"}) {
    Scene scene;
    ASSERT_EQ(load_gltf(std::string(WRINKLES_SOURCE_DIR) + "/assets/" + name, scene).message, "");
    const float end = scene.animations.empty() ? 0.0f : scene.animations[0].duration;
    double worst = 0;
    for (float t : {0.0f, 0.5f * end, end}) worst = std::max(worst, residual(scene, t));
    if (std::getenv("WRINKLES_TEST_VERBOSE"))
      std::printf("%s: largest residual against double %g\n", name, worst);
    EXPECT_LT(worst, 2e-4) << name;
  }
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
      pos.insert(pos.end(), {30.123f + 0.9731f * float(c) + 0.0173f * float(r),
                             100.377f + 0.9917f * float(r) + 0.0137f * float(c),
                             5.31f + 0.05f * std::sin(float(c + 2 * r))});
      const float w = std::clamp((float(r) - 3.0f) / 4.0f, 0.0f, 1.0f);
      joints.insert(joints.end(), {0, 1, 0, 0});
      weights.insert(weights.end(), {1 - w, w, 0, 0});
    }
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      const uint16_t a = uint16_t(r * cols + c), bb = uint16_t(a + 1), d = uint16_t(a + cols),
                     e = uint16_t(d + 1);
      idx.insert(idx.end(), {a, bb, d, d, bb, e});
    }
  const int p = b.vec3(pos), ix = b.indices(idx);
  const int jo = b.accessor(b.view(joints.data(), joints.size()), 5121, joints.size() / 4, "VEC4");
  const int we = b.floats(weights, "VEC4", 4);
  b.j["meshes"] = {
      {{"primitives",
        {{{"attributes", {{"POSITION", p}, {"JOINTS_0", jo}, {"WEIGHTS_0", we}}}, {"indices", ix}}}}}};
  // Joints: hips at 100 cm, tip at 105 cm (child); inverse binds in centimetres.
  const std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -100, 0, 1,
                                  1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -105, 0, 1};
  const int ibm_a = b.floats(ibm, "MAT4", 16);
  b.node({{"name", "strip"}, {"mesh", 0}, {"skin", 0}});                                // 0
  b.node({{"name", "hips"}, {"translation", {0, 100, 0}}, {"children", {2}}});          // 1
  b.node({{"name", "tip"}, {"translation", {0, 5, 0}}});                                // 2
  b.node({{"name", "armature"}, {"scale", {0.01, 0.01, 0.01}}, {"children", {0, 1}}});  // 3
  b.scene({3});
  b.j["skins"] = {{{"joints", {1, 2}}, {"inverseBindMatrices", ibm_a}, {"skeleton", 1}}};
  const std::vector<float> times = {0, 1}, walk = {0, 100, 0, 5000, 100, 0}, lift = {0, 5, 0, 0, 5.5f, 0.3f};
  const int ti = b.floats(times, "SCALAR", 1), wa = b.floats(walk, "VEC3", 3), li = b.floats(lift, "VEC3", 3);
  b.j["animations"] = {{{"samplers", {{{"input", ti}, {"output", wa}}, {{"input", ti}, {"output", li}}}},
                        {"channels",
                         {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}},
                          {{"sampler", 1}, {"target", {{"node", 2}, {"path", "translation"}}}}}}}};
  test::TempFolder dir;
  Scene scene;
  ASSERT_EQ(load_gltf(b.write_glb(dir.path.string(), "cm"), scene).message, "");
  double worst = 0;
  for (float t : {0.0f, 0.5f, 1.0f}) worst = std::max(worst, residual(scene, t));
  if (std::getenv("WRINKLES_TEST_VERBOSE"))
    std::printf("centimetre rig 50 m away: largest residual against double %g\n", worst);
  EXPECT_LT(worst, 2e-5);
}

// A small, finely detailed part far from the skeleton's root, in metres: a grid of `n` x `n` quads
// of `cell` metres (a slightly skewed, wavy grid: whole numbers survive any float sum exactly) centred
// `reach` metres from the root, skinned to a "wrist" joint there and a "hand" joint beside it with
// weights that ramp across the grid. Over the animation the root walks 3 m, the wrist turns by
// 40 degrees and the hand by 25 degrees more, so the strain is real and every vertex moves far.
std::string small_part_file(const test::TempFolder& dir, const char* name, int n, float cell, float reach) {
  test::GltfBuilder b;
  std::vector<float> pos;
  std::vector<uint16_t> idx;
  std::vector<uint8_t> joints;
  std::vector<float> weights;
  const float x0 = 0.7071f * reach, y0 = 1.0f + 0.5f * reach, z0 = 0.5f * reach;
  for (int r = 0; r <= n; ++r)
    for (int c = 0; c <= n; ++c) {
      pos.insert(pos.end(), {x0 + cell * (1.0173f * float(c) + 0.0213f * float(r)),
                             y0 + cell * (0.9871f * float(r) + 0.0117f * float(c)),
                             z0 + 0.05f * cell * std::sin(float(c + 2 * r))});
      const float w = std::clamp(float(c) / float(n), 0.0f, 1.0f);
      joints.insert(joints.end(), {1, 2, 0, 0});
      weights.insert(weights.end(), {1 - w, w, 0, 0});
    }
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const uint16_t a = uint16_t(r * (n + 1) + c), bb = uint16_t(a + 1), d = uint16_t(a + n + 1),
                     e = uint16_t(d + 1);
      idx.insert(idx.end(), {a, bb, d, d, bb, e});
    }
  const int p = b.vec3(pos), ix = b.indices(idx);
  const int jo = b.accessor(b.view(joints.data(), joints.size()), 5121, joints.size() / 4, "VEC4");
  const int we = b.floats(weights, "VEC4", 4);
  b.j["meshes"] = {
      {{"primitives",
        {{{"attributes", {{"POSITION", p}, {"JOINTS_0", jo}, {"WEIGHTS_0", we}}}, {"indices", ix}}}}}};
  // Joints: root at 1 m height, wrist at the part, hand half the part's size beside it (children).
  const float hx = x0 + 0.5f * cell * float(n);
  const std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,   -1,  0,   1,   // root
                                  1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -x0, -y0, -z0, 1,   // wrist
                                  1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -hx, -y0, -z0, 1};  // hand
  const int ibm_a = b.floats(ibm, "MAT4", 16);
  b.node({{"name", "part"}, {"mesh", 0}, {"skin", 0}});                               // 0
  b.node({{"name", "root"}, {"translation", {0, 1, 0}}, {"children", {2}}});          // 1
  b.node({{"name", "wrist"}, {"translation", {x0, y0 - 1, z0}}, {"children", {3}}});  // 2
  b.node({{"name", "hand"}, {"translation", {hx - x0, 0, 0}}});                       // 3
  b.scene({0, 1});
  b.j["skins"] = {{{"joints", {1, 2, 3}}, {"inverseBindMatrices", ibm_a}, {"skeleton", 1}}};
  const std::vector<float> times = {0, 1}, walk = {0, 1, 0, 3, 1, 0.4f};
  const std::vector<float> turn = {0, 0, 0, 1, 0.3420201f, 0, 0, 0.9396926f};  // 40 degrees about x
  const std::vector<float> bend = {0, 0, 0, 1, 0, 0, 0.2164396f, 0.9762960f};  // 25 degrees about z
  const int ti = b.floats(times, "SCALAR", 1), wa = b.floats(walk, "VEC3", 3), tu = b.floats(turn, "VEC4", 4),
            be = b.floats(bend, "VEC4", 4);
  b.j["animations"] = {
      {{"samplers",
        {{{"input", ti}, {"output", wa}}, {{"input", ti}, {"output", tu}}, {{"input", ti}, {"output", be}}}},
       {"channels",
        {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}},
         {{"sampler", 1}, {"target", {{"node", 2}, {"path", "rotation"}}}},
         {{"sampler", 2}, {"target", {{"node", 3}, {"path", "rotation"}}}}}}}};
  return b.write_glb(dir.path.string(), name);
}

double small_part_residual(const char* name, int n, float cell, float reach) {
  test::TempFolder dir;
  Scene scene;
  EXPECT_EQ(load_gltf(small_part_file(dir, name, n, cell, reach), scene).message, "");
  double worst = 0;
  for (float t : {0.25f, 0.5f, 1.0f}) worst = std::max(worst, residual(scene, t));
  if (std::getenv("WRINKLES_TEST_VERBOSE"))
    std::printf("%s: largest residual against double %g\n", name, worst);
  return worst;
}

TEST(Precision, SubMillimetreTrianglesOnAPartFarFromTheRootAgreeWithTheDoubleOracle) {
  // A 5 cm badge of 0.5 mm quads 1 m from the root, and finger-scale detail (0.2 mm quads, a 4 mm
  // patch) 0.8 m from it: the aim is 2e-4 of a double-precision evaluation.
  EXPECT_LT(small_part_residual("badge", 100, 0.0005f, 1.0f), 2e-4);
  EXPECT_LT(small_part_residual("finger", 20, 0.0002f, 0.8f), 2e-4);
}

}  // namespace
}  // namespace wr::io
