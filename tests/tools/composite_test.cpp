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

#include "wrinkles/io/png.h"

#include "../temp_folder.h"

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
    maps = " --base " + dir / "base.png" + " --stretch " + dir / "stretch.png" + " --compress " + dir / "compress.png";
  }
  Folder dir;
  std::string maps;
};

TEST_F(CompositeCli, WritesTheBakedMap) {
  const CliRun r = run("composite" + maps + " --mask " + dir / "mask.png" + " --weights 1,-0.5,0.25,0 --out " + dir / "out.png");
  ASSERT_EQ(r.code, 0) << r.output;
  Image out;
  ASSERT_EQ(wr::io::read_png(dir / "out.png", out).message, "");
  EXPECT_EQ(out.width, 32u);
  EXPECT_EQ(out.height, 16u);
  EXPECT_EQ(out.channels, 3u);
  EXPECT_EQ(dir.temporaries(), 0u);
  const CliRun r16 = run("composite" + maps + " --weights -0.7 --bits 16 --green directx --blend rnm --out " + dir / "out16.png");
  ASSERT_EQ(r16.code, 0) << r16.output;
  ASSERT_EQ(wr::io::read_png(dir / "out16.png", out).message, "");
  EXPECT_EQ(out.bits, 16u);
}

TEST_F(CompositeCli, ZeroWeightsReproduceTheBaseFile) {
  ASSERT_EQ(run("composite" + maps + " --mask " + dir / "mask.png" + " --weights 0,0,0,0 --out " + dir / "same.png").code, 0);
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
  expect_one_line_error(run("composite" + maps + " --weights 0.5,0.5" + out), "without --mask there is one region", 2);
  expect_one_line_error(run("composite" + maps + " --mask " + dir / "mask.png" + " --weights 1,1,1,1,1" + out), "hold 1 to 4 regions", 2);
  expect_one_line_error(run("composite" + maps + " --mask " + dir / "gray.png" + " --weights 1,1" + out), "needs channel g", 1);
  expect_one_line_error(run("composite" + maps + " --weights abc" + out), "--weights must be numbers", 2);
  expect_one_line_error(run("composite" + maps + " --weights 1 --blend overlay" + out), "--blend must be", 2);
  expect_one_line_error(run("composite" + maps + " --weights 1 --bits 12" + out), "--bits must be 8 or 16", 2);
  expect_one_line_error(run("composite --stretch x --compress y --weights 1" + out), "--base is required", 2);
  expect_one_line_error(run("composite" + maps + " --weights 1 --frobnicate 3" + out), "unknown option", 2);
  EXPECT_FALSE(fs::exists(dir / "never.png"));
}

TEST_F(CompositeCli, BadFilesGiveOneLineNamingTheFile) {
  const std::string out = " --out " + dir / "never.png";
  expect_one_line_error(run("composite --base " + dir / "nope.png" + " --stretch " + dir / "stretch.png" + " --compress " +
                            dir / "compress.png" + " --weights 1" + out),
                        dir / "nope.png" + ": cannot open", 1);
  std::ofstream(dir / "text.png") << "hello";
  expect_one_line_error(run("composite --base " + dir / "text.png" + " --stretch " + dir / "stretch.png" + " --compress " +
                            dir / "compress.png" + " --weights 1" + out),
                        dir / "text.png" + ": not a PNG or JPEG file", 1);
  // A truncated input.
  std::ifstream in(dir / "stretch.png", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir / "cut.png", std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  expect_one_line_error(run("composite --base " + dir / "base.png" + " --stretch " + dir / "cut.png" + " --compress " +
                            dir / "compress.png" + " --weights 1" + out),
                        dir / "cut.png" + ": ", 1);
  expect_one_line_error(run("composite --base " + dir / "gray.png" + " --stretch " + dir / "stretch.png" + " --compress " +
                            dir / "compress.png" + " --weights 1" + out),
                        "needs 2, 3 or 4 channels", 1);
  EXPECT_FALSE(fs::exists(dir / "never.png"));
  // An output folder that does not exist.
  expect_one_line_error(run("composite" + maps + " --weights 1 --out " + dir / "missing/out.png"), "cannot write", 1);
  EXPECT_EQ(dir.temporaries(), 0u);
}

}  // namespace
