// One headless GL 4.5 context (llvmpipe in CI) and a built Renderer for every test of a suite, and the
// CPU core's weights of a glTF mesh instance to compare the GPU against.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "wrinkles/gl/context.h"
#include "mesh_data.h"
#include "wrinkles/gl/mesh.h"
#include "wrinkles/gl/renderer.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/weights.h"

namespace wr::gl::test {

class GlTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Status error;
    context_ = Context::create_headless(error, {.debug = true});
    ASSERT_TRUE(context_) << error.message;
    renderer_ = std::make_unique<Renderer>();
    ASSERT_EQ(renderer_->init().message, "");
  }
  static void TearDownTestSuite() {
    renderer_.reset();
    context_.reset();
  }
  void TearDown() override {
    // Debug output is on: no test may leave a GL error behind.
    ASSERT_TRUE(context_);
    context_->check_errors("the test");
    for (const std::string& m : context_->take_messages())
      if (m.rfind("GL error", 0) == 0) ADD_FAILURE() << m;
  }
  static inline std::unique_ptr<Context> context_;
  static inline std::unique_ptr<Renderer> renderer_;
};

// A glTF mesh instance with its topology, on the CPU and the GPU.
struct Instance {
  io::Scene scene;
  int node = -1;
  io::InstanceMesh mesh;
  Topology topology;
  MeshData data;
  GpuMesh gpu;
  io::Mat4 display = io::identity4();  // where the last pose() puts the deformed positions

  void load(const std::string& path, Smoothing smoothing = Smoothing::angle,
            io::BiasSource bias = io::BiasSource::attribute) {
    ASSERT_EQ(io::load_gltf(path, scene).message, "");
    node = io::deformed_instances(scene).at(0);
    std::vector<std::string> warnings;
    mesh = io::make_instance_mesh(scene, node, bias, warnings);
    ASSERT_TRUE(build_topology(topology, mesh.indices, mesh.rest.data(), mesh.vertex_count(), 0,
                               {.smoothing = smoothing}));
    data = make_mesh_data(scene, mesh, topology);
    ASSERT_EQ(gpu.upload(data, topology).message, "");
  }
  void pose(int animation, float time, io::Pose& pose) {
    io::evaluate_pose(scene, animation, time, pose);
    const io::SkinningPose skinning = io::skinning_pose(scene, node, pose);
    gpu.set_pose(skin_pose(skinning), pose.morph[size_t(node)]);
    display = skinning.display;
  }
  // The CPU core's weights at that pose (the oracle: deform_instance + compute_weights).
  std::vector<float> cpu_weights(const io::Pose& pose, float gain_stretch = 1, float gain_compress = 1,
                                 Precision precision = Precision::exact) {
    std::vector<std::vector<float>> per_primitive;
    io::deform_instance(scene, node, pose, per_primitive);
    std::vector<float> deformed, w(mesh.vertex_count());
    io::concatenate(per_primitive, deformed);
    WeightScratch scratch(topology, 1);
    compute_weights(w, {}, topology, deformed.data(), 0,
                    {.gain_stretch = gain_stretch,
                     .gain_compress = gain_compress,
                     .bias = mesh.bias.empty() ? nullptr : mesh.bias.data(),
                     .precision = precision},
                    scratch);
    return w;
  }
};

// A quad in the z = 0 plane facing +Z (tangent +X, bitangent +Y), with UV (0, 0) at the top left (glTF).
struct Quad {
  // A camera that shows exactly the quad in a square target: the plane is parallel to the image, so
  // pixel (x, y)'s centre is at uv = ((x + 0.5) / w, (y + 0.5) / h), rows from the top.
  static Camera filling_camera() {
    Camera c;
    c.eye[2] = 1.0f / std::tan(c.fov_y_degrees * 0.5f * 3.14159265358979f / 180.0f);
    return c;
  }
  Topology topology;
  GpuMesh mesh;
  Quad() {
    MeshData d;
    d.rest = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    d.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    d.tangents = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
    d.uv = {0, 1, 1, 1, 1, 0, 0, 0};
    d.bias.assign(4, 0.0f);
    d.joints.assign(32, 0u);
    d.joint_weights.assign(32, 0.0f);
    d.influences.assign(4, 0u);
    d.indices = {0, 1, 2, 0, 2, 3};
    EXPECT_TRUE(build_topology(topology, d.indices, d.rest.data(), 4, 0));
    EXPECT_EQ(mesh.upload(d, topology).message, "");
    mesh.set_pose({}, {});
  }
};

inline std::string asset(const char* name) {
  return std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/" + name;
}

}  // namespace wr::gl::test
