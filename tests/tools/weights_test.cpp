// `wrinkles weights` (tools/weights.cpp) end to end, on generated files and Blender's: one CSV row per vertex with the worked-out values, every device, bad input as one line.
#include <cstdlib>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../io/gltf_builder.h"
#include "../temp_folder.h"
#include "cli_run.h"

namespace {

using wr::test::CliRun;

CliRun run(const std::string& args, const std::string& folder) { return wr::test::run_cli(args, folder); }

#ifdef WRINKLES_HAVE_VULKAN
// While it lives: the Vulkan validation layer on (any message fails the run), and in a sanitizer build
// leak checking off (lavapipe leaves 256 bytes from a module it unloaded); both restored after.
struct VulkanRunEnvironment {
  const char* asan = std::getenv("ASAN_OPTIONS");
  const std::string saved = asan ? asan : "";
  VulkanRunEnvironment() {
    setenv("WRINKLES_VULKAN_VALIDATION", "1", 1);
    setenv("ASAN_OPTIONS", "detect_leaks=0:abort_on_error=1", 1);
  }
  ~VulkanRunEnvironment() {
    unsetenv("WRINKLES_VULKAN_VALIDATION");
    if (asan)
      setenv("ASAN_OPTIONS", saved.c_str(), 1);
    else
      unsetenv("ASAN_OPTIONS");
  }
};
#endif

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream l(line);
    for (std::string c; std::getline(l, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

TEST(GltfCli, WeightsWritesOneRowPerVertexWithTheWorkedOutValues) {
  wr::test::TempFolder dir;
  const std::string file = wr::test::skinned_strip().write_gltf(dir.path.string(), "strip");
  const CliRun r = run("weights " + file + " --time 0.5", dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"node", "primitive", "vertex", "weight"}));
  const double expected[6] = {0, 0, -0.25, -0.25, -0.5, -0.5};  // see SkinnedStripStretchesAsWorkedOutOnPaper
  for (int v = 0; v < 6; ++v) {
    EXPECT_EQ(rows[size_t(v) + 1][0], "0");
    EXPECT_EQ(rows[size_t(v) + 1][1], "0");
    EXPECT_EQ(rows[size_t(v) + 1][2], std::to_string(v));
    EXPECT_NEAR(std::stod(rows[size_t(v) + 1][3]), expected[v], 1e-6);
  }
  // Animation by name and by index, --out written atomically, gains applied.
  ASSERT_EQ(run("weights " + file + " --animation lift --time 0.5 --gain-stretch 2 --out " + dir / "w.csv",
                dir.path.string())
                .code,
            0);
  std::ifstream in(dir / "w.csv");
  const auto doubled = parse_csv(std::string((std::istreambuf_iterator<char>(in)), {}));
  EXPECT_NEAR(std::stod(doubled[6][3]), -1.0, 1e-6);
  EXPECT_EQ(dir.temporaries(), 0u);
  EXPECT_EQ(run("weights " + file + " --animation 0 --time 0.5", dir.path.string()).out, r.out);
}

TEST(GltfCli, WeightsOfTheBlenderSleeveSmoothingModes) {
  wr::test::TempFolder dir;
  const std::string file = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  for (const char* mode : {"angle", "uniform", "none", "vertex-index"}) {
    const CliRun r = run("weights " + file + " --time 1.0417 --smoothing " + mode, dir.path.string());
    ASSERT_EQ(r.code, 0) << mode << ": " << r.err;
    EXPECT_EQ(parse_csv(r.out).size(), 673u) << mode;  // header + 672 vertices
  }
}

TEST(GltfCli, BadInputGivesOneLineAndNoOutput) {
  wr::test::TempFolder dir;
  const std::string file = wr::test::skinned_strip().write_gltf(dir.path.string(), "strip");
  // One line, and exit 2 for a bad command line, 1 for a bad input or output file.
  auto one_line = [](const CliRun& r, const std::string& needle, int code) {
    EXPECT_EQ(r.code, code) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  one_line(run("weights " + dir / "nope.glb", dir.path.string()), "nope.glb: cannot open", 1);
  one_line(run("weights " + file + " --animation dance", dir.path.string()),
           "no animation named or numbered 'dance'", 1);
  one_line(run("weights " + file + " --smoothing sideways", dir.path.string()), "--smoothing must be", 2);
  one_line(run("weights " + file + " --time soon", dir.path.string()), "--time must be a number", 2);
  one_line(run("weights " + file + " --bias-from-color q", dir.path.string()),
           "--bias-from-color must be r, g, b or a", 2);
  one_line(run("weights " + file + " --out " + dir / "missing/w.csv", dir.path.string()), "cannot write", 1);
  one_line(run("weights " + file + " --out " + dir / "w.png", dir.path.string()),
           "--out " + dir / "w.png" + ": the weights are CSV (the name must end in .csv)", 2);
  EXPECT_FALSE(std::filesystem::exists(dir.path / "w.png"));
  // Written: one line saying so (the strip: 6 vertices), and nothing else on standard output.
  const CliRun ok = run("weights " + file + " --out " + dir / "w.CSV", dir.path.string());
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(ok.out, "wrinkles weights: wrote " + dir / "w.CSV" + " (6 vertices)\n");
  one_line(run("inspect " + dir / "nope.gltf", dir.path.string()), "nope.gltf: cannot open", 1);
  EXPECT_EQ(dir.temporaries(), 0u);
}

#ifdef WRINKLES_HAVE_VULKAN
// `--device vulkan` deforms each mesh on the GPU (morph targets and skinning in double: lavapipe has
// shaderFloat64) and gives the CPU's CSV byte for byte on every Blender export: skin and shape keys
// (character), a skin with a UV seam (sleeve), an armature scaled 0.5 (sleeve_scaled), shape keys alone
// (squash), at two times each.
TEST(WeightsCli, VulkanDeformsOnTheGpuAndGivesTheCpusCsv) {
  wr::test::TempFolder dir;
  const VulkanRunEnvironment environment;
  for (const char* file : {"character.glb", "sleeve.glb", "sleeve_scaled.glb", "squash.glb"})
    for (const char* time : {"0.3", "1.04"}) {
      const std::string path = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/" + file;
      const CliRun cpu = run("weights " + path + " --time " + time, dir.path.string());
      const CliRun vulkan =
          run("weights " + path + " --time " + time + " --device vulkan", dir.path.string());
      ASSERT_EQ(cpu.code, 0) << cpu.err;
      ASSERT_EQ(vulkan.code, 0) << file << ": " << vulkan.err;
      EXPECT_EQ(vulkan.out, cpu.out) << file << " at " << time;
    }
}

// `--precision compact`: the CPU's, the Vulkan pipeline's and the GL compute path's CSVs are the same
// bytes, within 2e-4 of the exact CSV and not equal to it; with options beyond the talk or on another
// GL path it is refused before anything runs.
TEST(WeightsCli, CompactPrecisionGivesOneCsvOnEveryDeviceWithinTheBound) {
  wr::test::TempFolder dir;
  const VulkanRunEnvironment environment;
  const std::string path = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/character.glb --time 1.04";
  const CliRun exact = run("weights " + path, dir.path.string());
  const CliRun cpu = run("weights " + path + " --precision compact", dir.path.string());
  const CliRun vulkan = run("weights " + path + " --precision compact --device vulkan", dir.path.string());
  const CliRun gl = run("weights " + path + " --precision compact --device gl-compute", dir.path.string());
  ASSERT_EQ(exact.code, 0) << exact.err;
  ASSERT_EQ(cpu.code, 0) << cpu.err;
  ASSERT_EQ(vulkan.code, 0) << vulkan.err;
  ASSERT_EQ(gl.code, 0) << gl.err;
  EXPECT_EQ(vulkan.out, cpu.out);
  EXPECT_EQ(gl.out, cpu.out);
  EXPECT_NE(cpu.out, exact.out);
  const auto a = parse_csv(exact.out), b = parse_csv(cpu.out);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t k = 1; k < a.size(); ++k)
    worst = std::max(worst, std::fabs(std::stod(a[k][3]) - std::stod(b[k][3])));
  EXPECT_LT(worst, 2e-4);
  EXPECT_GT(worst, 0.0);
  for (const char* refused : {" --precision compact --iterations 2",
                              " --precision compact --device gl-geometry", " --precision half"}) {
    const CliRun r = run("weights " + path + refused + " --out " + dir / "no.csv", dir.path.string());
    EXPECT_EQ(r.code, 2) << refused;
    EXPECT_NE(r.err.find("--precision"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "no.csv"));
  }
}
#endif

// `wrinkles weights --device gl-*`: the GPU's per-vertex weights in the same CSV as the CPU's.
TEST(WeightsCli, GpuDevicesGiveTheCpuWeights) {
  wr::test::TempFolder dir;
  const std::string sleeve = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  const CliRun cpu = run("weights " + sleeve + " --time 1", dir.path.string());
  ASSERT_EQ(cpu.code, 0) << cpu.err;
  const auto expected = parse_csv(cpu.out);
#ifdef WRINKLES_HAVE_VULKAN
  // Vulkan (lavapipe, the validation layer on and silent): the CPU's CSV byte for byte.
  const CliRun vulkan = [&] {
    const VulkanRunEnvironment environment;
    return run("weights " + sleeve + " --time 1 --device vulkan", dir.path.string());
  }();
  ASSERT_EQ(vulkan.code, 0) << vulkan.err;
  EXPECT_EQ(vulkan.out, cpu.out);
#endif
  for (const char* device : {"gl-compute", "gl-geometry", "gl-texture"}) {
    const CliRun gpu = run("weights " + sleeve + " --time 1 --device " + device, dir.path.string());
    ASSERT_EQ(gpu.code, 0) << device << ": " << gpu.err;
    const auto rows = parse_csv(gpu.out);
    ASSERT_EQ(rows.size(), expected.size()) << device;
    ASSERT_EQ(rows[0], expected[0]);
    // compute and geometry: the GPU paths' tolerances; texture: a different smoothing, so only
    // close on average (tests/gl/texture_path_test.cpp shows where it differs).
    double sum = 0, worst = 0;
    for (size_t i = 1; i < rows.size(); ++i) {
      ASSERT_EQ(std::vector<std::string>(rows[i].begin(), rows[i].begin() + 3),
                std::vector<std::string>(expected[i].begin(), expected[i].begin() + 3));
      const double d = std::abs(std::stod(rows[i][3]) - std::stod(expected[i][3]));
      sum += d;
      worst = std::max(worst, d);
    }
    const std::string d = device;
    if (d == "gl-compute") {
      EXPECT_LE(worst, 1e-6);
    } else if (d == "gl-geometry") {
      EXPECT_LE(worst, 1e-5);
    } else {
      EXPECT_LT(sum / double(rows.size() - 1), 0.05);
    }
  }
  const CliRun bad = run("weights " + sleeve + " --device gpu", dir.path.string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--device must be cpu, gl-geometry, gl-compute, gl-texture or vulkan"),
            std::string::npos)
      << bad.err;
}

// The beyond-the-talk options on the strip worked out in WeightsWritesOneRowPerVertexWithTheWorkedOutValues
// (0, 0, -0.25, -0.25, -0.5, -0.5 at 0.5 s): power 0.5 gives minus the square roots; temporal
// smoothing simulated from 0 s at the step: taus far below the step follow the input (a = 1 -
// e^(-dt / tau) = 1), taus far above it keep the first frame's 0 (a ~ dt / tau = 2e-6 per step);
// both 0 is the plain output byte for byte.
TEST(WeightsCli, BeyondTheTalkOptionsOnTheWorkedOutStrip) {
  wr::test::TempFolder dir;
  const std::string file = wr::test::skinned_strip().write_gltf(dir.path.string(), "strip");
  const std::string at = "weights " + file + " --time 0.5 ";
  const double plain[6] = {0, 0, -0.25, -0.25, -0.5, -0.5};
  auto column = [&](const std::string& options, size_t c = 3) {
    const CliRun r = run(at + options, dir.path.string());
    EXPECT_EQ(r.code, 0) << options << ": " << r.err;
    std::vector<double> out;
    const auto rows = parse_csv(r.out);
    for (size_t i = 1; i < rows.size(); ++i) out.push_back(std::stod(rows[i].at(c)));
    return out;
  };
  const std::vector<double> power = column("--power 0.5");
  ASSERT_EQ(power.size(), 6u);
  for (size_t v = 0; v < 6; ++v) EXPECT_NEAR(power[v], -std::sqrt(-plain[v]), 1e-6) << v;
  const std::vector<double> fast =
      column("--temporal-attack 0.0001 --temporal-release 0.0001 --step 0.3");  // times 0, 0.3, 0.5
  const std::vector<double> slow = column("--temporal-attack 10000 --temporal-release 10000");
  for (size_t v = 0; v < 6; ++v) {
    EXPECT_NEAR(fast[v], plain[v], 1e-6) << v;
    EXPECT_NEAR(slow[v], 0.0, 1e-4) << v;
  }
  EXPECT_EQ(
      run(at + "--temporal-attack 0 --temporal-release 0 --iterations 0 --power 1", dir.path.string()).out,
      run(at, dir.path.string()).out);
  // The strip has no TEXCOORD_0: `directional` is a one-line error naming the file and node;
  // Blender's sleeve has them: two columns.
  const CliRun no_uv = run(at + "--measure directional", dir.path.string());
  EXPECT_EQ(no_uv.code, 1);
  EXPECT_EQ(no_uv.err,
            "wrinkles weights: " + file + ": nodes[0]: the directional measure needs TEXCOORD_0\n");
  const CliRun two = run("weights " + std::string(WRINKLES_SOURCE_DIR) +
                             "/assets/blender/sleeve.glb --time 1 --measure directional",
                         dir.path.string());
  ASSERT_EQ(two.code, 0) << two.err;
  const auto rows = parse_csv(two.out);
  EXPECT_EQ(rows.at(0), (std::vector<std::string>{"node", "primitive", "vertex", "weight_u", "weight_v"}));
  EXPECT_EQ(rows.size(), 673u);
  EXPECT_EQ(rows.at(1).size(), 5u);
  // The compute path runs them too, within 1e-5 of the CPU (tests/gl/weights_gpu_test.cpp has more).
  const std::string sleeve_at =
      "weights " + std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb --time 1 ";
  for (const char* options : {"--measure edge --iterations 2 --power 0.7",
                              "--iterations 1 --temporal-attack 0.1 --temporal-release 0.3",
                              "--measure directional --iterations 1"}) {
    const auto cpu = parse_csv(run(sleeve_at + options, dir.path.string()).out);
    const auto gpu = parse_csv(run(sleeve_at + options + " --device gl-compute", dir.path.string()).out);
    ASSERT_EQ(cpu.size(), 673u) << options;
    ASSERT_EQ(gpu.size(), cpu.size()) << options;
    double worst = 0, largest = 0;
    for (size_t i = 1; i < cpu.size(); ++i)
      for (size_t c = 3; c < cpu[i].size(); ++c)  // directional: both columns
        worst = std::max(worst, std::abs(std::stod(cpu[i][c]) - std::stod(gpu[i].at(c)))),
        largest = std::max(largest, std::abs(std::stod(cpu[i][c])));
    EXPECT_LE(worst, 1e-5) << options;
    EXPECT_GT(largest, 0.05) << options;
  }
  for (const auto& [options, message] :
       {std::pair{"--power -1", "--power must be a number in (0, 100], got '-1'"},
        {"--iterations 2.5", "--iterations must be a whole number in [0, 256], got '2.5'"},
        {"--temporal-release x", "--temporal-release must be a number in [0, 10000], got 'x'"},
        {"--step 0", "--step must be a number of seconds in [0.0001, 10], got '0'"},
        {"--measure edge --device gl-geometry",
         "run on the CPU core and the compute path (--device cpu, gl-compute or vulkan)"}}) {
    const CliRun bad = run(at + options, dir.path.string());
    EXPECT_EQ(bad.code, 2) << options;
    EXPECT_NE(bad.err.find(message), std::string::npos) << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << "one line: " << bad.err;
  }
}

}  // namespace
