// `wrinkles render` (tools/render.cpp) end to end: one image or a folder of frames of the size asked
// for, and bad input as one line with nothing written.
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

#include "wrinkles/io/png.h"
#include <string>

#include "../io/gltf_builder.h"
#include "../temp_folder.h"
#include "cli_run.h"
#include "../../tools/demo_scenes.h"

namespace {

using wr::test::CliRun;

CliRun run(const std::string& args, const std::string& folder) { return wr::test::run_cli(args, folder); }

// PNG size and signature straight from the file's IHDR chunk (bytes 16..23, big-endian).
std::pair<uint32_t, uint32_t> png_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), 24);
  if (!in || h[1] != 'P' || h[2] != 'N' || h[3] != 'G') return {0, 0};
  auto be = [&](int o) {
    return uint32_t(h[o]) << 24 | uint32_t(h[o + 1]) << 16 | uint32_t(h[o + 2]) << 8 | h[o + 3];
  };
  return {be(16), be(20)};
}

TEST(RenderCli, WritesOneImageOrAFolderOfFramesOfTheRequestedSize) {
  wr::test::TempFolder dir;
  const std::string sleeve = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  const std::string one = (dir.path / "one.png").string();
  for (const char* path : {"geometry", "compute", "texture"}) {
    const CliRun r = run("render " + sleeve + " --time 1 --size 96x64 --samples 1 --view weights --path " +
                             std::string(path) + " --out " + one,
                         dir.path.string());
    ASSERT_EQ(r.code, 0) << path << ": " << r.err;
    EXPECT_EQ(png_size(one), std::make_pair(96u, 64u)) << path;
  }
  const std::string frames = (dir.path / "frames").string();
  const CliRun r =
      run("render " + sleeve + " --frames 3:5 --fps 8 --size 40x30 --out " + frames, dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"frame_0003.png", "frame_0004.png", "frame_0005.png"})
    EXPECT_EQ(png_size(frames + "/" + f), std::make_pair(40u, 30u)) << f;
  EXPECT_FALSE(std::filesystem::exists(frames + "/frame_0002.png"));
  // Nothing but the frames: no temporary files left behind.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(frames), {}), 3);
}

TEST(RenderCli, BadInputGivesOneLineAndWritesNothing) {
  wr::test::TempFolder dir;
  const std::string out = (dir.path / "x.png").string();
  const std::string sleeve = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  struct Case {
    std::string args, message;
    int code;
  } cases[] = {
      {(dir.path / "missing.glb").string() + " --out " + out, "missing.glb", 1},
      {sleeve + " --size 0x10 --out " + out, "--size must be WxH", 2},
      {sleeve + " --size 4294967312x16 --out " + out, "--size must be WxH", 2},  // once wrapped to 16x16
      {sleeve + " --size 64x64x --out " + out, "--size must be WxH", 2},
      {sleeve + " --frames 4294967306:4294967307 --out " + (dir.path / "frames").string(),
       "--frames must be A:B", 2},  // once frames 10 and 11
      {sleeve + " --frames -1:2 --out " + (dir.path / "frames").string(), "--frames must be A:B", 2},
      {sleeve + " --frames 0:200000 --out " + (dir.path / "frames").string(),
       "--frames 0:200000 asks for 200001 frames; at most 100001 (B <= A + 100000)",
       2},  // the count, not the syntax
      {sleeve + " --path raytrace --out " + out, "--path must be geometry, compute or texture", 2},
      {sleeve + " --animation nope --out " + out, "no animation named or numbered 'nope'", 1},
      {sleeve + " --time 1 --frames 0:2 --out " + out, "give --time or --frames, not both", 2},
      {sleeve, "--out is required", 2},
      {sleeve + " --out " + (dir.path / "no" / "such" / "x.png").string(), "x.png", 1},
  };
  for (const Case& c : cases) {
    const CliRun r = run("render " + c.args, dir.path.string());
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
  }
}

}  // namespace

namespace {

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

TEST(RenderCli, TopKDropsTheWeakerRegions) {
  // The demo face at 3 s (the lemon face): several regions are active, so keeping one changes the
  // image, and keeping as many as there are changes nothing.
  wr::test::TempFolder dir;
  wr::tools::DemoAssets assets;
  std::vector<std::string> written;
  ASSERT_EQ(wr::tools::write_demo_assets(dir.path.string(), assets, written), "");
  const std::string base = "render " + assets.face_rig + " --time 3 --size 96x64 --no-dynamic --out ";
  ASSERT_EQ(run(base + (dir.path / "all.png").string(), dir.path.string()).code, 0);
  ASSERT_EQ(run(base + (dir.path / "five.png").string() + " --top-k 5", dir.path.string()).code,
            0);  // its five regions
  ASSERT_EQ(run(base + (dir.path / "one.png").string() + " --top-k 1", dir.path.string()).code, 0);
  EXPECT_EQ(file_bytes((dir.path / "five.png").string()), file_bytes((dir.path / "all.png").string()));
  EXPECT_NE(file_bytes((dir.path / "one.png").string()), file_bytes((dir.path / "all.png").string()));
  const CliRun bad = run(base + (dir.path / "x.png").string() + " --top-k many", dir.path.string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--top-k must be a whole number"), std::string::npos) << bad.err;
}

// The beyond-the-talk options on `render` (the compute path): the edge measure changes the weights view; with
// temporal smoothing of a huge attack the weights stay near the rest frame's 0 (the white of the heat
// map), simulated from 0 s; the other paths say they cannot.
TEST(RenderCli, BeyondTheTalkOptionsRunOnTheComputePath) {
  wr::test::TempFolder dir;
  const std::string base =
      "render " + std::string(WRINKLES_SOURCE_DIR) +
      "/assets/blender/sleeve.glb --time 1 --size 96x64 --view weights --no-legend --out ";
  for (const char* name : {"plain.png", "edge.png", "slow.png"}) {
    const std::string options = std::string(name) == "edge.png"   ? " --measure edge"
                                : std::string(name) == "slow.png" ? " --temporal-attack 1000"
                                                                  : "";
    const CliRun r = run(base + (dir.path / name).string() + options, dir.path.string());
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
  }
  EXPECT_NE(file_bytes((dir.path / "edge.png").string()), file_bytes((dir.path / "plain.png").string()));
  wr::io::Image slow, plain;
  ASSERT_TRUE(wr::io::read_png((dir.path / "slow.png").string(), slow).ok());
  ASSERT_TRUE(wr::io::read_png((dir.path / "plain.png").string(), plain).ok());
  // The heat map's most saturated pixel: far from white in the plain frame, near white when smoothed.
  auto saturation = [](const wr::io::Image& im) {
    int most = 0;
    for (size_t i = 0; i < im.pixels.size(); i += 4)
      most = std::max(most, std::max({im.pixels[i], im.pixels[i + 1], im.pixels[i + 2]}) -
                                std::min({im.pixels[i], im.pixels[i + 1], im.pixels[i + 2]}));
    return most;
  };
  EXPECT_GT(saturation(plain), 60);
  EXPECT_LT(saturation(slow), 12);
  for (const auto& [options, message] :
       {std::pair{" --iterations 2 --path geometry", "run on the compute path (--path compute)"},
        {" --measure directional --path texture", "run on the compute path (--path compute)"},
        {" --power -2", "--power must be a number in (0, 100]"}}) {
    const CliRun bad = run(base + (dir.path / "x.png").string() + options, dir.path.string());
    EXPECT_EQ(bad.code, 2) << options;
    EXPECT_NE(bad.err.find(message), std::string::npos) << bad.err;
  }
}

}  // namespace
