// `wrinkles view` in its scripted mode, under Xvfb (xvfb-run, from Debian's xvfb): sliders change the
// image exactly where their region's mask is, a malformed dropped file leaves the viewer running with
// what it had, and keys saved from the viewer land in the rig file (with a backup).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "../../tools/demo_scenes.h"
#include "../io/gltf_builder.h"
#include "../temp_folder.h"
#include "wrinkles/io/png.h"
#include "wrinkles/io/rig.h"

namespace wr::viewer {
namespace {

namespace fs = std::filesystem;

struct ViewRun {
  int code = -1;
  std::string err;
};

class Viewer : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) {
      if (std::getenv("WRINKLES_REQUIRE_DISPLAY")) FAIL() << "xvfb-run is missing";
      GTEST_SKIP() << "xvfb-run is not installed";
    }
    std::vector<std::string> written;
    ASSERT_EQ(tools::write_demo_assets(dir.path.string(), assets, written), "");
  }
  ViewRun view_run(const std::string& args, const char* size = "200x150") {
    const std::string err = (dir.path / "stderr.txt").string();
    const std::string command = "xvfb-run -a -s '-screen 0 640x480x24' " + std::string(WRINKLES_CLI) +
                                " view " + args + " --size " + size + " --exit >/dev/null 2>" + err;
    ViewRun r;
    const int status = std::system(command.c_str());
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream e(err);
    r.err.assign(std::istreambuf_iterator<char>(e), {});
    return r;
  }
  io::Image shot(const std::string& args, const char* name, const char* size = "200x150") {
    const std::string png = (dir.path / name).string();
    const ViewRun r = view_run(args + " --screenshot " + png, size);
    EXPECT_EQ(r.code, 0) << r.err;
    io::Image image;
    EXPECT_EQ(io::read_png(png, image).message, "");
    return image;
  }
  wr::test::TempFolder dir;
  tools::DemoAssets assets;
};

TEST_F(Viewer, ASliderChangesTheImageOnlyWhereItsRegionIs) {
  // At 0 s every region of the face is neutral; dynamic wrinkles off: only the slider acts.
  const std::string base = assets.face_rig + " --time 0 --no-dynamic";
  // The face is a `maps` rig: one slider per region and map (REGION.MAP).
  const io::Image on = shot(base + " --set brow_left.stretch=1", "on.png");  // stretch: the forehead lines
  const io::Image off = shot(base + " --set brow_left.stretch=0", "off.png");
  const io::Image influence = shot(base + " --set brow_left.stretch=1 --view influence", "influence.png");
  ASSERT_EQ(on.width, 200u);
  ASSERT_EQ(on.height, 150u);
  ASSERT_EQ(on.pixels.size(), off.pixels.size());
  ASSERT_EQ(on.pixels.size(), influence.pixels.size());
  size_t changed = 0, outside = 0, region = 0;
  for (size_t i = 0; i < on.pixels.size(); i += 4) {
    int d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(on.pixels[i + k]) - int(off.pixels[i + k])));
    const bool in_region = influence.pixels[i] > 0 || influence.pixels[i + 1] > 0;
    region += in_region;
    if (d > 2) ++changed, outside += !in_region;
  }
  EXPECT_GT(region, 100u);
  EXPECT_GT(changed, 50u) << "the stretch map shows in brow_left";
  EXPECT_EQ(outside, 0u) << "nothing changes outside brow_left's mask";
}

TEST_F(Viewer, AMalformedDroppedFileKeepsTheViewerAndShowsTheError) {
  const fs::path bad = dir.path / "broken.glb";
  std::ofstream(bad) << "glTF not really";
  const io::Image before = shot(assets.face_rig + " --time 1", "before.png");
  const std::string png = (dir.path / "after.png").string();
  const ViewRun r = view_run(assets.face_rig + " --time 1 --drop " + bad.string() + " --screenshot " + png);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("broken.glb"), std::string::npos) << r.err;
  io::Image after;
  ASSERT_EQ(io::read_png(png, after).message, "");
  ASSERT_EQ(after.pixels.size(), before.pixels.size());
  int worst = 0;
  for (size_t i = 0; i < after.pixels.size(); ++i)
    worst = std::max(worst, std::abs(int(after.pixels[i]) - int(before.pixels[i])));
  EXPECT_LE(worst, 2) << "still showing the face";
}

TEST_F(Viewer, KeysSavedFromTheViewerLandInTheRigWithABackup) {
  const std::string original = [&] {
    std::ifstream in(assets.face_rig);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  const ViewRun r = view_run(assets.face_rig + " --time 2.5 --set cheeks.compress=0.75 --key --save");
  ASSERT_EQ(r.code, 0) << r.err;
  io::Rig rig;
  ASSERT_EQ(io::load_rig(assets.face_rig, rig).message, "");
  bool found = false;
  for (const io::Region& region : rig.regions) {
    if (region.name != "cheeks") continue;
    found = true;
    ASSERT_EQ(rig.maps.at(1).name, "compress");
    EXPECT_FLOAT_EQ(io::evaluate(region.map_weights.at(1), 2.5f, {}), 0.75f);
  }
  EXPECT_TRUE(found);
  std::ifstream backup(assets.face_rig + ".bak");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(backup), {}), original);
}

TEST_F(Viewer, AnUnknownRegionIsACommandLineError) {
  for (const char* name : {"ear.compress", "nose"}) {  // no such region; a maps rig's slider needs its map
    const ViewRun r = view_run(assets.face_rig + " --set " + name + "=1");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("no region named '" + std::string(name) + "'"), std::string::npos) << r.err;
  }
}

TEST_F(Viewer, SetValuesAndScreenshotNamesAreCheckedWithTheirOwnWords) {
  // A maps rig's slider runs 0 .. 1; its map must be one of the rig's; a screenshot's format is its name's.
  const ViewRun negative = view_run(assets.face_rig + " --set cheeks.compress=-0.5");
  EXPECT_EQ(negative.code, 2);
  EXPECT_NE(negative.err.find("a map slider (REGION.MAP) takes VALUE in [0, 1]"), std::string::npos)
      << negative.err;
  const ViewRun nomap = view_run(assets.face_rig + " --set cheeks.nomap=1");
  EXPECT_EQ(nomap.code, 2);
  EXPECT_NE(nomap.err.find("the rig has no map named 'nomap' (its maps: "), std::string::npos) << nomap.err;
  const ViewRun bmp = view_run(assets.face_rig + " --screenshot " + (dir.path / "x.bmp").string());
  EXPECT_EQ(bmp.code, 2);
  EXPECT_NE(bmp.err.find("the name must end in .png, .jpg or .jpeg"), std::string::npos) << bmp.err;
  EXPECT_FALSE(fs::exists(dir.path / "x.bmp"));
}

// The 3D view takes the window beside the panel, framed there: at 900x500 the view (--screenshot) is
// narrower than the window by the panel's width and lies in the window's right part pixel for pixel,
// so the panel hides none of it; the panel's corner differs from the view's background. In a window
// too narrow for both (under half of it left), the view is the whole window (the other tests' 200x150).
TEST_F(Viewer, TheViewSitsBesideThePanel) {
  const io::Image view = shot(assets.face_rig + " --time 3", "view.png", "900x500");
  const std::string png = (dir.path / "window.png").string();
  const ViewRun r = view_run(assets.face_rig + " --time 3 --window-screenshot " + png, "900x500");
  ASSERT_EQ(r.code, 0) << r.err;
  io::Image window;
  ASSERT_EQ(io::read_png(png, window).message, "");
  ASSERT_EQ(window.height, view.height);
  ASSERT_LT(view.width, window.width - 400) << "the panel is 400 pixels wide";
  ASSERT_GE(view.width, window.width / 2);
  const uint32_t left = window.width - view.width;
  size_t apart = 0, corner = 0;
  for (uint32_t y = 0; y < view.height; ++y)
    for (uint32_t x = 0; x < view.width; ++x)
      for (size_t k = 0; k < 3; ++k)
        apart += window.pixels[(size_t(y) * window.width + left + x) * 4 + k] !=
                 view.pixels[(size_t(y) * view.width + x) * 4 + k];
  EXPECT_EQ(apart, 0u) << "the view, beside the panel";
  for (uint32_t y = 0; y < 40; ++y)
    for (uint32_t x = 0; x < 40; ++x)
      corner += std::abs(int(window.pixels[(size_t(y) * window.width + x) * 4]) - int(view.pixels[0])) > 8;
  EXPECT_GT(corner, 400u) << "the panel at the top left";
  const io::Image narrow = shot(assets.face_rig + " --time 3", "narrow.png", "600x400");
  EXPECT_EQ(narrow.width, 600u) << "under half the window left beside the panel: the whole window";
}

}  // namespace
// The beyond-the-talk options on the command line: the edge measure with iterations changes the weights view of
// Blender's sleeve at its bend; a bad value is a command-line error.
TEST_F(Viewer, BeyondTheTalkOptionsChangeTheWeights) {
  const std::string sleeve =
      std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb --time 1 --view weights";
  const io::Image plain = shot(sleeve, "plain.png");
  const io::Image edge = shot(sleeve + " --measure edge --iterations 3", "edge.png");
  ASSERT_EQ(plain.pixels.size(), edge.pixels.size());
  size_t changed = 0;
  for (size_t i = 0; i < plain.pixels.size(); ++i)
    changed += std::abs(int(plain.pixels[i]) - int(edge.pixels[i])) > 4;
  EXPECT_GT(changed, 100u);
  const ViewRun bad = view_run(sleeve + " --power 0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--power must be a number in (0, 100]"), std::string::npos) << bad.err;
}

// The viewer frames a pose as `render` frames it (the same box, direction and field of view): the
// character's lit pixels span the same rectangle in a 200x150 screenshot as in a 200x150 render, on
// the walking strip at 1 s (framed at the pose then, not over the whole walk) and on Blender's
// character.
TEST_F(Viewer, FramesAPoseAsRenderDoes) {
  test::GltfBuilder walk = test::skinned_strip(false);
  const std::vector<float> times = {0, 1}, steps = {0, 0, 0, 3, 0, 0};
  const int t = walk.floats(times, "SCALAR", 1), along = walk.floats(steps, "VEC3", 3);
  test::add_channel(walk.j["animations"][0], t, along, 1, "translation");
  const std::string strip = walk.write_gltf(dir.path.string(), "walk");
  const std::string character = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/character.glb";
  // The lit pixels' bounding rectangle: x0, y0, x1, y1.
  auto lit = [](const io::Image& image) {
    std::array<int, 4> r = {int(image.width), int(image.height), -1, -1};
    for (uint32_t y = 0; y < image.height; ++y)
      for (uint32_t x = 0; x < image.width; ++x) {
        const uint8_t* p = &image.pixels[(size_t(y) * image.width + x) * image.channels];
        if (p[0] + p[1] + p[2] <= 150) continue;
        r = {std::min(r[0], int(x)), std::min(r[1], int(y)), std::max(r[2], int(x)), std::max(r[3], int(y))};
      }
    return r;
  };
  for (const std::string& file : {strip, character}) {
    const io::Image viewed = shot(file + " --time 1 --no-generic-maps", "viewed.png");
    const std::string png = (dir.path / "rendered.png").string();
    ASSERT_EQ(std::system((std::string(WRINKLES_CLI) + " render " + file +
                           " --time 1 --size 200x150 --no-generic-maps --out " + png + " >/dev/null")
                              .c_str()),
              0);
    io::Image rendered;
    ASSERT_EQ(io::read_png(png, rendered).message, "");
    const auto a = lit(viewed), b = lit(rendered);
    ASSERT_GE(a[2], 0) << file;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(a[k], b[k], 2) << file << " edge " << k;
  }
}

// --follow: the camera moves with the character. The skinned strip's root walks 1 unit along +x
// over its second; framed at 0 s (--frame-time 0) without --follow the strip crosses the image
// between 0 s and 1 s, with it the strip stays where it stood (its horizontal centre within a few
// pixels). Measured at 200x150: 101.6 -> 160.4 without, 101.58 -> 101.52 with.
TEST_F(Viewer, FollowKeepsAWalkingCharacterWhereItStood) {
  test::GltfBuilder walk = test::skinned_strip(false);
  const std::vector<float> times = {0, 1}, steps = {0, 0, 0, 1, 0, 0};
  const int t = walk.floats(times, "SCALAR", 1), along = walk.floats(steps, "VEC3", 3);
  test::add_channel(walk.j["animations"][0], t, along, 1, "translation");  // node 1: the root joint
  const std::string file = walk.write_gltf(dir.path.string(), "walk");
  // The horizontal centre of the lit pixels.
  auto centre = [](const io::Image& image) {
    double sum = 0, n = 0;
    for (uint32_t y = 0; y < image.height; ++y)
      for (uint32_t x = 0; x < image.width; ++x) {
        const uint8_t* p = &image.pixels[(size_t(y) * image.width + x) * image.channels];
        if (p[0] + p[1] + p[2] > 150) sum += x, n += 1;
      }
    return n > 0 ? sum / n : -1.0;
  };
  const std::string framed = file + " --frame-time 0 --no-generic-maps";
  const double still0 = centre(shot(framed + " --time 0", "still0.png"));
  const double still1 = centre(shot(framed + " --time 1", "still1.png"));
  const double follow0 = centre(shot(framed + " --time 0 --follow", "follow0.png"));
  const double follow1 = centre(shot(framed + " --time 1 --follow", "follow1.png"));
  ASSERT_GE(still0, 0);
  ASSERT_GE(still1, 0);
  ASSERT_GE(follow0, 0);
  ASSERT_GE(follow1, 0);
  EXPECT_GT(std::abs(still1 - still0), 40) << still0 << " -> " << still1;
  EXPECT_LT(std::abs(follow1 - follow0), 4) << follow0 << " -> " << follow1;
  if (std::getenv("WRINKLES_TEST_VERBOSE"))
    std::printf("still %g -> %g, follow %g -> %g\n", still0, still1, follow0, follow1);
}

}  // namespace wr::viewer
