// `wrinkles demo`: its scenes (loaded back from the files it writes, as a user would) and the command
// end to end, including a failing write and an interrupted run, which must leave nothing behind.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "../../tools/demo_scenes.h"
#include "../temp_folder.h"
#include "cli_run.h"
#include "wrinkles/blend.h"
#include "wrinkles/composite.h"
#include "character.h"
#include "wrinkles/io/png.h"
#include "wrinkles/normal_map.h"
#include "wrinkles/procedural.h"
#include "wrinkles/weights.h"

extern char** environ;

namespace wr::tools {
namespace {

namespace fs = std::filesystem;

// ---- the command ----------------------------------------------------------------------------------

struct DemoRun {
  int code = -1;
  std::string out, err;
};

// Runs the tool with `args`; `prepare` (a shell snippet) runs first in the same shell (ulimit...).
DemoRun run_demo(const std::string& args, const fs::path& folder, const std::string& prepare = "") {
  const std::string out = (folder / "stdout.txt").string(), err = (folder / "stderr.txt").string();
  const std::string command =
      prepare + " exec " + std::string(WRINKLES_CLI) + " demo " + args + " >" + out + " 2>" + err;
  DemoRun r;
  const int status = std::system(("bash -c '" + command + "'").c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  std::ifstream e(err), o(out);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  r.out.assign(std::istreambuf_iterator<char>(o), {});
  return r;
}

// The contact sheet shows the talk's seam artefact at sheet size: its last sleeve panel draws
// vertex-index minus angle weights (x50) around the seam, which must hold both signs (the two sides
// of the seam tear apart) on a thin line: far fewer coloured pixels than the weights panel beside it,
// where the whole inner and outer elbow are coloured.
TEST(DemoCli, ContactSheetShowsTheSeamTear) {
  wr::test::TempFolder dir;
  const fs::path out = dir.path / "demo";
  const DemoRun r = run_demo("--out " + out.string() + " --size 320x180 --frames 1", dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  io::Image sheet;
  ASSERT_TRUE(io::read_png((out / "contact-sheet.png").string(), sheet));
  const uint32_t pw = 160, ph = 90, band = 26, title = 34;
  ASSERT_EQ(sheet.width, 7 * pw);
  auto count = [&](uint32_t column, size_t& red, size_t& blue) {
    red = blue = 0;
    for (uint32_t y = title + band; y < title + band + ph; ++y)
      for (uint32_t x = column * pw; x < (column + 1) * pw; ++x) {
        const uint8_t* p = &sheet.pixels[(size_t(y) * sheet.width + x) * sheet.channels];
        red += p[0] > p[1] + 60 && p[0] > p[2] + 60;
        blue += p[2] > p[0] + 60;
      }
  };
  size_t tear_red, tear_blue, weights_red, weights_blue;
  count(6, tear_red, tear_blue);
  count(5, weights_red, weights_blue);
  EXPECT_GT(tear_red, 3u);
  EXPECT_GT(tear_blue, 3u);
  EXPECT_LT(tear_red + tear_blue, (weights_red + weights_blue) / 2);
}

TEST(DemoCli, WritesEverythingItPromises) {
  wr::test::TempFolder dir;
  const fs::path out = dir.path / "demo";
  const DemoRun r = run_demo("--out " + out.string() + " --size 64x48 --frames 3", dir.path);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"contact-sheet.png",
                        "beyond-the-talk.png",
                        "sleeve/frame_0000.png",
                        "sleeve/frame_0002.png",
                        "face/frame_0000.png",
                        "face/frame_0002.png",
                        "assets/sleeve.glb",
                        "assets/sleeve.rig.json",
                        "assets/sleeve_base.png",
                        "assets/sleeve_stretch.png",
                        "assets/sleeve_compress.png",
                        "assets/sleeve_compress_u.png",
                        "assets/face.glb",
                        "assets/face.rig.json",
                        "assets/face_base.png",
                        "assets/face_stretch.png",
                        "assets/face_compress.png",
                        "assets/face_squint.png",
                        "assets/face_regions.png",
                        "assets/face_regions_1.png",
                        "assets/face_color.png",
                        "assets/face_compress_color.png",
                        "assets/face_occlusion.png",
                        "assets/face_compress_occlusion.png"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "sleeve/frame_0003.png"));
  if (std::system("command -v ffmpeg >/dev/null 2>&1") == 0) {
    EXPECT_GT(fs::file_size(out / "sleeve.mp4"), 0u);
    EXPECT_GT(fs::file_size(out / "face.mp4"), 0u);
    // The summary names the videos where they are, not where the run staged them.
    EXPECT_NE(r.out.find("  " + (out / "sleeve.mp4").string() + "\n"), std::string::npos) << r.out;
  }
  EXPECT_EQ(r.out.find(".wrinkles-tmp-"), std::string::npos) << r.out;
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  // The exported scenes render again with `wrinkles render`.
  const std::string png = (dir.path / "lemon.png").string();
  const std::string render = std::string(WRINKLES_CLI) + " render " +
                             (out / "assets/face.rig.json").string() + " --time 3 --size 48x48 --out " + png +
                             " 2>/dev/null";
  EXPECT_EQ(std::system(render.c_str()), 0);
  EXPECT_TRUE(fs::is_regular_file(png));
}

TEST(DemoCli, UnwritableOutputFolderIsOneClearLine) {
  wr::test::TempFolder dir;
  std::ofstream(dir.path / "file") << "x";
  const DemoRun r =
      run_demo("--out " + (dir.path / "file" / "demo").string() + " --size 32x32 --frames 1", dir.path);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("cannot create the folder"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(DemoCli, AFailingWriteLeavesNothingBehind) {
  wr::test::TempFolder dir;
  const fs::path out = dir.path / "demo";
  // A file size limit of 32 KiB (`ulimit -f 64`: sh counts 512-byte blocks): the first large PNG
  // fails with EFBIG (SIGXFSZ ignored), as on a full disk.
  const DemoRun r = run_demo("--out " + out.string() + " --size 64x48 --frames 2", dir.path,
                             "trap \"\" XFSZ; ulimit -f 64;");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find(std::strerror(EFBIG)), std::string::npos)
      << r.err;  // the C library's words, in its locale
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "the demo removes what it created";
}

// The demo started in the background; under AddressSanitizer, LeakSanitizer's final check of an
// interrupted run crashed (signal 11 in its tracer) when the test spawned it: LSAN_OPTIONS=verbosity=1
// showed it walking a garbage dynamic-TLS entry that GCC 12's __tls_get_addr interceptor recorded.
// intercept_tls_get_addr=0 turns that interceptor off for this child; leak checking stays on.
wr::test::Background start_demo(const std::string& args, const fs::path& err) {
  return wr::test::Background("env ASAN_OPTIONS=\"${ASAN_OPTIONS}:intercept_tls_get_addr=0\" " +
                              std::string(WRINKLES_CLI) + " demo " + args + " >/dev/null 2>" + err.string());
}

// Interrupts a demo into `out` once its staging folder (out's sibling) holds the sleeve's tenth frame;
// returns the exit code, and the message in `message`.
int interrupt_demo(const fs::path& out, const fs::path& err, std::string& message) {
  const wr::test::Background run = start_demo("--out " + out.string() + " --size 32x24 --frames 4000", err);
  const fs::path staging = out.string() + ".wrinkles-tmp-" + std::to_string(run.pid);
  EXPECT_TRUE(run.wait_for(staging / "sleeve" / "frame_0010.png"));
  const int code = run.stop(SIGINT);
  std::ifstream in(err);
  message.assign(std::istreambuf_iterator<char>(in), {});
  EXPECT_FALSE(fs::exists(staging)) << "the staging folder is removed";
  return code;
}

TEST(DemoCli, AnInterruptedRunLeavesNothingBehind) {
  wr::test::TempFolder dir;
  const fs::path out = dir.path / "demo";
  std::string message;
  EXPECT_EQ(interrupt_demo(out, dir.path / "stderr.txt", message), 130) << message;
  EXPECT_NE(message.find("interrupted"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(out));
}

// Every file under `root` (relative path -> bytes).
std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) {
      std::ifstream in(e.path(), std::ios::binary);
      files[fs::relative(e.path(), root).string()].assign(std::istreambuf_iterator<char>(in), {});
    }
  return files;
}

TEST(DemoCli, AnEarlierDemoSurvivesAFailedOrInterruptedRunAndIsReplacedByACompleteOne) {
  // A complete demo, plus a file of the user's in the folder; then a second run into the same folder
  // that fails (a 32 KiB file size limit, as on a full disk) and one that is interrupted: the folder
  // is byte for byte what it was, and each says so. A third, complete run replaces the demo's files
  // and keeps the user's.
  wr::test::TempFolder dir;
  const fs::path out = dir.path / "demo";
  ASSERT_EQ(run_demo("--out " + out.string() + " --size 32x24 --frames 2", dir.path).code, 0);
  std::ofstream(out / "notes.txt") << "mine";
  const auto before = tree(out);
  ASSERT_GT(before.size(), 20u);
  const DemoRun failed = run_demo("--out " + out.string() + " --size 64x48 --frames 3", dir.path,
                                  "trap \"\" XFSZ; ulimit -f 64;");
  EXPECT_EQ(failed.code, 1) << failed.err;
  EXPECT_NE(failed.err.find(out.string() + " is unchanged"), std::string::npos) << failed.err;
  EXPECT_EQ(tree(out), before);
  std::string message;
  EXPECT_EQ(interrupt_demo(out, dir.path / "stderr.txt", message), 130) << message;
  EXPECT_NE(message.find(out.string() + " is unchanged"), std::string::npos) << message;
  EXPECT_EQ(tree(out), before);
  ASSERT_EQ(run_demo("--out " + out.string() + " --size 40x30 --frames 3", dir.path).code, 0);
  const auto after = tree(out);
  EXPECT_EQ(after.at("notes.txt"), "mine");
  EXPECT_TRUE(after.count("sleeve/frame_0002.png"));
  EXPECT_NE(after.at("sleeve/frame_0000.png"), before.at("sleeve/frame_0000.png"));  // 40x30 now
  for (const auto& e : fs::directory_iterator(dir.path))
    EXPECT_EQ(e.path().filename().string().find(".wrinkles-"), std::string::npos) << e.path();
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".wrinkles-old"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace wr::tools
