#include "wrinkles/io/gltf.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "../temp_folder.h"
#include "gltf_builder.h"
#include "wrinkles/io/instance.h"

namespace wr::io {
namespace {

using test::GltfBuilder;
using test::TempFolder;

// Weights of the first deformed instance at a time, in concatenated vertex order.
std::vector<float> weights_at(const Scene& scene, int animation, float t, Smoothing mode = Smoothing::angle) {
  const std::vector<int> nodes = deformed_instances(scene);
  EXPECT_FALSE(nodes.empty());
  std::vector<std::string> warnings;
  const InstanceMesh inst = make_instance_mesh(scene, nodes.at(0), BiasSource::attribute, warnings);
  Topology topo;
  EXPECT_TRUE(
      build_topology(topo, inst.indices, inst.rest.data(), inst.vertex_count(), 0, {.smoothing = mode}));
  Pose pose;
  evaluate_pose(scene, animation, t, pose);
  std::vector<std::vector<float>> per_primitive;
  deform_instance(scene, nodes[0], pose, per_primitive);
  std::vector<float> deformed, w(inst.vertex_count());
  concatenate(per_primitive, deformed);
  WeightScratch scratch(topo, 1);
  compute_weights(w, {}, topo, deformed.data(), 0, {.bias = inst.bias.empty() ? nullptr : inst.bias.data()},
                  scratch);
  return w;
}

TEST(Gltf, SkinnedStripStretchesAsWorkedOutOnPaper) {
  TempFolder dir;
  for (bool glb : {false, true}) {
    GltfBuilder b = test::skinned_strip();
    const std::string path =
        glb ? b.write_glb(dir.path.string(), "strip") : b.write_gltf(dir.path.string(), "strip");
    Scene scene;
    ASSERT_EQ(load_gltf(path, scene).message, "");
    ASSERT_EQ(scene.meshes.size(), 1u);
    EXPECT_EQ(scene.meshes[0].primitives[0].vertex_count, 6u);
    EXPECT_EQ(scene.skins[0].joints.size(), 2u);
    EXPECT_EQ(scene.animations[0].name, "lift");
    EXPECT_FLOAT_EQ(scene.animations[0].duration, 1.0f);
    // At t = 0.5 the top quad is 1.5 tall: its faces give -0.5, the bottom quad's 0. Row 1 averages
    // corners of 45, 45 (bottom) and 90 degrees (top): -0.5 * 90 / 180 = -0.25.
    const std::vector<float> w = weights_at(scene, 0, 0.5f);
    const float expected[6] = {0, 0, -0.25f, -0.25f, -0.5f, -0.5f};
    for (int v = 0; v < 6; ++v)
      EXPECT_NEAR(w[size_t(v)], expected[v], 1e-6) << "vertex " << v << (glb ? " (glb)" : "");
    for (float x : weights_at(scene, 0, 0.0f)) EXPECT_NEAR(x, 0.0f, 1e-7);
    for (float x : weights_at(scene, -1, 0.0f)) EXPECT_NEAR(x, 0.0f, 1e-7);  // no animation: the file's pose
  }
}

TEST(Gltf, MovingRotatingOrScalingTheWholeCharacterChangesNoWeight) {
  TempFolder dir;
  Scene plain, moved;
  ASSERT_EQ(load_gltf(test::skinned_strip(false).write_gltf(dir.path.string(), "plain"), plain).message, "");
  ASSERT_EQ(load_gltf(test::skinned_strip(true).write_gltf(dir.path.string(), "moved"), moved).message, "");
  for (float t : {0.0f, 0.25f, 0.5f, 1.0f}) {
    const std::vector<float> a = weights_at(plain, 0, t), b = weights_at(moved, 0, t);
    for (size_t v = 0; v < a.size(); ++v) EXPECT_NEAR(a[v], b[v], 2e-6) << "t " << t << " vertex " << v;
  }
  // The armature really moves the skinned vertices (so the test could fail): at t = 1 it scales by 3.
  Pose pose;
  evaluate_pose(moved, 0, 1.0f, pose);
  EXPECT_NEAR(pose.world[3][0] * pose.world[3][0] + pose.world[3][1] * pose.world[3][1] +
                  pose.world[3][2] * pose.world[3][2],
              9.0, 1e-4);
}

TEST(Gltf, ACharacterFarFromTheOriginKeepsItsPrecision) {
  // The strip under an armature placed at (30000, 0, -20000) and turned 0.6 rad about (1, 1, 0). In
  // float, coordinates near 30000 round to 2^-9 = 0.002, so skinning in world space moves the unit
  // triangles' corners by up to 0.002 and their areas by about 0.2 %: the rest pose would show
  // weights of order 1e-3. Skinned relative to the root (joint matrices composed in double), the
  // rest pose gives 0 within 1e-6 and the lifted pose the weights of the strip at the origin.
  TempFolder dir;
  GltfBuilder far = test::skinned_strip(false);
  const float s = std::sin(0.3f) / std::sqrt(2.0f), c = std::cos(0.3f);
  const int arm = far.node({{"name", "armature"},
                            {"children", {1}},
                            {"translation", {30000, 0, -20000}},
                            {"rotation", {s, s, 0, c}}});
  far.scene({0, arm});
  Scene plain, moved;
  ASSERT_EQ(load_gltf(test::skinned_strip(false).write_gltf(dir.path.string(), "plain"), plain).message, "");
  ASSERT_EQ(load_gltf(far.write_gltf(dir.path.string(), "far"), moved).message, "");
  ASSERT_EQ(moved.nodes[1].parent, arm);
  for (float x : weights_at(moved, 0, 0.0f)) EXPECT_NEAR(x, 0.0f, 1e-6);
  for (float t : {0.25f, 0.5f, 1.0f}) {
    const std::vector<float> a = weights_at(plain, 0, t), b = weights_at(moved, 0, t);
    for (size_t v = 0; v < a.size(); ++v) EXPECT_NEAR(a[v], b[v], 1e-6) << "t " << t << " vertex " << v;
  }
  // Displayed where it stands: `display` puts the deformed positions (small numbers near the strip's
  // anchor) back at their world positions, 30 km away: within float steps of 30000 (2^-9).
  for (float t : {0.0f, 1.0f}) {
    Pose far_pose, plain_pose;
    evaluate_pose(moved, 0, t, far_pose);
    evaluate_pose(plain, 0, t, plain_pose);
    const SkinningPose skinning = skinning_pose(moved, 0, far_pose);
    const Mat4 arm_world = far_pose.world[size_t(arm)];
    std::vector<std::vector<float>> near, there;
    deform_instance(moved, 0, far_pose, near);
    deform_instance(plain, 0, plain_pose, there);
    const SkinningPose plain_skinning = skinning_pose(plain, 0, plain_pose);
    for (size_t v = 0; v < near[0].size() / 3; ++v) {
      const float* p = &near[0][3 * v];
      float at_origin[3];  // the plain strip's deformed vertex in its world (no armature)
      for (size_t k = 0; k < 3; ++k) at_origin[k] = there[0][3 * v + k] + plain_skinning.display[12 + k];
      for (size_t k = 0; k < 3; ++k) {
        EXPECT_LT(std::fabs(p[k]), 10.0f) << "deformed positions stay small";
        const float shown = skinning.display[k] * p[0] + skinning.display[4 + k] * p[1] +
                            skinning.display[8 + k] * p[2] + skinning.display[12 + k];
        const float expected = arm_world[k] * at_origin[0] + arm_world[4 + k] * at_origin[1] +
                               arm_world[8 + k] * at_origin[2] + arm_world[12 + k];
        EXPECT_NEAR(shown, expected, 0.01f) << "t " << t << " vertex " << v << " axis " << k;
      }
    }
  }
}

TEST(Gltf, MorphTargetWeightsAnimateTheArea) {
  TempFolder dir;
  Scene scene;
  ASSERT_EQ(load_gltf(test::morph_quad().write_gltf(dir.path.string(), "quad"), scene).message, "");
  EXPECT_EQ(scene.meshes[0].default_weights.size(), 1u);
  // t = 0.5: weight 0.5, face 0 has s = 0.25, face 1 s = 0. Vertex 0 (face 0 only) 0.25; vertex 3
  // (face 1 only) 0; vertices 1 and 2 have 45-degree corners in both faces: 0.125.
  const std::vector<float> w = weights_at(scene, 0, 0.5f);
  EXPECT_NEAR(w[0], 0.25f, 1e-6);
  EXPECT_NEAR(w[1], 0.125f, 1e-6);
  EXPECT_NEAR(w[2], 0.125f, 1e-6);
  EXPECT_NEAR(w[3], 0.0f, 1e-6);
  EXPECT_NEAR(weights_at(scene, 0, 1.0f)[0], 0.5f, 1e-6);
  EXPECT_NEAR(weights_at(scene, 0, 7.0f)[0], 0.5f, 1e-6);  // past the end: the last key
}

TEST(Gltf, StripsFansSparseAndNormalizedAccessors) {
  TempFolder dir;
  GltfBuilder b;
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 0, 0};
  const int p = b.vec3(pos);
  // A sparse accessor over the same positions: vertex 4 becomes (5, 5, 5).
  const std::vector<uint16_t> sparse_index = {4};
  const std::vector<float> sparse_value = {5, 5, 5};
  const int si = b.view(sparse_index.data(), 2), sv = b.view(sparse_value.data(), 12);
  nlohmann::json sparse_accessor = b.j["accessors"][size_t(p)];
  sparse_accessor["sparse"]["count"] = 1;
  sparse_accessor["sparse"]["indices"]["bufferView"] = si;
  sparse_accessor["sparse"]["indices"]["componentType"] = 5123;
  sparse_accessor["sparse"]["values"]["bufferView"] = sv;
  b.j["accessors"].push_back(sparse_accessor);
  const int sparse = int(b.j["accessors"].size() - 1);
  // Normalized unsigned-byte colours: 255 -> 1, 51 -> 0.2.
  const std::vector<uint8_t> rgba = {255, 51, 0, 255, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  const int colour = b.accessor(b.view(rgba.data(), rgba.size()), 5121, 5, "VEC4", true);
  auto prim = [](nlohmann::json attributes, int mode) {
    nlohmann::json pr;
    pr["attributes"] = attributes;
    pr["mode"] = mode;
    return pr;
  };
  nlohmann::json mesh;
  mesh["primitives"] =
      nlohmann::json::array({prim({{"POSITION", p}, {"COLOR_0", colour}}, 5),  // strip: 0 1 2, 2 1 3, 2 3 4
                             prim({{"POSITION", p}}, 6),                       // fan: 0 1 2, 0 2 3, 0 3 4
                             prim({{"POSITION", sparse}}, 4),                  // list, 5 vertices: 1 face
                             prim({{"POSITION", p}}, 1)});                     // lines: skipped
  b.j["meshes"] = nlohmann::json::array({mesh});
  b.node({{"mesh", 0}});
  b.scene({0});
  Scene scene;
  ASSERT_EQ(load_gltf(b.write_gltf(dir.path.string(), "modes"), scene).message, "");
  const Mesh& m = scene.meshes[0];
  EXPECT_EQ(m.primitives[0].indices, (std::vector<uint32_t>{0, 1, 2, 2, 1, 3, 2, 3, 4}));
  EXPECT_EQ(m.primitives[1].indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4}));
  EXPECT_EQ(m.primitives[2].indices, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(m.primitives[2].positions[12], 5.0f);
  EXPECT_EQ(m.primitives[2].positions[0], 0.0f);
  EXPECT_FLOAT_EQ(m.primitives[0].color0[0], 1.0f);
  EXPECT_FLOAT_EQ(m.primitives[0].color0[1], 0.2f);
  EXPECT_TRUE(m.primitives[3].indices.empty());
  EXPECT_EQ(m.skipped_primitives, 1u);
  bool skipped_warning = false, trailing_warning = false;
  for (const std::string& w : scene.warnings) {
    skipped_warning |= w.find("primitives[3]: mode 1 (points or lines) skipped") != std::string::npos;
    trailing_warning |= w.find("primitives[2]: 2 trailing indices ignored") != std::string::npos;
  }
  EXPECT_TRUE(skipped_warning);
  EXPECT_TRUE(trailing_warning);
}

TEST(Gltf, SkinWeightsThatDoNotSumToOneAreRenormalisedWithAWarning) {
  TempFolder dir;
  GltfBuilder b = test::skinned_strip();
  // WEIGHTS_0 as normalized unsigned bytes: (140, 140, 0, 0) sums to 280 / 255, more than 1e-2 off.
  const std::vector<uint8_t> w(24, 0);
  std::vector<uint8_t> bytes = w;
  for (size_t v = 0; v < 6; ++v) bytes[4 * v] = 140, bytes[4 * v + 1] = 140;
  const int a = b.accessor(b.view(bytes.data(), bytes.size()), 5121, 6, "VEC4", true);
  b.j["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = a;
  Scene scene;
  ASSERT_EQ(load_gltf(b.write_gltf(dir.path.string(), "weights"), scene).message, "");
  const Primitive& p = scene.meshes[0].primitives[0];
  EXPECT_FLOAT_EQ(p.weights[0], 0.5f);
  EXPECT_FLOAT_EQ(p.weights[1], 0.5f);
  bool warned = false;
  for (const std::string& s : scene.warnings) warned |= s.find("renormalised") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(Gltf, SkinWeightsAreNormalisedEvenWhenCloseToOne) {
  // WEIGHTS_0 as floats (0.6, 0.3998, 0, 0): the sum 0.9998 is within 1e-2 of 1, so no warning, but
  // the weights are divided by it all the same: 0.6 / 0.9998 and 0.3998 / 0.9998 (on paper).
  TempFolder dir;
  GltfBuilder b = test::skinned_strip();
  std::vector<float> w(24, 0.0f);
  for (size_t v = 0; v < 6; ++v) w[4 * v] = 0.6f, w[4 * v + 1] = 0.3998f;
  const int a = b.accessor(b.view(w.data(), w.size() * sizeof(float)), 5126, 6, "VEC4");
  b.j["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = a;
  Scene scene;
  ASSERT_EQ(load_gltf(b.write_gltf(dir.path.string(), "close"), scene).message, "");
  const Primitive& p = scene.meshes[0].primitives[0];
  const double sum = double(0.6f) + double(0.3998f);
  EXPECT_EQ(p.weights[0], float(double(0.6f) / sum));
  EXPECT_EQ(p.weights[1], float(double(0.3998f) / sum));
  EXPECT_NEAR(double(p.weights[0]) + p.weights[1], 1.0, 1e-7);
  for (const std::string& s : scene.warnings) EXPECT_EQ(s.find("renormalised"), std::string::npos) << s;
}

TEST(Gltf, RotationsInterpolateOnTheShortArcAndCubicSplinesUseTangents) {
  TempFolder dir;
  GltfBuilder b;
  b.node({{"name", "spinner"}});
  b.node({{"name", "slider"}});
  b.scene({0, 1});
  const std::vector<float> times = {0, 1};
  // 0 and 90 degrees about Z, the second written as its negative quaternion (the same rotation).
  const float h = std::sqrt(0.5f);
  const std::vector<float> rot = {0, 0, 0, 1, 0, 0, -h, -h};
  // CUBICSPLINE translation keys (in-tangent, value, out-tangent): x from 0 to 1, out-tangent 2 at
  // key 0, in-tangent 0 at key 1. At u = 0.5: h00 0 + h10 * 1 * 2 + h01 * 1 + h11 * 0
  // = 0.125 * 2 + 0.5 = 0.75.
  const std::vector<float> cubic = {0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0};
  const int ti = b.floats(times, "SCALAR", 1), ro = b.floats(rot, "VEC4", 4), cu = b.floats(cubic, "VEC3", 3);
  nlohmann::json anim = test::animation("turns", ti, ro, 0, "rotation");
  test::add_channel(anim, ti, cu, 1, "translation", "CUBICSPLINE");
  b.j["animations"].push_back(anim);
  Scene scene;
  ASSERT_EQ(load_gltf(b.write_gltf(dir.path.string(), "anim"), scene).message, "");
  Pose pose;
  evaluate_pose(scene, 0, 0.5f, pose);
  // The short arc gives 45 degrees (the long one would give 135): the X axis maps to (cos 45, sin 45).
  EXPECT_NEAR(pose.world[0][0], std::cos(float(M_PI) / 4), 1e-5);
  EXPECT_NEAR(std::fabs(pose.world[0][1]), std::sin(float(M_PI) / 4), 1e-5);
  EXPECT_NEAR(pose.world[1][12], 0.75f, 1e-6);
}

// JOINTS_1 / WEIGHTS_1: row 2 of the strip split half and half between joint 0 (set 0) and joint 1
// (set 1), so it rises by t / 2: the top quad is 1 + t / 2 tall, its faces give -t / 2.
TEST(Gltf, SecondInfluenceSetCounts) {
  TempFolder dir;
  GltfBuilder b = test::skinned_strip();
  std::vector<uint8_t> j0(24, 0), j1(24, 0);
  std::vector<float> w0(24, 0), w1(24, 0);
  for (size_t v = 0; v < 6; ++v) {
    w0[4 * v] = v < 4 ? 1.0f : 0.5f;
    j1[4 * v] = 1;
    w1[4 * v] = v < 4 ? 0.0f : 0.5f;
  }
  auto& attributes = b.j["meshes"][0]["primitives"][0]["attributes"];
  attributes["JOINTS_0"] = b.accessor(b.view(j0.data(), 24), 5121, 6, "VEC4");
  attributes["WEIGHTS_0"] = b.floats(w0, "VEC4", 4);
  attributes["JOINTS_1"] = b.accessor(b.view(j1.data(), 24), 5121, 6, "VEC4");
  attributes["WEIGHTS_1"] = b.floats(w1, "VEC4", 4);
  Scene scene;
  ASSERT_EQ(load_gltf(b.write_gltf(dir.path.string(), "eight"), scene).message, "");
  EXPECT_EQ(scene.meshes[0].primitives[0].influences, 8u);
  const std::vector<float> w = weights_at(scene, 0, 1.0f);
  EXPECT_NEAR(w[4], -0.5f, 1e-6);
  EXPECT_NEAR(w[5], -0.5f, 1e-6);
}

// A material's normal texture through texture -> image, with the image as an external file, a data
// URI or a buffer view: each keeps its encoded bytes.
TEST(Gltf, NormalTextureImagesAreKeptAsBytes) {
  TempFolder dir;
  const std::string png = "\x89PNG\r\n\x1a\n-not-really-decoded-here";
  std::ofstream(dir / "n.png", std::ios::binary) << png;
  for (int form = 0; form < 3; ++form) {
    GltfBuilder b = test::morph_quad();
    nlohmann::json image;
    if (form == 0) image["uri"] = "n.png";
    if (form == 1) image["uri"] = "data:image/png;base64,iVBORw0KGgo=";  // the 8-byte PNG signature
    if (form == 2) image["bufferView"] = b.view(png.data(), png.size()), image["mimeType"] = "image/png";
    b.j["images"] = nlohmann::json::array({image});
    b.j["textures"] = nlohmann::json::array({nlohmann::json{{"source", 0}}});
    b.j["materials"] = nlohmann::json::array({nlohmann::json{{"normalTexture", {{"index", 0}}}}});
    b.j["meshes"][0]["primitives"][0]["material"] = 0;
    Scene scene;
    ASSERT_EQ(
        load_gltf(form == 2 ? b.write_glb(dir.path.string(), "tex") : b.write_gltf(dir.path.string(), "tex"),
                  scene)
            .message,
        "")
        << form;
    ASSERT_EQ(scene.materials.size(), 1u);
    EXPECT_EQ(scene.materials[0].normal_image, 0);
    ASSERT_EQ(scene.images.size(), 1u);
    const std::vector<uint8_t>& bytes = scene.images[0].bytes;
    ASSERT_GE(bytes.size(), 8u) << form;
    EXPECT_EQ(bytes[0], 0x89) << form;
    EXPECT_EQ(bytes[1], 'P') << form;
    EXPECT_EQ(scene.images[0].embedded, form != 0);
  }
}

std::string load_error(const std::string& path) {
  Scene scene;
  return load_gltf(path, scene).message;
}

TEST(Gltf, BrokenFilesGiveOneLineNamingTheFile) {
  TempFolder dir;
  auto expect_error = [&](const std::string& path, const std::string& needle) {
    const std::string e = load_error(path);
    EXPECT_EQ(e.rfind(path + ": ", 0), 0u) << e;
    EXPECT_NE(e.find(needle), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  };
  expect_error(dir / "missing.gltf", "cannot open");
  std::ofstream(dir / "empty.gltf").close();
  expect_error(dir / "empty.gltf", "empty file");
  std::ofstream(dir / "garbage.gltf") << "{ this is not json";
  expect_error(dir / "garbage.gltf", "");
  {
    GltfBuilder b = test::skinned_strip();
    b.j["nodes"][2]["children"] = {1};  // tip -> root -> tip
    expect_error(b.write_gltf(dir.path.string(), "cycle"), "cycle");
  }
  {
    GltfBuilder b = test::skinned_strip();
    std::vector<uint8_t> joints(24, 0);
    joints[16] = 7;  // joint 7 of a 2-joint skin
    b.j["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] =
        b.accessor(b.view(joints.data(), 24), 5121, 6, "VEC4");
    expect_error(b.write_gltf(dir.path.string(), "joint"), "joint 7 out of range");
  }
  {
    GltfBuilder b = test::morph_quad();
    const std::vector<float> bad = {0, 0, 0, 2, 0, 0, NAN, 2, 0, 2, 2, 0};
    b.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = b.floats(bad, "VEC3", 3);
    expect_error(b.write_gltf(dir.path.string(), "nan"), "NaN or Inf");
  }
  {
    GltfBuilder b = test::morph_quad();
    b.j["accessors"][0]["count"] = 400;  // past the end of its bufferView
    expect_error(b.write_gltf(dir.path.string(), "overrun"), "do not fit");
  }
  {
    GltfBuilder b = test::morph_quad();
    b.j["meshes"][0]["primitives"][0]["indices"] = b.indices({0, 1, 9});
    expect_error(b.write_gltf(dir.path.string(), "index"), "index 9 out of range");
  }
  // A truncated .glb.
  GltfBuilder b = test::skinned_strip();
  const std::string glb = b.write_glb(dir.path.string(), "whole");
  std::ifstream in(glb, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir / "cut.glb", std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() - 40));
  expect_error(dir / "cut.glb", "");
}

// Every file of Debian's assimp-testmodels glTF2 folder either loads or gives one line naming the
// file (and, where it loads and holds a deformed mesh, the weights come out finite).
TEST(Gltf, AssimpTestModelsLoadOrFailCleanly) {
  const std::filesystem::path root = "/usr/share/assimp/models/glTF2";
  if (!std::filesystem::exists(root))
    GTEST_SKIP() << "assimp-testmodels is not installed (scripts/install-deps.sh installs it)";
  size_t files = 0, loaded = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    ++files;
    Scene scene;
    const std::string path = entry.path().string(), error = load_gltf(path, scene).message;
    if (!error.empty()) {
      EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
      EXPECT_EQ(error.find('\n'), std::string::npos) << error;
      continue;
    }
    ++loaded;
    for (int node : deformed_instances(scene)) {
      std::vector<std::string> warnings;
      const InstanceMesh inst = make_instance_mesh(scene, node, BiasSource::attribute, warnings);
      Topology topo;
      ASSERT_TRUE(build_topology(topo, inst.indices, inst.rest.data(), inst.vertex_count(), 0)) << path;
      Pose pose;
      evaluate_pose(scene, scene.animations.empty() ? -1 : 0, 0.3f, pose);
      std::vector<std::vector<float>> per;
      deform_instance(scene, node, pose, per);
      std::vector<float> d, w(inst.vertex_count());
      concatenate(per, d);
      WeightScratch scratch(topo, 1);
      compute_weights(w, {}, topo, d.data(), 0, {}, scratch);
      for (float x : w) ASSERT_TRUE(std::isfinite(x)) << path;
    }
  }
  EXPECT_GT(files, 20u);
  EXPECT_GT(loaded, 10u);
  // The known-bad ones are refused.
  for (const char* bad :
       {"IndexOutOfRange/IndexOutOfRange.gltf", "BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb",
        "RecursiveNodes/RecursiveNodes.gltf", "MissingBin/BoxTextured.gltf"})
    EXPECT_NE(load_error((root / bad).string()), "") << bad;
}

// ---- files written by Blender's own glTF exporter (assets/blender/make_assets.py) ----------------

std::string blender_asset(const char* name) {
  return std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/" + name;
}

TEST(GltfBlender, SleeveBendsAtTheElbowAndWeldsItsSplitVertices) {
  Scene scene;
  ASSERT_EQ(load_gltf(blender_asset("sleeve.glb"), scene).message, "");
  ASSERT_EQ(deformed_instances(scene).size(), 1u);
  ASSERT_EQ(scene.animations.size(), 1u);
  EXPECT_EQ(scene.animations[0].name, "bend");
  const float end = scene.animations[0].duration;
  std::vector<std::string> warnings;
  const InstanceMesh inst =
      make_instance_mesh(scene, deformed_instances(scene)[0], BiasSource::attribute, warnings);
  Topology topo;
  ASSERT_TRUE(build_topology(topo, inst.indices, inst.rest.data(), inst.vertex_count(), 0));
  // Blender wrote 17 rings of 16 points, split into 672 vertices by flat normals and the UV seam.
  EXPECT_EQ(topo.point_count(), 17u * 16u);
  EXPECT_EQ(topo.vertex_count(), 672u);
  for (float w : weights_at(scene, 0, 0.0f)) EXPECT_NEAR(w, 0.0f, 1e-5);  // the first key is the rest pose
  const std::vector<float> bent = weights_at(scene, 0, end);
  float lo = 1, hi = -1;
  for (size_t v = 0; v < bent.size(); ++v) {
    lo = std::min(lo, bent[v]);
    hi = std::max(hi, bent[v]);
    // glTF is Y-up: the tube runs along +Y from 0 to 2, the elbow at 1. Far from it nothing bends.
    const float y = inst.rest[3 * v + 1];
    if (y < 0.5f || y > 1.6f) {
      EXPECT_NEAR(bent[v], 0.0f, 1e-4) << "vertex " << v << " at y " << y;
    }
  }
  EXPECT_GT(hi, 0.3f);   // the inner elbow compresses
  EXPECT_LT(lo, -0.1f);  // the outer elbow stretches
  // Every vertex of a point gets the point's weight: split vertices do not show.
  for (size_t v = 0; v < bent.size(); ++v)
    for (size_t u = v + 1; u < bent.size(); ++u)
      if (topo.point_ids()[u] == topo.point_ids()[v]) {
        ASSERT_EQ(bent[u], bent[v]);
      }
}

TEST(GltfBlender, AScaledArmatureGivesTheSameWeights) {
  // The exporter bakes the armature's 0.5 scale into the vertices and inverse bind matrices; the
  // weights must not see it.
  Scene plain, scaled;
  ASSERT_EQ(load_gltf(blender_asset("sleeve.glb"), plain).message, "");
  ASSERT_EQ(load_gltf(blender_asset("sleeve_scaled.glb"), scaled).message, "");
  for (float t : {0.3f, 0.7f, plain.animations[0].duration}) {
    const std::vector<float> a = weights_at(plain, 0, t), b = weights_at(scaled, 0, t);
    ASSERT_EQ(a.size(), b.size());
    for (size_t v = 0; v < a.size(); ++v) EXPECT_NEAR(a[v], b[v], 1e-5) << "t " << t << " vertex " << v;
  }
}

TEST(GltfBlender, SquashedShapeKeyHalvesEveryArea) {
  // The shape key halves x: every triangle's area halves, s = (A - A/2) / A = 0.5 everywhere.
  Scene scene;
  ASSERT_EQ(load_gltf(blender_asset("squash.glb"), scene).message, "");
  ASSERT_EQ(scene.meshes[0].default_weights.size(), 1u);
  for (float w : weights_at(scene, 0, scene.animations[0].duration)) EXPECT_NEAR(w, 0.5f, 1e-5);
  for (float w : weights_at(scene, 0, 0.0f)) EXPECT_NEAR(w, 0.0f, 1e-6);
}

// Inputs the fuzzer once crashed on (fuzz/regressions/gltf): they must load or fail cleanly.
TEST(Gltf, FuzzRegressionsLoadOrFailCleanly) {
  size_t files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(WRINKLES_SOURCE_DIR) + "/fuzz/regressions/gltf")) {
    ++files;
    Scene scene;
    const std::string error = load_gltf(entry.path().string(), scene).message;
    EXPECT_EQ(error.find('\n'), std::string::npos);
  }
  EXPECT_GT(files, 0u);
}

}  // namespace
}  // namespace wr::io

namespace wr::io {
namespace {

TEST(Gltf, OffsetsLengthsAndStridesAreCheckedAsGltfRequires) {
  // Each mutation of a valid file names the glTF path and the value (tinygltf alone read several of
  // these modulo 2^64 or from elsewhere in the buffer, silently).
  struct Case {
    const char* what;
    void (*mutate)(nlohmann::json&);
    const char* message;
  };
  const Case cases[] = {
      {"accessor offset 1e20", [](nlohmann::json& j) { j["accessors"][0]["byteOffset"] = 1e20; },
       "accessors[0].byteOffset: 1e+20 is not a byte offset"},
      {"view offset -4", [](nlohmann::json& j) { j["bufferViews"][0]["byteOffset"] = -4; },
       "bufferViews[0].byteOffset: -4 is not a byte offset"},
      {"accessor offset 1", [](nlohmann::json& j) { j["accessors"][0]["byteOffset"] = 1; },
       "accessors[0].byteOffset: 1 is not a multiple of the component size (4 bytes)"},
      {"accessor offset 3", [](nlohmann::json& j) { j["accessors"][0]["byteOffset"] = 3; },
       "accessors[0].byteOffset: 3 is not a multiple"},
      {"view offset 2", [](nlohmann::json& j) { j["bufferViews"][0]["byteOffset"] = 2; },
       "accessors[0]: starts at byte 2 of its buffer, not a multiple"},
      {"accessor offset 2^31", [](nlohmann::json& j) { j["accessors"][0]["byteOffset"] = uint64_t(1) << 31; },
       "accessors[0]"},
      {"accessor offset 2^32", [](nlohmann::json& j) { j["accessors"][0]["byteOffset"] = uint64_t(1) << 32; },
       "accessors[0]"},
      {"stride -12", [](nlohmann::json& j) { j["bufferViews"][0]["byteStride"] = -12; },
       "bufferViews[0].byteStride: -12 is not a byte stride"},
      {"stride 6", [](nlohmann::json& j) { j["bufferViews"][0]["byteStride"] = 6; },
       "bufferViews[0].byteStride: 6 is not a byte stride"},
      {"length 0.5", [](nlohmann::json& j) { j["bufferViews"][0]["byteLength"] = 0.5; },
       "bufferViews[0].byteLength: 0.5 is not a byte length"},
      {"count -1", [](nlohmann::json& j) { j["accessors"][0]["count"] = -1; },
       "accessors[0].count: -1 is not a count"},
      {"indices 99", [](nlohmann::json& j) { j["meshes"][0]["primitives"][0]["indices"] = 99; },
       "meshes[0].primitives[0].indices: 99 is not an accessor"},
      {"POSITION -1",
       [](nlohmann::json& j) { j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = -1; },
       "meshes[0].primitives[0].attributes.POSITION: -1 is not an accessor"},
  };
  TempFolder dir;
  for (const Case& c : cases) {
    test::GltfBuilder b = test::morph_quad();
    b.finish();
    c.mutate(b.j);
    Scene scene;
    const Status s = load_gltf(b.write_glb(dir.path.string(), "mutated"), scene);
    EXPECT_EQ(s.code, Result::invalid_data) << c.what << ": " << s.message;
    EXPECT_NE(s.message.find(c.message), std::string::npos) << c.what << ": " << s.message;
    EXPECT_EQ(std::count(s.message.begin(), s.message.end(), '\n'), 0) << c.what;
  }
}

}  // namespace
}  // namespace wr::io

namespace wr::io {
namespace {

TEST(Gltf, WhatTinygltfRefusesIsNamedByItsGltfPath) {
  // tinygltf's own words name no glTF path ("'type' property is missing in `Accessor'.", or nothing at
  // all for a skin without joints); each of these files is refused with the path of the broken property.
  struct Case {
    const char* what;
    void (*mutate)(nlohmann::json&);
    const char* message;
  };
  const Case cases[] = {
      {"no accessor type", [](nlohmann::json& j) { j["accessors"][1].erase("type"); },
       "accessors[1].type: missing (glTF requires a string)"},
      {"accessor type x", [](nlohmann::json& j) { j["accessors"][0]["type"] = "VEC5"; },
       "accessors[0].type: \"VEC5\" is not an accessor type"},
      {"accessor type -1", [](nlohmann::json& j) { j["accessors"][0]["type"] = -1; },
       "accessors[0].type: -1 is not a string"},
      {"no view buffer", [](nlohmann::json& j) { j["bufferViews"][0].erase("buffer"); },
       "bufferViews[0].buffer: missing (glTF requires an index"},
      {"view buffer x", [](nlohmann::json& j) { j["bufferViews"][0]["buffer"] = "x"; },
       "bufferViews[0].buffer: \"x\" is not an index"},
      {"no sampler input", [](nlohmann::json& j) { j["animations"][0]["samplers"][0].erase("input"); },
       "animations[0].samplers[0].input: missing"},
      {"sampler output x", [](nlohmann::json& j) { j["animations"][0]["samplers"][0]["output"] = "x"; },
       "animations[0].samplers[0].output: \"x\" is not an index"},
      {"no skin joints",
       [](nlohmann::json& j) { j["skins"] = nlohmann::json::array({nlohmann::json::object()}); },
       "skins[0].joints: missing"},
      {"asset x", [](nlohmann::json& j) { j["asset"] = "x"; }, "asset: \"x\" is not an object"},
  };
  TempFolder dir;
  for (const Case& c : cases) {
    test::GltfBuilder b = test::morph_quad();
    b.finish();
    c.mutate(b.j);
    Scene scene;
    const Status s = load_gltf(b.write_glb(dir.path.string(), "mutated"), scene);
    EXPECT_FALSE(s) << c.what;
    EXPECT_NE(s.message.find(c.message), std::string::npos) << c.what << ": " << s.message;
    EXPECT_EQ(s.message.find("property is"), std::string::npos)
        << c.what << ": " << s.message;  // not tinygltf's text
    EXPECT_EQ(std::count(s.message.begin(), s.message.end(), '\n'), 0) << c.what;
  }
  // A .gltf buffer without a URI, and one naming a file that is not there.
  test::GltfBuilder b = test::morph_quad();
  b.write_gltf(dir.path.string(), "quad");
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "quad.gltf"));
  j["buffers"][0].erase("uri");
  std::ofstream(dir / "no_uri.gltf") << j.dump();
  j["buffers"][0]["uri"] = "gone.bin";
  std::ofstream(dir / "gone.gltf") << j.dump();
  Scene scene;
  EXPECT_NE(load_gltf(dir / "no_uri.gltf", scene).message.find("buffers[0].uri: missing"), std::string::npos)
      << load_gltf(dir / "no_uri.gltf", scene).message;
  EXPECT_NE(load_gltf(dir / "gone.gltf", scene)
                .message.find("buffers[0].uri: \"gone.bin\" names a file that does not exist"),
            std::string::npos)
      << load_gltf(dir / "gone.gltf", scene).message;
}

// The morph quad as .gltf with its buffer URI replaced by `uri` (the .bin is written beside it).
std::string quad_with_buffer_uri(const TempFolder& dir, const std::string& uri) {
  test::GltfBuilder b = test::morph_quad();
  b.write_gltf(dir.path.string(), "quad");
  std::ifstream in(dir / "quad.gltf");
  nlohmann::json j = nlohmann::json::parse(in);
  j["buffers"][0]["uri"] = uri;
  std::ofstream(dir / "uri.gltf") << j.dump();
  return dir / "uri.gltf";
}

TEST(Gltf, BufferUrisMustBeRegularFilesInTheFilesFolder) {
  // A FIFO (once: blocked forever), a folder, a file outside the folder by an absolute path or by
  // "..": refused with their real cause; a file in a subfolder is fine, and one outside is read when
  // WRINKLES_ALLOW_OUTSIDE_URIS=1 asks for it.
  TempFolder dir;
  std::filesystem::create_directories(dir.path / "sub" / "deeper");
  ASSERT_EQ(mkfifo((dir / "pipe.bin").c_str(), 0600), 0);
  Scene scene;
  auto message = [&](const std::string& uri) {
    return load_gltf(quad_with_buffer_uri(dir, uri), scene).message;
  };
  EXPECT_NE(message("pipe.bin").find("is a FIFO (named pipe), not a file"), std::string::npos)
      << message("pipe.bin");
  EXPECT_NE(message("sub").find("is a folder, not a file"), std::string::npos) << message("sub");
  EXPECT_NE(message("/etc/passwd").find("refers to a file outside the glTF file's folder"), std::string::npos)
      << message("/etc/passwd");
  std::filesystem::copy_file(dir.path / "quad.bin", dir.path / "sub" / "quad.bin");
  std::filesystem::copy_file(dir.path / "quad.bin", dir.path / "sub" / "deeper" / "x.bin");
  EXPECT_EQ(message("sub/quad.bin"), "");
  EXPECT_EQ(message("sub/deeper/../quad.bin"), "");  // climbs, but stays inside
  // From a file in sub/, "../quad.bin" climbs out.
  test::GltfBuilder b = test::morph_quad();
  b.write_gltf((dir.path / "sub").string(), "inner");
  std::ifstream in(dir / "sub/inner.gltf");
  nlohmann::json j = nlohmann::json::parse(in);
  j["buffers"][0]["uri"] = "../quad.bin";
  std::ofstream(dir / "sub/climb.gltf") << j.dump();
  const std::string climb = load_gltf(dir / "sub/climb.gltf", scene).message;
  EXPECT_NE(climb.find("refers to a file outside the glTF file's folder"), std::string::npos) << climb;
  EXPECT_EQ(std::count(climb.begin(), climb.end(), '\n'), 0);
  setenv("WRINKLES_ALLOW_OUTSIDE_URIS", "1", 1);
  EXPECT_EQ(load_gltf(dir / "sub/climb.gltf", scene).message, "");
  unsetenv("WRINKLES_ALLOW_OUTSIDE_URIS");
}

TEST(Gltf, ABinLongerThanItsByteLengthIsReadUpToIt) {
  // glTF allows the file to be longer than the buffer's byteLength (once "File size mismatch").
  TempFolder dir;
  const std::string path = quad_with_buffer_uri(dir, "quad.bin");
  Scene plain;
  ASSERT_EQ(load_gltf(path, plain).message, "");
  std::ofstream(dir / "quad.bin", std::ios::binary | std::ios::app) << "trailing bytes that no view uses";
  Scene longer;
  ASSERT_EQ(load_gltf(path, longer).message, "");
  EXPECT_EQ(longer.meshes[0].primitives[0].positions, plain.meshes[0].primitives[0].positions);
}

TEST(Gltf, AVeryLongProblemIsShortenedInItsMessage) {
  // A truncated data: URI of 100,000 characters: the message keeps its start and says how long it was.
  TempFolder dir;
  const std::string uri = "data:application/octet-stream;base64," + std::string(100000, 'A') + "!";
  Scene scene;
  const std::string m = load_gltf(quad_with_buffer_uri(dir, uri), scene).message;
  EXPECT_FALSE(m.empty());
  EXPECT_LE(m.size(), 320u) << m.size();
  EXPECT_NE(m.find("characters in all)"), std::string::npos) << m;
}

}  // namespace
}  // namespace wr::io

namespace wr::io {
namespace {

TEST(Gltf, LongNodeChainsLoadAndTheirCyclesAreFound) {
  // 200,000 nodes in one chain (each walked once: this took minutes when every node walked its whole
  // ancestry), then the same chain closed into a cycle by its last node.
  TempFolder dir;
  const size_t n = 200000;
  std::string nodes;  // all but the last
  for (size_t i = 0; i + 1 < n; ++i) nodes += "{\"children\":[" + std::to_string(i + 1) + "]},";
  std::ofstream(dir / "chain.gltf")
      << R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"scene":0,"nodes":[)" << nodes << "{}]}";
  Scene scene;
  ASSERT_EQ(load_gltf(dir / "chain.gltf", scene).message, "");
  EXPECT_EQ(scene.nodes[n - 1].parent, int(n - 2));
  Pose pose;
  evaluate_pose(scene, -1, 0.0f, pose);
  EXPECT_EQ(pose.world.size(), n);
  std::ofstream(dir / "cycle.gltf") << R"({"asset":{"version":"2.0"},"nodes":[)" << nodes
                                    << R"({"children":[0]}]})";
  const std::string m = load_gltf(dir / "cycle.gltf", scene).message;
  EXPECT_NE(m.find(": node cycle"), std::string::npos) << m;  // 0 -> 1 -> ... -> 199999 -> 0
}

}  // namespace
}  // namespace wr::io
