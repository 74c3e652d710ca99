// `wrinkles composite` end to end: real PNG files in a temporary folder, the real binary.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "wrinkles/composite.h"
#include "wrinkles/io/png.h"

#include "../temp_folder.h"
#include "cli_run.h"

namespace {

namespace fs = std::filesystem;
using wr::io::Image;

struct CliRun {
  int code;
  std::string output;  // stdout and stderr together
};

CliRun run(const std::string& args) {
  const std::string command = std::string(WRINKLES_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  CliRun r{-1, ""};
  if (!pipe) return r;
  std::array<char, 512> buf;
  while (fgets(buf.data(), int(buf.size()), pipe)) r.output += buf.data();
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return r;
}

using Folder = wr::test::TempFolder;

Image image(uint32_t w, uint32_t h, uint32_t channels, unsigned seed) {
  Image img{w, h, channels, 8, std::vector<uint8_t>(size_t(w) * h * channels)};
  std::mt19937 rng(seed);
  for (uint8_t& b : img.pixels) b = uint8_t(rng());
  return img;
}

class CompositeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(wr::io::write_png(dir / "base.png", image(32, 16, 3, 1).view()).message, "");
    ASSERT_EQ(wr::io::write_png(dir / "stretch.png", image(32, 16, 3, 2).view()).message, "");
    ASSERT_EQ(wr::io::write_png(dir / "compress.png", image(16, 8, 3, 3).view()).message, "");
    ASSERT_EQ(wr::io::write_png(dir / "mask.png", image(8, 4, 4, 4).view()).message, "");
    ASSERT_EQ(wr::io::write_png(dir / "gray.png", image(8, 4, 1, 5).view()).message, "");
    maps = " --base " + dir / "base.png" + " --stretch " + dir / "stretch.png" + " --compress " +
           dir / "compress.png";
  }
  Folder dir;
  std::string maps;
};

TEST_F(CompositeCli, WritesTheBakedMap) {
  const CliRun r = run("composite" + maps + " --mask " + dir / "mask.png" +
                       " --weights 1,-0.5,0.25,0 --out " + dir / "out.png");
  ASSERT_EQ(r.code, 0) << r.output;
  Image out;
  ASSERT_EQ(wr::io::read_png(dir / "out.png", out).message, "");
  EXPECT_EQ(out.width, 32u);
  EXPECT_EQ(out.height, 16u);
  EXPECT_EQ(out.channels, 3u);
  EXPECT_EQ(dir.temporaries(), 0u);
  const CliRun r16 = run("composite" + maps + " --weights -0.7 --bits 16 --green directx --blend rnm --out " +
                         dir / "out16.png");
  ASSERT_EQ(r16.code, 0) << r16.output;
  ASSERT_EQ(wr::io::read_png(dir / "out16.png", out).message, "");
  EXPECT_EQ(out.bits, 16u);
}

TEST_F(CompositeCli, ZeroWeightsReproduceTheBaseFile) {
  ASSERT_EQ(
      run("composite" + maps + " --mask " + dir / "mask.png" + " --weights 0,0,0,0 --out " + dir / "same.png")
          .code,
      0);
  Image base, same;
  ASSERT_EQ(wr::io::read_png(dir / "base.png", base).message, "");
  ASSERT_EQ(wr::io::read_png(dir / "same.png", same).message, "");
  EXPECT_EQ(same.pixels, base.pixels);
}

// One line on stderr and the documented exit code: 2 for a bad command line, 1 for a bad input file.
void expect_one_line_error(const CliRun& r, const std::string& needle, int code) {
  EXPECT_EQ(r.code, code) << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_EQ(r.output.rfind("wrinkles composite: ", 0), 0u) << r.output;
}

TEST_F(CompositeCli, BadArgumentsGiveOneLineAndWriteNothing) {
  const std::string out = " --out " + dir / "never.png";
  expect_one_line_error(run("composite" + maps + " --weights 1.5" + out), "outside [-1, 1]", 2);
  expect_one_line_error(run("composite" + maps + " --weights 0.5,0.5" + out),
                        "without --mask there is one region", 2);
  expect_one_line_error(
      run("composite" + maps + " --mask " + dir / "mask.png" + " --weights 1,1,1,1,1" + out),
      "hold 1 to 4 regions", 2);
  expect_one_line_error(run("composite" + maps + " --mask " + dir / "gray.png" + " --weights 1,1" + out),
                        "needs channel g", 1);
  expect_one_line_error(run("composite" + maps + " --weights abc" + out), "--weights must be numbers", 2);
  expect_one_line_error(run("composite" + maps + " --weights 1 --blend overlay" + out), "--blend must be", 2);
  expect_one_line_error(run("composite" + maps + " --weights 1 --bits 12" + out), "--bits must be 8 or 16",
                        2);
  expect_one_line_error(run("composite --stretch x --compress y --weights 1" + out), "--base is required", 2);
  expect_one_line_error(run("composite" + maps + " --weights 1 --frobnicate 3" + out), "unknown option", 2);
  EXPECT_FALSE(fs::exists(dir / "never.png"));
}

TEST_F(CompositeCli, BadFilesGiveOneLineNamingTheFile) {
  const std::string out = " --out " + dir / "never.png";
  expect_one_line_error(run("composite --base " + dir / "nope.png" + " --stretch " + dir / "stretch.png" +
                            " --compress " + dir / "compress.png" + " --weights 1" + out),
                        dir / "nope.png" + ": cannot open", 1);
  std::ofstream(dir / "text.png") << "hello";
  expect_one_line_error(run("composite --base " + dir / "text.png" + " --stretch " + dir / "stretch.png" +
                            " --compress " + dir / "compress.png" + " --weights 1" + out),
                        dir / "text.png" + ": not a PNG or JPEG file", 1);
  // A truncated input.
  std::ifstream in(dir / "stretch.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir / "cut.png", std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  expect_one_line_error(run("composite --base " + dir / "base.png" + " --stretch " + dir / "cut.png" +
                            " --compress " + dir / "compress.png" + " --weights 1" + out),
                        dir / "cut.png" + ": ", 1);
  expect_one_line_error(run("composite --base " + dir / "gray.png" + " --stretch " + dir / "stretch.png" +
                            " --compress " + dir / "compress.png" + " --weights 1" + out),
                        "needs 2, 3 or 4 channels", 1);
  EXPECT_FALSE(fs::exists(dir / "never.png"));
  // An output folder that does not exist.
  expect_one_line_error(run("composite" + maps + " --weights 1 --out " + dir / "missing/out.png"),
                        "cannot write", 1);
  EXPECT_EQ(dir.temporaries(), 0u);
}

}  // namespace

// ---- --rig: a rig's maps and regions baked at a time ------------------------------------------------

namespace rig_bake {

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// A rig over the fixture's maps: region a (mask channel r) keyed 0 -> 1 over 2 s (linear), region b
// (channel g) a constant -0.6; the mesh is Blender's sleeve (the bake only needs it to exist and load).
std::string write_rig(const Folder& dir, const std::string& extra = "") {
  const std::string path = dir / "face.rig.json";
  std::ofstream(path) << R"({"version": 1, "mesh": {"file": ")" << WRINKLES_SOURCE_DIR
                      << R"(/assets/blender/sleeve.glb"},
    "base_normal_map": "base.png", "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"},
    "masks": ["mask.png"], )"
                      << extra << R"(
    "regions": [{"name": "a", "channel": "r", "weight": {"keys": [[0, 0], [2, 1]]}},
                {"name": "b", "channel": "g", "weight": -0.6}]})";
  return path;
}

}  // namespace rig_bake

TEST_F(CompositeCli, RigAtATimeIsTheCompositeOfItsWeightsThen) {
  const std::string rig = rig_bake::write_rig(dir);
  // At 0.5 s: a = 0.25 (a quarter of the way along its keys), b = -0.6, the other channels 0.
  ASSERT_EQ(run("composite --rig " + rig + " --time 0.5 --out " + dir / "rig.png").code, 0);
  ASSERT_EQ(run("composite" + maps + " --mask " + dir / "mask.png" + " --weights 0.25,-0.6,0,0 --out " +
                dir / "flags.png")
                .code,
            0);
  EXPECT_EQ(rig_bake::bytes_of(dir / "rig.png"), rig_bake::bytes_of(dir / "flags.png"));
  // --top-k 1 keeps b (|-0.6| > 0.25): a weighs 0.
  ASSERT_EQ(run("composite --rig " + rig + " --time 0.5 --top-k 1 --out " + dir / "top.png").code, 0);
  ASSERT_EQ(run("composite" + maps + " --mask " + dir / "mask.png" + " --weights 0,-0.6,0,0 --out " +
                dir / "b_only.png")
                .code,
            0);
  EXPECT_EQ(rig_bake::bytes_of(dir / "top.png"), rig_bake::bytes_of(dir / "b_only.png"));
  EXPECT_NE(rig_bake::bytes_of(dir / "top.png"), rig_bake::bytes_of(dir / "rig.png"));
  // The rig's own top_k does the same.
  const std::string rig1 = rig_bake::write_rig(dir, R"("top_k": 1,)");
  ASSERT_EQ(run("composite --rig " + rig1 + " --time 0.5 --out " + dir / "top_rig.png").code, 0);
  EXPECT_EQ(rig_bake::bytes_of(dir / "top_rig.png"), rig_bake::bytes_of(dir / "b_only.png"));
}

TEST_F(CompositeCli, RigFramesAreTheBakesAtEachFrameTime) {
  const std::string rig = rig_bake::write_rig(dir);
  const CliRun r = run("composite --rig " + rig + " --frames 1:3 --fps 2 --out " + dir / "frames/");
  ASSERT_EQ(r.code, 0) << r.output;
  for (int f = 1; f <= 3; ++f) {
    const std::string one = (dir.path / ("at" + std::to_string(f) + ".png")).string();
    ASSERT_EQ(run("composite --rig " + rig + " --time " + std::to_string(f / 2.0) + " --out " + one).code, 0);
    char name[32];
    std::snprintf(name, sizeof name, "frames/frame_%04d.png", f);
    EXPECT_EQ(rig_bake::bytes_of(dir / name), rig_bake::bytes_of(one)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "frames/frame_0000.png"));
}

TEST_F(CompositeCli, InterruptedRigFramesKeepTheirCompleteFramesAndStaleTemporariesGo) {
  // A stale temporary of a killed run (its pid is not running: pid 2^22 + 1 is above the largest
  // pid_max Linux allows, 2^22) is cleared; one of a running process (this test's own pid) is left alone.
  // Interrupted once the third frame is there: exit 130, one line saying how many frames it wrote,
  // each a whole PNG, and no temporary of its own left.
  const std::string rig = rig_bake::write_rig(dir);
  fs::create_directories(dir.path / "frames");
  const std::string stale = dir / "frames/frame_0036.png.tmp-4194305-36",
                    live = dir / ("frames/frame_0037.png.tmp-" + std::to_string(getpid()) + "-1").c_str();
  std::ofstream(stale) << "partial";
  std::ofstream(live) << "someone else's";
  const wr::test::Background run(std::string(WRINKLES_CLI) + " composite --rig " + rig +
                                 " --frames 0:99999 --out " + dir / "frames/" + " 2>" + dir / "err.txt");
  ASSERT_TRUE(run.wait_for(dir.path / "frames" / "frame_0002.png"));
  EXPECT_EQ(run.stop(SIGINT), 130);
  std::ifstream in(dir / "err.txt");
  const std::string err((std::istreambuf_iterator<char>(in)), {});
  size_t written = 0;
  ASSERT_EQ(std::sscanf(err.c_str(), "wrinkles composite: interrupted after %zu of 100000 frames", &written),
            1)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  fs::remove(live);
  size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(dir.path / "frames")) {
    ASSERT_EQ(e.path().extension(), ".png") << e.path();
    Image img;
    ASSERT_EQ(wr::io::read_png(e.path().string(), img).message, "") << e.path();
    ++pngs;
  }
  EXPECT_EQ(pngs, written);
}

TEST_F(CompositeCli, RigCommandLinesThatCannotWorkExitTwo) {
  const std::string rig = rig_bake::write_rig(dir);
  const std::string out = " --out " + dir / "never.png";
  expect_one_line_error(run("composite --rig " + rig + out), "--rig needs --time T or --frames A:B", 2);
  expect_one_line_error(run("composite --rig " + rig + " --time 1 --frames 0:3" + out),
                        "give --time or --frames, not both", 2);
  expect_one_line_error(run("composite --rig " + rig + " --time 1 --weights 0.5" + out),
                        "--rig takes its maps", 2);
  expect_one_line_error(run("composite --rig " + rig + " --time 1 --top-k -1" + out),
                        "--top-k must be a whole number", 2);
  expect_one_line_error(run("composite --rig " + rig + " --frames 0:3 --out " + dir / "frames.png"),
                        "names an image", 2);
  expect_one_line_error(run("composite" + maps + " --weights 1 --time 2" + out), "go with --rig", 2);
  expect_one_line_error(run("composite --rig " + dir / "nothere.json --time 1" + out),
                        "nothere.json: cannot open", 1);
  EXPECT_FALSE(fs::exists(dir / "never.png"));
}

TEST_F(CompositeCli, KMapRigBakesAllItsMaps) {
  // Three maps (MetaHuman's form): region x (r) weighs 0.5 on map a and 0.25 on c, region y (g) 1 on
  // b. Expected: wr::composite on the same decoded images with those map weights, mask slots 0 and 1.
  const std::string path = dir / "k.rig.json";
  std::ofstream(path) << R"({"version": 1, "mesh": {"file": ")" << WRINKLES_SOURCE_DIR
                      << R"(/assets/blender/sleeve.glb"},
    "base_normal_map": "base.png", "masks": ["mask.png"], "blend": "rnm",
    "maps": [{"name": "a", "file": "stretch.png"}, {"name": "b", "file": "compress.png"}, {"name": "c", "file": "base.png"}],
    "regions": [{"name": "x", "channel": "r", "weights": {"a": 0.5, "c": 0.25}}, {"name": "y", "channel": "g", "weights": {"b": 1}}]})";
  ASSERT_EQ(run("composite --rig " + path + " --time 0 --out " + dir / "k.png").code, 0);
  Image base, a, b, mask, got;
  for (auto [name, img] :
       {std::pair{"base.png", &base}, {"stretch.png", &a}, {"compress.png", &b}, {"mask.png", &mask}})
    ASSERT_TRUE(wr::io::read_png(dir / name, *img));
  const wr::ImageView k_maps[3] = {a.view(), b.view(), base.view()};
  const wr::ImageView masks[1] = {mask.view()};
  const float weights[4 * 3] = {0.5f, 0, 0.25f, 0, 1, 0, 0, 0, 0, 0, 0, 0};
  Image expected{base.width, base.height, 3, 8, std::vector<uint8_t>(size_t(base.width) * base.height * 3)};
  const wr::CompositeDesc desc{base.view(), k_maps, masks, weights, wr::Blend::rnm};
  const wr::OutputImage target{expected.pixels.data(), expected.width, expected.height, 3, 8, 0};
  ASSERT_TRUE(wr::validate(desc, target));
  wr::composite(target, desc);
  ASSERT_TRUE(wr::io::read_png(dir / "k.png", got));
  EXPECT_EQ(got.pixels, expected.pixels);
}

TEST_F(CompositeCli, RigColourAndOcclusionLayersFollowTheInfluences) {
  // One region over everything (a mask whose r is 255), weight +0.5: compress influence 0.5, stretch
  // 0. Colour: base (100, 150, 200), the compress map's variant (200, 50, 0): base + 0.5 (variant -
  // base) = (150, 100, 100) everywhere. Occlusion: base 200, only the stretch map has a variant (0),
  // and stretch has no influence: 200 everywhere.
  auto uniform = [&](const char* name, uint32_t channels, std::vector<uint8_t> texel) {
    Image img{8, 4, channels, 8, {}};
    for (int i = 0; i < 32; ++i) img.pixels.insert(img.pixels.end(), texel.begin(), texel.end());
    ASSERT_TRUE(wr::io::write_png(dir / name, img.view()));
  };
  uniform("everywhere.png", 4, {255, 0, 0, 0});
  uniform("base_color.png", 3, {100, 150, 200});
  uniform("compress_color.png", 3, {200, 50, 0});
  uniform("base_occlusion.png", 1, {200});
  uniform("stretch_occlusion.png", 1, {0});
  const std::string rig = dir / "layers.rig.json";
  std::ofstream(rig) << R"({"version": 1, "mesh": {"file": ")" << WRINKLES_SOURCE_DIR
                     << R"(/assets/blender/sleeve.glb"},
    "base_normal_map": "base.png", "base_color": "base_color.png", "base_occlusion": "base_occlusion.png",
    "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"},
    "color_maps": {"compress": "compress_color.png"}, "occlusion_maps": {"stretch": "stretch_occlusion.png"},
    "masks": ["everywhere.png"], "regions": [{"name": "all", "weight": 0.5}]})";
  const CliRun r = run("composite --rig " + rig + " --time 0 --out " + dir / "n.png" + " --color-out " +
                       dir / "c.png" + " --occlusion-out " + dir / "o.png");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(
      r.output.find("wrote " + dir / "n.png" + " and " + dir / "c.png" + " and " + dir / "o.png" + " ("),
      std::string::npos)
      << r.output;
  Image color, occlusion;
  ASSERT_TRUE(wr::io::read_png(dir / "c.png", color));
  ASSERT_TRUE(wr::io::read_png(dir / "o.png", occlusion));
  ASSERT_EQ(color.channels, 3u);
  for (size_t t = 0; t < 32; ++t) {
    EXPECT_EQ((std::vector<uint8_t>(color.pixels.begin() + 3 * t, color.pixels.begin() + 3 * t + 3)),
              (std::vector<uint8_t>{150, 100, 100}))
        << t;
    EXPECT_EQ(occlusion.pixels[t], 200) << t;
  }
  // A rig without base_color cannot bake colour; the flags need --time.
  expect_one_line_error(run("composite --rig " + rig_bake::write_rig(dir) + " --time 0 --out " +
                            dir / "n2.png" + " --color-out " + dir / "c2.png"),
                        "--color-out needs base_color in the rig", 1);
  expect_one_line_error(
      run("composite --rig " + rig + " --frames 0:1 --out " + dir / "f/" + " --color-out " + dir / "c3.png"),
      "--color-out and --occlusion-out go with --time", 2);
}

TEST_F(CompositeCli, RigWithMoreRegionsThanTheRendererShadesBakesThemAll) {
  // 17 regions over five masks (the renderer shades 16); only the 17th (mask 4, channel r) weighs.
  std::string regions;
  for (int r = 0; r < 17; ++r)
    regions += std::string(r ? ", " : "") + R"({"name": "r)" + std::to_string(r) + R"(", "weight": )" +
               (r == 16 ? "0.7" : "0") + "}";
  const std::string path = dir / "wide.rig.json";
  std::ofstream(path) << R"({"version": 1, "mesh": {"file": ")" << WRINKLES_SOURCE_DIR
                      << R"(/assets/blender/sleeve.glb"},
    "base_normal_map": "base.png", "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"},
    "masks": ["mask.png", "mask.png", "mask.png", "mask.png", "mask.png"], "regions": [)"
                      << regions << "]}";
  const CliRun r = run("composite --rig " + path + " --time 0 --out " + dir / "wide.png");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string mask = " --mask " + dir / "mask.png";
  ASSERT_EQ(run("composite" + maps + mask + mask + mask + mask + mask +
                " --weights 0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0.7 --out " + dir / "flags17.png")
                .code,
            0);
  EXPECT_EQ(rig_bake::bytes_of(dir / "wide.png"), rig_bake::bytes_of(dir / "flags17.png"));
}

TEST_F(CompositeCli, ARigNamingOneImageManyTimesDecodesItOnceWithinTheBudget) {
  // 2,003 masks naming one 1024 x 1024 RGBA PNG of zeros (4 MiB decoded, a few KiB on disk): each use
  // counts against the 4 GiB a rig's images may decode to in all, so the rig is refused with one line
  // when the budget is passed (once after 51 s and 1.6 GB, decoding the file 2,003 times); 100 uses
  // load and bake.
  Image zeros{1024, 1024, 4, 8, std::vector<uint8_t>(size_t(1024) * 1024 * 4, 0)};
  ASSERT_EQ(wr::io::write_png(dir / "zeros.png", zeros.view()).message, "");
  auto rig_with = [&](int masks) {
    std::string list;
    for (int m = 0; m < masks; ++m) list += std::string(m ? ", " : "") + "\"zeros.png\"";
    const std::string path = dir / ("many" + std::to_string(masks) + ".rig.json").c_str();
    std::ofstream(path) << R"({"version": 1, "mesh": {"file": ")" << WRINKLES_SOURCE_DIR
                        << R"(/assets/blender/sleeve.glb"},
      "base_normal_map": "base.png", "wrinkle_maps": {"stretch": "stretch.png", "compress": "compress.png"},
      "masks": [)" << list
                        << R"(], "regions": [{"name": "a", "channel": "r", "weight": 0.5}]})";
    return path;
  };
  const CliRun many = run("composite --rig " + rig_with(2003) + " --time 0 --out " + dir / "many.png");
  EXPECT_EQ(many.code, 1) << many.output;
  EXPECT_NE(many.output.find("zeros.png: the rig's images decode to more than 4 GiB in all"),
            std::string::npos)
      << many.output;
  EXPECT_EQ(std::count(many.output.begin(), many.output.end(), '\n'), 1) << many.output;
  const CliRun some = run("composite --rig " + rig_with(100) + " --time 0 --out " + dir / "some.png");
  EXPECT_EQ(some.code, 0) << some.output;
}
