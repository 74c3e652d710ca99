// The options beyond the talk against the independent reference (src/reference: the definition in
// double, written apart from src/core/strain.cpp) on Blender's exported files, posed by their own
// animations: every measure, iterations, power and temporal smoothing, in every smoothing mode the
// options take, over a few frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/reference.h"
#include "wrinkles/strain.h"

namespace wr {
namespace {

TEST(StrainReference, EveryOptionMatchesTheReferenceOnBlendersFiles) {
  const StrainOptions cases[] = {
      {.measure = Measure::edge},
      {.measure = Measure::directional},
      {.measure = Measure::area, .iterations = 3},
      {.measure = Measure::edge, .iterations = 2, .power = 0.6f},
      {.measure = Measure::directional, .iterations = 1, .power = 0.8f, .attack = 0.05f, .release = 0.1f},
      {.measure = Measure::area, .power = 1.7f, .attack = 0.08f, .release = 0.3f}};
  struct File {
    const char* name;
    float time;
  };
  for (const File file : {File{"sleeve.glb", 1.0f}, File{"character.glb", 1.04f}, File{"squash.glb", 0.6f}})
    for (const Smoothing smoothing :
         {Smoothing::angle, Smoothing::uniform, Smoothing::none, Smoothing::vertex_index})
      for (const StrainOptions& o : cases) {
        io::Scene scene;
        ASSERT_EQ(
            io::load_gltf(std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/" + file.name, scene).message,
            "");
        const int node = io::deformed_instances(scene).at(0);
        std::vector<std::string> warnings;
        const io::InstanceMesh mesh =
            io::make_instance_mesh(scene, node, io::BiasSource::attribute, warnings);
        const std::vector<float> uvs = io::instance_uvs(scene, mesh);
        Topology topology;
        ASSERT_TRUE(build_topology(topology, mesh.indices, mesh.rest.data(), mesh.vertex_count(), 0,
                                   {.smoothing = smoothing}));
        StrainTopology strain;
        ASSERT_EQ(build_strain(strain, topology, mesh.rest.data(), 0, uvs.data(), o.measure).message, "");
        const ReferenceMesh reference =
            make_reference_mesh(mesh.indices, mesh.rest.data(), mesh.vertex_count(), 0, smoothing);
        StrainScratch scratch(topology, strain, 1);
        TemporalState state;
        std::vector<double> reference_state;
        const size_t n = mesh.vertex_count() * strain.channels();
        std::vector<float> fast(n), slow(n);
        const WeightParams params{.gain_stretch = 1.3f,
                                  .gain_compress = 0.8f,
                                  .bias = mesh.bias.empty() ? nullptr : mesh.bias.data()};
        const float dt = 1.0f / 30;
        float worst = 0, largest = 0;
        for (int frame = 0; frame < 4; ++frame) {
          io::Pose pose;
          io::evaluate_pose(scene, 0, file.time - float(3 - frame) * dt, pose);
          std::vector<std::vector<float>> per_primitive;
          io::deform_instance(scene, node, pose, per_primitive);
          std::vector<float> deformed;
          io::concatenate(per_primitive, deformed);
          compute_strain(fast, topology, strain, deformed.data(), 0, params, o, scratch, &state,
                         frame ? dt : 0.0f);
          reference_strain(slow, reference, uvs.data(), deformed.data(), params, o, reference_state,
                           frame ? dt : 0.0);
          for (size_t i = 0; i < n; ++i) {
            worst = std::max(worst, std::fabs(fast[i] - slow[i]));
            largest = std::max(largest, std::fabs(slow[i]));
          }
        }
        // Float against double: before the power, the measures' own roundings, a few float steps on
        // weights of order 1 (measured: at most 2.3e-7 with the gains; e = 5e-7 allows for them). A
        // power gamma < 1 is steep near 0, and |a^gamma - b^gamma| <= |a - b|^gamma there, so a
        // weight of 1e-7 against an exact 0 becomes 6e-5 at gamma 0.6: the bound is e^gamma.
        const float bound = o.power < 1.0f ? std::max(1e-5f, std::pow(5e-7f, o.power)) : 1e-5f;
        EXPECT_LE(worst, bound) << file.name << " " << to_string(smoothing) << " " << to_string(o.measure)
                                << " iterations " << o.iterations << " power " << o.power << " attack "
                                << o.attack;
        EXPECT_GT(largest, 0.02f) << file.name << ": the pose wrinkles";
        if (std::getenv("WRINKLES_TEST_VERBOSE"))
          std::printf("%s %s %s N=%u gamma=%g: max |core - reference| = %g\n", file.name,
                      to_string(smoothing), to_string(o.measure), o.iterations, double(o.power),
                      double(worst));
      }
}

}  // namespace
}  // namespace wr
