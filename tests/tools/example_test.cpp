// `wrinkles example` (tools/example.cpp): what it prints is what an independent computation gives.
// The mesh counts are worked out on paper; the weights come from the literal reference
// implementation (src/reference/), not from the core the tool runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../temp_folder.h"
#include "cli_run.h"
#include "wrinkles/io/png.h"
#include "wrinkles/procedural.h"
#include "wrinkles/reference.h"

namespace {

using wr::test::CliRun;

// The number printed after `label` in the tool's output.
double number_after(const std::string& out, const std::string& label) {
  const size_t at = out.find(label);
  if (at == std::string::npos) return NAN;
  return std::strtod(out.c_str() + at + label.size(), nullptr);
}

TEST(ExampleCli, PrintsTheWeightsOfTheReferenceImplementation) {
  wr::test::TempFolder dir;
  const CliRun r = wr::test::run_cli("example --rings 16 --segments 12 --bend 90", dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  // 16 rings of 12 + 1 vertices (the seam column twice), 15 x 12 quads, 16 x 12 points, 2 x 16 seam
  // vertices.
  EXPECT_NE(r.out.find("208 vertices, 360 triangles, 192 points, 32 seam vertices"), std::string::npos)
      << r.out;

  const wr::TubeMesh tube = wr::make_tube({.rings = 16, .segments = 12});
  std::vector<float> deformed(tube.positions.size()), weights(tube.vertex_count());
  wr::bend_tube(deformed.data(), tube, 90.0f);
  const wr::ReferenceMesh mesh = wr::make_reference_mesh(tube.indices, tube.positions.data(),
                                                         tube.vertex_count(), 0, wr::Smoothing::angle);
  wr::reference_weights(weights, {}, mesh, deformed.data(), 0, {});
  const auto [lo, hi] = std::minmax_element(weights.begin(), weights.end());
  EXPECT_NEAR(number_after(r.out, "min "), *lo, 0.5e-4) << r.out;  // printed with 4 decimals
  EXPECT_NEAR(number_after(r.out, "max "), *hi, 0.5e-4) << r.out;
  EXPECT_GT(number_after(r.out, "inner (-Z) mean "), 0.3) << r.out;   // the inner elbow compresses
  EXPECT_LT(number_after(r.out, "outer (+Z) mean "), -0.3) << r.out;  // the outer one stretches
  EXPECT_EQ(number_after(r.out, "seam twins "), 0.0) << r.out;        // welded: the seam is invisible
}

TEST(ExampleCli, VertexIndexModeSplitsTheSeamAndTheHeatMapIsWritten) {
  wr::test::TempFolder dir;
  const std::string png = (dir.path / "heat.png").string();
  const CliRun r = wr::test::run_cli(
      "example --rings 16 --segments 12 --smoothing vertex-index --heatmap " + png, dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(number_after(r.out, "seam twins "), 0.01) << r.out;
  wr::io::Image image;
  ASSERT_TRUE(wr::io::read_png(png, image)) << png;
  EXPECT_EQ(image.width, 768u);
  EXPECT_EQ(image.height, 4u * 160u + 3u * 4u);  // four bands of 160 rows, 4-row gaps
}

TEST(ExampleCli, BadOptionsExitTwoWithOneLine) {
  wr::test::TempFolder dir;
  for (const char* args : {"example --bend nope", "example --bend 200", "example --rings 1",
                           "example --smoothing fast", "example --heatmap h.jpg"}) {
    const CliRun r = wr::test::run_cli(args, dir.path.string());
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("wrinkles example: ", 0), 0u) << r.err;
  }
  // --threads has the range every command gives it.
  const CliRun threads = wr::test::run_cli("example --threads 4096", dir.path.string());
  EXPECT_EQ(threads.code, 2);
  EXPECT_EQ(threads.err, "wrinkles example: --threads must be a whole number in [1, 256], got '4096'\n");
}

}  // namespace
