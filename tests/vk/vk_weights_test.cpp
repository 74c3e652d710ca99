// The Vulkan backend against the CPU core, with the Khronos validation layer on and required silent:
// the same bits (==) for the talk's frame on every test file, on a grid cut into many blocks with its
// faces shuffled, and for the measures and iterations beyond the talk; the response power and temporal
// smoothing within a bound (the GPU's pow and exp are not the C library's: see docs/gpu-contract.md).
// Expected values are the CPU core's (an independent code path: SIMD blocks and partial sums there,
// a shader per pass here).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/strain.h"
#include "wrinkles/vk/compute.h"
#include "wrinkles/weights.h"

namespace wr::vk::test {
namespace {

class VulkanWeights : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Status error;
    context_ = Context::create(error, {.validation = true}).release();
    ASSERT_NE(context_, nullptr) << error.message;
  }
  static void TearDownTestSuite() { delete context_, context_ = nullptr; }
  void TearDown() override {
    EXPECT_EQ(context_->validation_messages(), 0u) << context_->first_validation_message();
  }
  static Context* context_;
};
Context* VulkanWeights::context_ = nullptr;

std::string asset(const std::string& name) {
  return std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/" + name;
}

float max_difference(const std::vector<float>& a, const std::vector<float>& b) {
  float worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

float max_abs(const std::vector<float>& a) {
  float m = 0;
  for (float x : a) m = std::max(m, std::abs(x));
  return m;
}

// A deformed node of a file: its mesh, topology and positions at any time, as the tool computes them.
struct Node {
  io::Scene scene;
  int node = -1;
  io::InstanceMesh inst;
  Topology topology;

  void load(const std::string& file, size_t which, Smoothing smoothing) {
    ASSERT_TRUE(io::load_gltf(asset(file), scene).ok()) << file;
    const std::vector<int> nodes = io::deformed_instances(scene);
    ASSERT_LT(which, nodes.size()) << file;
    node = nodes[which];
    std::vector<std::string> warnings;
    inst = io::make_instance_mesh(scene, node, io::BiasSource::attribute, warnings);
    ASSERT_TRUE(build_topology(topology, inst.indices, inst.rest.data(), inst.vertex_count(), 0,
                               {.smoothing = smoothing})
                    .ok());
  }
  std::vector<float> deformed(float time) const {
    io::Pose pose;
    io::evaluate_pose(scene, scene.animations.empty() ? -1 : 0, time, pose);
    std::vector<std::vector<float>> per_primitive;
    io::deform_instance(scene, node, pose, per_primitive);
    std::vector<float> out;
    io::concatenate(per_primitive, out);
    return out;
  }
  std::span<const float> bias() const { return inst.bias; }
};

std::vector<float> cpu_weights(const Topology& t, const float* deformed, std::span<const float> bias,
                               Precision precision = Precision::exact) {
  std::vector<float> out(t.vertex_count());
  WeightScratch scratch(t, 1);
  compute_weights(out, {}, t, deformed, 0,
                  {.bias = bias.empty() ? nullptr : bias.data(), .precision = precision}, scratch);
  return out;
}

std::vector<float> gpu_weights(Context& c, const Topology& t, const float* deformed,
                               std::span<const float> bias, const Shaders* shaders = nullptr,
                               Precision precision = Precision::exact) {
  ComputeMesh mesh(c);
  Status s = mesh.upload(t, bias, nullptr, shaders);
  EXPECT_TRUE(s.ok()) << s.message;
  s = mesh.update(deformed, 0, {.strain = {}, .precision = precision});
  EXPECT_TRUE(s.ok()) << s.message;
  std::vector<float> out;
  EXPECT_TRUE(mesh.read_weights(out).ok());
  return out;
}

struct Case {
  const char* file;
  size_t node;
  float time;
};
// Blender's exports: the character's body and its other parts, the sleeve (a UV seam along its
// length), the sleeve with its armature scaled 0.5, a shape key.
const Case kCases[] = {
    {"character.glb", 0, 1.04f}, {"character.glb", 1, 1.04f}, {"character_no_morphs.glb", 0, 0.7f},
    {"sleeve.glb", 0, 1.0f},     {"sleeve.glb", 0, 0.5f},     {"sleeve_scaled.glb", 0, 1.0f},
    {"squash.glb", 0, 1.0f}};

TEST_F(VulkanWeights, TheTalksFrameIsTheCpusBitsOnEveryTestFile) {
  for (const Case& c : kCases) {
    for (Smoothing s : {Smoothing::angle, Smoothing::uniform, Smoothing::none, Smoothing::vertex_index}) {
      Node n;
      n.load(c.file, c.node, s);
      if (HasFatalFailure()) return;
      const std::vector<float> p = n.deformed(c.time);
      const std::vector<float> cpu = cpu_weights(n.topology, p.data(), n.bias());
      const std::vector<float> gpu = gpu_weights(*context_, n.topology, p.data(), n.bias());
      EXPECT_EQ(cpu, gpu) << c.file << " node " << c.node << " t=" << c.time << " " << to_string(s)
                          << ": max |cpu - vulkan| " << max_difference(cpu, gpu);
      std::printf("%s node %zu t=%g %s: %zu vertices, max |cpu - vulkan| = %g (max |cpu| %g)\n", c.file,
                  c.node, double(c.time), to_string(s), cpu.size(), double(max_difference(cpu, gpu)),
                  double(max_abs(cpu)));
      if (s == Smoothing::angle && c.node == 0) {
        EXPECT_GT(max_abs(cpu), 0.05f) << c.file << ": the pose really wrinkles";
      }
    }
  }
}

// A grid bent into a wave, its faces shuffled and cut into blocks of 64 faces: most points are shared
// between blocks, where the CPU adds per-block partial sums.
struct Grid {
  std::vector<float> rest, deformed;
  std::vector<uint32_t> indices;
};

Grid wavy_grid(uint32_t n) {
  Grid g;
  for (uint32_t y = 0; y <= n; ++y)
    for (uint32_t x = 0; x <= n; ++x) {
      const float u = float(x) / float(n), v = float(y) / float(n);
      g.rest.insert(g.rest.end(), {u, v, 0.0f});
      g.deformed.insert(g.deformed.end(),
                        {u * (1.0f + 0.2f * std::sin(7.0f * v)), v * (1.0f - 0.15f * std::cos(5.0f * u)),
                         0.1f * std::sin(9.0f * u + 4.0f * v)});
    }
  std::vector<std::array<uint32_t, 3>> faces;
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const uint32_t a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
      faces.push_back({a, b, d});
      faces.push_back({a, d, c});
    }
  std::shuffle(faces.begin(), faces.end(), std::mt19937(7));
  for (const auto& f : faces) g.indices.insert(g.indices.end(), f.begin(), f.end());
  return g;
}

TEST_F(VulkanWeights, ManyBlocksGiveTheCpusBits) {
  const Grid g = wavy_grid(60);
  for (uint32_t block_faces : {64u, 1000u, 0u}) {
    Topology t;
    ASSERT_TRUE(
        build_topology(t, g.indices, g.rest.data(), g.rest.size() / 3, 0, {.block_faces = block_faces}).ok());
    const std::vector<float> cpu = cpu_weights(t, g.deformed.data(), {});
    const std::vector<float> gpu = gpu_weights(*context_, t, g.deformed.data(), {});
    EXPECT_EQ(cpu, gpu) << "blocks of " << block_faces << " faces: max |cpu - vulkan| "
                        << max_difference(cpu, gpu);
    std::printf("grid of %zu faces in blocks of %u: max |cpu - vulkan| = %g\n", t.face_count(), block_faces,
                double(max_difference(cpu, gpu)));
    EXPECT_GT(max_abs(cpu), 0.05f);
  }
}

// Precision::compact: the CPU's compact bits on every test file (both smoothings that weigh corners
// unevenly or evenly) and on the shuffled grid in many blocks, where a face's batch of 8 is the CPU's
// kernel order, not the file's. Options beyond the talk are refused with it.
TEST_F(VulkanWeights, CompactPrecisionIsTheCpusCompactBits) {
  for (const Case& c : kCases)
    for (Smoothing s : {Smoothing::angle, Smoothing::uniform}) {
      Node n;
      n.load(c.file, c.node, s);
      if (HasFatalFailure()) return;
      const std::vector<float> p = n.deformed(c.time);
      const std::vector<float> cpu = cpu_weights(n.topology, p.data(), n.bias(), Precision::compact);
      const std::vector<float> gpu =
          gpu_weights(*context_, n.topology, p.data(), n.bias(), nullptr, Precision::compact);
      EXPECT_EQ(cpu, gpu) << c.file << " node " << c.node << " t=" << c.time << " " << to_string(s)
                          << ": max |cpu - vulkan| " << max_difference(cpu, gpu);
      // Not the exact frame's bits (else this would not test the compact path).
      EXPECT_NE(cpu, cpu_weights(n.topology, p.data(), n.bias())) << c.file;
    }
  const Grid g = wavy_grid(60);
  for (uint32_t block_faces : {64u, 0u}) {
    Topology t;
    ASSERT_TRUE(
        build_topology(t, g.indices, g.rest.data(), g.rest.size() / 3, 0, {.block_faces = block_faces}).ok());
    const std::vector<float> cpu = cpu_weights(t, g.deformed.data(), {}, Precision::compact);
    const std::vector<float> gpu =
        gpu_weights(*context_, t, g.deformed.data(), {}, nullptr, Precision::compact);
    EXPECT_EQ(cpu, gpu) << "blocks of " << block_faces << ": max |cpu - vulkan| " << max_difference(cpu, gpu);
  }
  Node n;
  n.load("sleeve.glb", 0, Smoothing::angle);
  ComputeMesh mesh(*context_);
  ASSERT_TRUE(mesh.upload(n.topology, {}).ok());
  const std::vector<float> p = n.deformed(1.0f);
  const Status refused =
      mesh.update(p.data(), 0, {.strain = {.iterations = 1}, .dt = 0, .precision = Precision::compact});
  EXPECT_EQ(refused.code, Result::unsupported);
}

// The beyond-the-talk frame: measures and iterations give the CPU's bits; power and temporal
// smoothing within 2e-7 (a few float roundings of values at most 1: the GPU's pow and exp).
struct StrainCase {
  const char* what;
  StrainOptions options;
  float tolerance;
};
const StrainCase kStrainCases[] = {
    {"edge", {.measure = Measure::edge}, 0.0f},
    {"directional", {.measure = Measure::directional}, 0.0f},
    {"area, 3 iterations", {.iterations = 3}, 0.0f},
    {"edge, 2 iterations", {.measure = Measure::edge, .iterations = 2}, 0.0f},
    {"directional, 1 iteration", {.measure = Measure::directional, .iterations = 1}, 0.0f},
    {"power 2", {.power = 2.0f}, 2e-7f},
    {"temporal", {.attack = 0.1f, .release = 0.3f}, 2e-7f},
    {"edge, iterations, power and temporal",
     {.measure = Measure::edge, .iterations = 2, .power = 0.5f, .attack = 0.05f},
     2e-7f},
};

TEST_F(VulkanWeights, BeyondTheTalkOptionsMatchTheCpu) {
  for (const char* file : {"character.glb", "sleeve.glb"})
    for (const StrainCase& c : kStrainCases) {
      Node n;
      n.load(file, 0, Smoothing::angle);
      if (HasFatalFailure()) return;
      const std::vector<float> uvs = c.options.measure == Measure::directional
                                         ? io::instance_uvs(n.scene, n.inst)
                                         : std::vector<float>{};
      StrainTopology strain;
      ASSERT_TRUE(build_strain(strain, n.topology, n.inst.rest.data(), 0, uvs.empty() ? nullptr : uvs.data(),
                               c.options.measure)
                      .ok());
      StrainScratch scratch(n.topology, strain, 1);
      TemporalState temporal;
      std::vector<float> cpu(n.topology.vertex_count() * strain.channels()), gpu;
      ComputeMesh mesh(*context_);
      Status s = mesh.upload(n.topology, n.bias(), &strain);
      ASSERT_TRUE(s.ok()) << s.message;
      const WeightParams params{.bias = n.bias().empty() ? nullptr : n.bias().data()};
      float previous = 0;
      const int frames = c.options.temporal() ? 12 : 1;  // temporal: a simulation of 12 steps towards t = 0.6
      for (int i = 1; i <= frames; ++i) {
        const float t = frames == 1 ? 0.6f : 0.05f * float(i), dt = t - previous;
        previous = t;
        const std::vector<float> p = n.deformed(t);
        compute_strain(cpu, n.topology, strain, p.data(), 0, params, c.options, scratch, &temporal, dt);
        s = mesh.update(p.data(), 0, {.strain = c.options, .dt = dt});
        ASSERT_TRUE(s.ok()) << s.message;
      }
      ASSERT_TRUE(mesh.read_weights(gpu).ok());
      ASSERT_EQ(gpu.size(), cpu.size());
      const float d = max_difference(cpu, gpu);
      if (c.tolerance == 0.0f) {
        EXPECT_EQ(cpu, gpu) << file << ", " << c.what << ": max |cpu - vulkan| " << d;
      } else {
        EXPECT_LE(d, c.tolerance) << file << ", " << c.what;
      }
      std::printf("%s, %s: max |cpu - vulkan| = %g (max |cpu| %g)\n", file, c.what, double(d),
                  double(max_abs(cpu)));
      EXPECT_GT(max_abs(cpu), 0.005f) << file << ", " << c.what;
    }
}

TEST_F(VulkanWeights, MisuseIsAStatusNotACrash) {
  ComputeMesh mesh(*context_);
  const float p[9] = {};
  EXPECT_EQ(mesh.update(p, 0, {}).code, Result::invalid_argument);  // before an upload
  const Grid g = wavy_grid(4);
  Topology t;
  ASSERT_TRUE(build_topology(t, g.indices, g.rest.data(), g.rest.size() / 3, 0).ok());
  const std::vector<float> short_bias(3, 0.0f);
  EXPECT_EQ(mesh.upload(t, short_bias).code, Result::invalid_argument);
  ASSERT_TRUE(mesh.upload(t, {}).ok());
  const Status s = mesh.update(g.deformed.data(), 0, {.strain = {.measure = Measure::edge}});
  EXPECT_EQ(s.code, Result::unsupported) << s.message;  // no edge data uploaded
  EXPECT_EQ(mesh.update(g.deformed.data(), 0, {.strain = {.power = -1.0f}}).code, Result::invalid_argument);
  Shaders none;
  EXPECT_EQ(Shaders::load("/nonexistent-folder", none).code, Result::file_not_found);
}

// The GPU deformation (deform.comp) on a wavy grid with one morph target and two joints that blend
// across it. Expected positions: the shader's operations written out here in double in the same order
// (rest - origin, + w * delta; each joint's M p with the columns summed x, y, z, then the translation;
// the joints' weighted sum from 0; times inv_scale; rounded to float once), weighed by the CPU core.
// In double the GPU's weights are those bits. The float variant rounds each of about 4 operations a
// coordinate: positions (|p| < 2) off by delta < 4 * 2^-24 * 2 = 4.8e-7, so a face of edge h = 1/24
// changes its area by a relative 2 * delta / h < 2.3e-5, and a vertex's weight (a mean of such
// ratios) by no more: the bound below.
TEST_F(VulkanWeights, TheGpuDeformationIsTheCpusOperationsInDouble) {
  const Grid g = wavy_grid(24);
  const size_t V = g.rest.size() / 3;
  Topology t;
  ASSERT_TRUE(build_topology(t, g.indices, g.rest.data(), V, 0).ok());
  std::vector<float> delta(3 * V), weights(8 * V, 0.0f);
  std::vector<uint32_t> joints(8 * V, 0), influences(V, 4);
  for (size_t v = 0; v < V; ++v) {
    const float x = g.rest[3 * v], y = g.rest[3 * v + 1];
    delta[3 * v + 2] = 0.3f * std::sin(6.0f * x) * y;  // the morph target lifts a wave
    joints[8 * v] = 0, joints[8 * v + 1] = 1;
    weights[8 * v] = 1.0f - x, weights[8 * v + 1] = x;  // joint 1 takes over along x
  }
  // Joint 0: the identity; joint 1: a bend (rotation about y by 0.6 rad) with a stretch of 1.3 in x and
  // a translation. Column-major.
  const float c = std::cos(0.6f), s = std::sin(0.6f);
  const float m[2][16] = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1},
                          {1.3f * c, 0, -1.3f * s, 0, 0, 1, 0, 0, s, 0, c, 0, 0.25f, -0.1f, 0.4f, 1}};
  const float origin[3] = {0.5f, 0.25f, 0.0f}, inv_scale = 0.8f, morph = 0.7f;
  std::vector<float> expected(3 * V);
  for (size_t v = 0; v < V; ++v) {
    double p[3], r[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      p[k] = double(g.rest[3 * v + k]) - double(origin[k]);
      p[k] += double(morph) * double(delta[3 * v + k]);
    }
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 3; ++k) {
        const double q = double(m[j][k]) * p[0] + double(m[j][4 + k]) * p[1] + double(m[j][8 + k]) * p[2] +
                         double(m[j][12 + k]);
        r[k] += double(weights[8 * v + j]) * q;
      }
    for (int k = 0; k < 3; ++k) expected[3 * v + k] = float(r[k] * double(inv_scale));
  }
  const std::vector<float> cpu = cpu_weights(t, expected.data(), {});
  ASSERT_GT(max_abs(cpu), 0.05f);  // the bend and the wave move the weights
  DeformSource source;             // no normals or tangents: the weights need positions only
  source.rest = g.rest, source.joints = joints, source.joint_weights = weights,
  source.influences = influences;
  source.morph_count = 1;
  source.morph_deltas = delta;
  Pose pose;
  pose.skinned = true;
  pose.joint_matrices = {&m[0][0], 32};
  pose.inv_scale = inv_scale;
  pose.morph_weights = std::span<const float>(&morph, 1);
  for (int k = 0; k < 3; ++k) pose.rest_origin[k] = origin[k];
  for (DeformPrecision precision : {DeformPrecision::best, DeformPrecision::float32}) {
    ComputeMesh mesh(*context_);
    ASSERT_TRUE(mesh.upload(t, {}).ok());
    const Status up = mesh.upload_deformation(source, precision);
    ASSERT_TRUE(up.ok()) << up.message;
    const Status run = mesh.update(pose, {});
    ASSERT_TRUE(run.ok()) << run.message;
    std::vector<float> gpu;
    ASSERT_TRUE(mesh.read_weights(gpu).ok());
    if (precision == DeformPrecision::best && context_->shader_float64()) {
      EXPECT_TRUE(mesh.deforms_in_double());
      EXPECT_EQ(gpu, cpu);
    } else {
      EXPECT_FALSE(mesh.deforms_in_double());
      const float rounding = 4.0f * std::ldexp(1.0f, -24) * 2.0f, h = 1.0f / 24.0f;
      EXPECT_LE(max_difference(gpu, cpu), 2.0f * rounding / h);
    }
    EXPECT_NE(mesh.deformed_buffer(), VkBuffer(VK_NULL_HANDLE));
  }
  // Misuse: a Status each, nothing run.
  ComputeMesh mesh(*context_);
  EXPECT_EQ(mesh.upload_deformation(source).code, Result::invalid_argument);  // before upload
  ASSERT_TRUE(mesh.upload(t, {}).ok());
  EXPECT_EQ(mesh.update(pose, {}).code, Result::invalid_argument);  // before upload_deformation
  DeformSource wrong = source;
  wrong.rest = std::span<const float>(g.rest).first(3 * V - 3);
  EXPECT_NE(mesh.upload_deformation(wrong).message.find("DeformSource::rest has"), std::string::npos);
  std::vector<uint32_t> five(V, 5);
  wrong = source;
  wrong.influences = five;
  EXPECT_NE(mesh.upload_deformation(wrong).message.find("influences[0] is 5"), std::string::npos);
  ASSERT_TRUE(mesh.upload_deformation(source).ok());
  Pose ragged = pose;
  ragged.joint_matrices = ragged.joint_matrices.first(20);
  EXPECT_EQ(mesh.update(ragged, {}).code, Result::invalid_argument);
}

// A host's own device, adopted: the library runs on it and leaves it to the host.
TEST_F(VulkanWeights, AnAdoptedDeviceRunsThePipelineAndStaysTheHosts) {
  const HostDevice host{VK_NULL_HANDLE, context_->physical_device(), context_->device(),
                        context_->queue_family(), context_->queue()};
  Status error;
  EXPECT_EQ(Context::adopt(host, error), nullptr);  // no instance
  EXPECT_EQ(error.code, Result::invalid_argument);
  HostDevice full = host;
  full.instance = context_->instance();
  {
    std::unique_ptr<Context> adopted = Context::adopt(full, error);
    ASSERT_NE(adopted, nullptr) << error.message;
    EXPECT_EQ(adopted->device_name(), context_->device_name());
    const Grid g = wavy_grid(12);
    Topology t;
    ASSERT_TRUE(build_topology(t, g.indices, g.rest.data(), g.rest.size() / 3, 0).ok());
    EXPECT_EQ(gpu_weights(*adopted, t, g.deformed.data(), {}), cpu_weights(t, g.deformed.data(), {}));
  }  // the adopted Context ends: the host's device must still work
  const Grid g = wavy_grid(8);
  Topology t;
  ASSERT_TRUE(build_topology(t, g.indices, g.rest.data(), g.rest.size() / 3, 0).ok());
  EXPECT_EQ(gpu_weights(*context_, t, g.deformed.data(), {}), cpu_weights(t, g.deformed.data(), {}));
}

// The layer is really on: a mistake of our own making is counted (and then forgotten by this test).
TEST(VulkanValidation, TheLayerReportsAMistake) {
  Status error;
  std::unique_ptr<Context> c = Context::create(error, {.validation = true});
  ASSERT_NE(c, nullptr) << error.message;
  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = 0;  // VUID-VkBufferCreateInfo-size-00912
  info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  const VkResult r = vkCreateBuffer(c->device(), &info, nullptr, &buffer);
  if (r == VK_SUCCESS && buffer) vkDestroyBuffer(c->device(), buffer, nullptr);
  EXPECT_GE(c->validation_messages(), 1u);
  EXPECT_NE(c->first_validation_message().find("size"), std::string::npos) << c->first_validation_message();
}

}  // namespace
}  // namespace wr::vk::test
