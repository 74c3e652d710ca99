// `wrinkles rig init` (tools/rig.cpp): a starter rig from a character's morph targets, ARKit names
// mapped to the face regions, flat placeholder maps and empty masks beside it; the rig loads as it
// is and renders; what exists is not overwritten.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "../io/gltf_builder.h"
#include "../temp_folder.h"
#include "cli_run.h"
#include "character.h"
#include "wrinkles/io/png.h"

namespace {

using wr::test::CliRun;

// A quad with morph targets named `names` (Blender writes the names in mesh.extras.targetNames).
std::string quad_with_targets(const wr::test::TempFolder& dir, const std::vector<std::string>& names) {
  wr::test::GltfBuilder b;
  const int p = b.vec3({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  const int i = b.indices({0, 1, 2, 0, 2, 3});
  nlohmann::json targets = nlohmann::json::array();
  for (size_t t = 0; t < names.size(); ++t)
    targets.push_back(nlohmann::json{{"POSITION", b.vec3({0, 0, 0.1f, 0, 0, 0, 0, 0, 0, 0, 0, 0})}});
  nlohmann::json mesh;
  mesh["primitives"] =
      nlohmann::json::array({{{"attributes", {{"POSITION", p}}}, {"indices", i}, {"targets", targets}}});
  mesh["weights"] = std::vector<float>(names.size(), 0.0f);
  mesh["extras"] = {{"targetNames", names}};
  b.j["meshes"] = nlohmann::json::array({mesh});
  b.scene({b.node({{"name", "Face"}, {"mesh", 0}})});
  b.j["asset"] = {{"version", "2.0"}};
  return b.write_glb(dir.path.string(), "face");
}

TEST(RigInit, ArkitTargetsBecomeFaceRegions) {
  wr::test::TempFolder dir;
  const std::string glb = quad_with_targets(
      dir, {"browInnerUp", "BrowDownLeft", "browDownRight", "browOuterUpLeft", "browOuterUpRight",
            "eyeSquintLeft", "eyeSquintRight", "jawOpen", "mouthSmileLeft", "mouthSmileRight"});
  const std::string rig = (dir.path / "face.rig.json").string();
  const CliRun r = wr::test::run_cli("rig init " + glb + " --out " + rig + " --size 16", dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ARKit face preset"), std::string::npos) << r.out;
  wr::io::Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(wr::io::load_character(rig, c, warnings).message, "");  // loadable as is
  std::vector<std::string> names;
  for (const wr::io::Region& region : c.rig.regions) names.push_back(region.name);
  // Regions whose blendshapes the file has (no nose: no noseSneer targets; no lips: no pucker).
  const std::vector<std::string> expected = {"forehead",      "brow_left",   "brow_right",
                                             "between_brows", "eye_left",    "eye_right",
                                             "mouth_left",    "mouth_right", "chin"};
  EXPECT_EQ(names, expected);
  // brow_left: browDownLeft (as the file spells it) +1, browOuterUpLeft -1.
  const wr::io::WeightSource& brow = c.rig.regions[1].weight;
  ASSERT_EQ(brow.kind, wr::io::WeightSource::Kind::morph);
  EXPECT_EQ(brow.morph_names, (std::vector<std::string>{"BrowDownLeft", "browOuterUpLeft"}));
  EXPECT_EQ(brow.morph_coefficients, (std::vector<float>{1.0f, -1.0f}));
  // Nine regions: three masks; flat 16 x 16 placeholder maps.
  EXPECT_EQ(c.masks.size(), 3u);
  wr::io::Image stretch;
  ASSERT_TRUE(
      wr::io::read_png((dir.path / "face.rig_stretch.png").string(), stretch));  // named after face.rig.json
  EXPECT_EQ(stretch.width, 16u);
  EXPECT_EQ((std::vector<uint8_t>(stretch.pixels.begin(), stretch.pixels.begin() + 3)),
            (std::vector<uint8_t>{128, 128, 255}));
  // It renders, and it bakes: the quad has no normal texture, so the rig brings a flat base map.
  const CliRun render = wr::test::run_cli(
      "render " + rig + " --size 32x24 --out " + (dir.path / "f.png").string(), dir.path.string());
  EXPECT_EQ(render.code, 0) << render.err;
  EXPECT_NE(r.out.find("the mesh has no normal texture: face.rig_base.png is a flat base map"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(the node with morph targets)"), std::string::npos) << r.out;
  const CliRun bake = wr::test::run_cli(
      "composite --rig " + rig + " --time 0 --out " + (dir.path / "baked.png").string(), dir.path.string());
  EXPECT_EQ(bake.code, 0) << bake.err;
}

TEST(RigInit, TheLargestNodeWithMorphTargetsIsChosenAndSaidWhy) {
  // An "eye" of one triangle with a viseme target comes first in the file, the "head" (a quad, more
  // vertices) second: the head is rigged (once the eye, as the first node with morph targets).
  wr::test::TempFolder dir;
  wr::test::GltfBuilder b;
  auto morph_mesh = [&](const std::vector<float>& positions, const std::vector<uint16_t>& indices) {
    const int p = b.vec3(positions), i = b.indices(indices);
    std::vector<float> delta(positions.size(), 0.0f);
    delta[2] = 0.1f;
    nlohmann::json mesh;
    mesh["primitives"] = nlohmann::json::array(
        {{{"attributes", {{"POSITION", p}}}, {"indices", i}, {"targets", {{{"POSITION", b.vec3(delta)}}}}}});
    mesh["weights"] = {0.0f};
    mesh["extras"] = {{"targetNames", {"viseme_aa"}}};
    b.j["meshes"].push_back(mesh);
  };
  morph_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2});
  morph_mesh({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, {0, 1, 2, 0, 2, 3});
  b.scene({b.node({{"name", "EyeLeft"}, {"mesh", 0}}), b.node({{"name", "Head"}, {"mesh", 1}})});
  const std::string glb = b.write_glb(dir.path.string(), "avatar");
  const CliRun r = wr::test::run_cli(
      "rig init " + glb + " --out " + (dir.path / "avatar.json").string() + " --size 16", dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("node \"Head\" (the most vertices (4) of the 2 nodes with morph targets)"),
            std::string::npos)
      << r.out;
}

TEST(RigInit, ACaptureTakeDrivesTheMeshsOwnMorphTargets) {
  // The quad's targets JawOpen (as the file spells it) and Smile; the take has jawOpen going 0 -> 0.8
  // over a second: at t = 0.5 the mesh's JawOpen weight is 0.4, Smile keeps the file's weight (0).
  wr::test::TempFolder dir;
  const std::string glb = quad_with_targets(dir, {"JawOpen", "Smile"});
  const std::string rig = (dir.path / "take.json").string();
  ASSERT_EQ(wr::test::run_cli("rig init " + glb + " --out " + rig + " --size 16", dir.path.string()).code, 0);
  std::ofstream(dir.path / "take.csv") << "time,jawOpen,mouthSmileLeft\n0,0,1\n1,0.8,1\n";
  nlohmann::json j;
  std::ifstream(rig) >> j;
  j["capture"] = {{"file", "take.csv"}};
  std::ofstream(rig) << j.dump();
  wr::io::Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(wr::io::load_character(rig, c, warnings).message, "");
  wr::io::Pose pose;
  wr::io::character_pose(c, -1, 0.5f, pose);
  ASSERT_EQ(pose.morph[size_t(c.node)].size(), 2u);
  EXPECT_FLOAT_EQ(pose.morph[size_t(c.node)][0], 0.4f);
  EXPECT_EQ(pose.morph[size_t(c.node)][1], 0.0f);
}

TEST(RigInit, AStaticNodeIsRefused) {
  // A node without skin or morph targets never changes shape: nothing to rig.
  wr::test::TempFolder dir;
  wr::test::GltfBuilder b;
  const int p = b.vec3({0, 0, 0, 1, 0, 0, 0, 1, 0}), ix = b.indices({0, 1, 2});
  b.j["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", p}}}, {"indices", ix}}}}}};
  b.node({{"name", "rock"}, {"mesh", 0}});
  b.scene({0});
  const std::string glb = b.write_glb(dir.path.string(), "rock");
  const CliRun r = wr::test::run_cli(
      "rig init " + glb + " --out " + (dir.path / "rock.json").string() + " --node rock", dir.path.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--node rock is static (no skin, no morph targets)"), std::string::npos) << r.err;
  const CliRun any =
      wr::test::run_cli("rig init " + glb + " --out " + (dir.path / "rock.json").string(), dir.path.string());
  EXPECT_EQ(any.code, 1);
  EXPECT_NE(any.err.find("has no deformed mesh"), std::string::npos) << any.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "rock.json"));
}

// A rig file is JSON text and stores its placeholders' names, made from --out's: a name that is
// not UTF-8 (byte 0xEC alone: a lead byte without its continuation) is a command-line error that
// names the byte and writes nothing (the fuzzer's cli_fuzz found it aborting after writing the
// placeholders). Through save_rig the same rig is an error, not a crash.
TEST(RigInit, ANameThatIsNotUtf8IsRefusedBeforeAnythingIsWritten) {
  wr::test::TempFolder dir;
  const std::string sleeve = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  const CliRun r =
      wr::test::run_cli("rig init " + sleeve + " --out '" + (dir.path / "\xec.json").string() + "' --size 16",
                        dir.path.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("\\xec.json: the name is not UTF-8 text, which a rig file (JSON) cannot hold"),
            std::string::npos)
      << r.err;
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path))
    files += e.path().filename() != "stderr.txt";
  EXPECT_EQ(files, 0u) << "rig init wrote something";
  wr::io::Rig rig;
  rig.mesh_file = "sleeve.glb";
  rig.maps.emplace_back();
  rig.maps[0].name = "stretch";
  rig.maps[0].file = "\xec_stretch.png";
  EXPECT_EQ(wr::io::rig_text(rig), "");
  const wr::Status saved = wr::io::save_rig(rig, (dir.path / "r.json").string());
  EXPECT_EQ(saved.code, wr::Result::invalid_argument);
  EXPECT_NE(saved.message.find("is not UTF-8 text"), std::string::npos) << saved.message;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "r.json"));
}

TEST(RigInit, OtherTargetsGetARegionEachAndNothingIsOverwritten) {
  wr::test::TempFolder dir;
  const std::string glb = quad_with_targets(dir, {"Frown", "Smile"});
  const std::string rig = (dir.path / "char.json").string();
  // The artist's painted stretch map is there already: kept as it is.
  wr::io::Image painted;
  painted.width = painted.height = 4;
  painted.channels = 3;
  painted.pixels.assign(48, 200);
  ASSERT_TRUE(wr::io::write_png((dir.path / "char_stretch.png").string(), painted.view()));
  const CliRun r = wr::test::run_cli("rig init " + glb + " --out " + rig + " --size 16", dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("kept the existing char_stretch.png"), std::string::npos) << r.out;
  wr::io::Image still;
  ASSERT_TRUE(wr::io::read_png((dir.path / "char_stretch.png").string(), still));
  EXPECT_EQ(still.pixels, painted.pixels);
  wr::io::Rig loaded;
  ASSERT_EQ(wr::io::load_rig(rig, loaded).message, "");
  ASSERT_EQ(loaded.regions.size(), 2u);
  EXPECT_EQ(loaded.regions[0].name, "Frown");
  EXPECT_EQ(loaded.regions[1].weight.morph_names, (std::vector<std::string>{"Smile"}));
  const CliRun again = wr::test::run_cli("rig init " + glb + " --out " + rig, dir.path.string());
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.err.find("exists; rig init does not overwrite"), std::string::npos) << again.err;
  EXPECT_EQ(wr::test::run_cli("rig init " + glb, dir.path.string()).code, 2);
  for (const char* size :
       {"3", "15", "8193", "4294967312", "16.5"}) {  // below 16, too large, wrapping at 32 bits, fractional
    const CliRun small = wr::test::run_cli(
        "rig init " + glb + " --out " + (dir.path / "other.json").string() + " --size " + size,
        dir.path.string());
    EXPECT_EQ(small.code, 2) << size;
    EXPECT_NE(small.err.find("--size must be a whole number in [16, 8192]"), std::string::npos) << small.err;
  }
  EXPECT_EQ(wr::test::run_cli("rig frobnicate", dir.path.string()).code, 2);
}

// A write that fails part way: the first mask's name is a link into a folder that is not there (an
// unmounted drive, say), so the maps are written and the mask cannot be. One line, exit 1, and the
// folder as it was: the placeholders this run wrote are removed, the artist's own map and the link
// are kept, no rig is written.
TEST(RigInit, AFailedWriteLeavesTheFolderAsItWas) {
  wr::test::TempFolder dir;
  const std::string glb =
      quad_with_targets(dir, {"browInnerUp", "browDownLeft", "browDownRight", "eyeSquintLeft",
                              "eyeSquintRight", "jawOpen", "mouthSmileLeft", "mouthSmileRight"});
  wr::io::Image painted;
  painted.width = painted.height = 4;
  painted.channels = 3;
  painted.pixels.assign(48, 200);
  ASSERT_TRUE(wr::io::write_png((dir.path / "face_stretch.png").string(), painted.view()));
  std::filesystem::create_symlink(dir.path / "unmounted" / "regions.png", dir.path / "face_regions_0.png");
  auto listing = [&] {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir.path))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  };
  const std::vector<std::string> before = listing();
  const CliRun r = wr::test::run_cli(
      "rig init " + glb + " --out " + (dir.path / "face.json").string() + " --size 16", dir.path.string());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("face_regions_0.png: cannot write"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(the placeholders it wrote were removed)"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  std::vector<std::string> after = listing();
  std::erase(after, "stderr.txt");  // run_cli's own
  EXPECT_EQ(after, before);
  wr::io::Image still;
  ASSERT_TRUE(wr::io::read_png((dir.path / "face_stretch.png").string(), still));
  EXPECT_EQ(still.pixels, painted.pixels);
}

// --capture: the face regions driven by the take's ARKit columns (those of the preset the take has),
// the take in the rig relative to it, and the weights the take gives: at t = 0.5 the rows interpolate
// halfway, browInnerUp 0.4 and jawOpen 0.6, so forehead = 1 x 0.4 = 0.4 and chin = -1 x 0.6 = -0.6 (the
// preset's coefficients, on paper); mouth_left has smiles 0.2 -> 0.2.
TEST(RigInit, ACaptureTakeDrivesTheFaceRegions) {
  wr::test::TempFolder dir;
  const std::string glb = quad_with_targets(dir, {"jawOpen", "Blink"});
  std::filesystem::create_directories(dir.path / "takes");
  std::ofstream(dir.path / "takes" / "take.csv")
      << "time,BrowInnerUp,JawOpen,MouthSmileLeft,HeadYaw\n0,0.2,0.4,0.2,0.1\n1,0.6,0.8,0.2,0.3\n";
  const std::string rig = (dir.path / "face.json").string();
  const CliRun r = wr::test::run_cli("rig init " + glb + " --out " + rig + " --size 16 --capture " +
                                         (dir.path / "takes" / "take.csv").string(),
                                     dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ARKit face preset driven by the take"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("moves 1 of the mesh's morph targets"), std::string::npos) << r.out;
  wr::io::Rig loaded;
  ASSERT_EQ(wr::io::load_rig(rig, loaded).message, "");
  EXPECT_EQ(loaded.capture.file, "takes/take.csv");
  EXPECT_EQ(loaded.capture.fps, 30.0f);
  std::vector<std::string> names;
  for (const wr::io::Region& region : loaded.regions) {
    names.push_back(region.name);
    EXPECT_EQ(region.weight.kind, wr::io::WeightSource::Kind::capture) << region.name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"forehead", "between_brows", "mouth_left", "chin"}));
  wr::io::Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(wr::io::load_character(rig, c, warnings).message, "");  // the rig and its take load as written
  wr::io::CaptureTake take;
  ASSERT_TRUE(wr::io::load_capture((dir.path / "takes" / "take.csv").string(), 30.0f, take).ok());
  wr::io::SourceInputs inputs;
  inputs.take = &take;
  const float expected[] = {0.4f, -0.2f, 0.2f,
                            -0.6f};  // browInnerUp; -0.5 x browInnerUp; mouthSmileLeft; -jawOpen
  for (size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(wr::io::evaluate(loaded.regions[i].weight, 0.5f, inputs), expected[i], 1e-6f) << names[i];
  // Bad input: a take that is not one, a missing one, --capture-fps out of range or alone.
  std::ofstream(dir.path / "bad.csv") << "frame,x\n1,2\n";
  const CliRun bad = wr::test::run_cli("rig init " + glb + " --out " + (dir.path / "b.json").string() +
                                           " --capture " + (dir.path / "bad.csv").string(),
                                       dir.path.string());
  EXPECT_EQ(bad.code, 1) << bad.err;
  EXPECT_NE(bad.err.find("bad.csv"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path / "b.json"));
  EXPECT_EQ(wr::test::run_cli(
                "rig init " + glb + " --out " + (dir.path / "b.json").string() + " --capture nosuch.csv",
                dir.path.string())
                .code,
            1);
  const CliRun fps = wr::test::run_cli(
      "rig init " + glb + " --out " + (dir.path / "b.json").string() + " --capture-fps 0", dir.path.string());
  EXPECT_EQ(fps.code, 2);
  EXPECT_NE(fps.err.find("--capture-fps must be a number in [0.001, 1000], got '0'"), std::string::npos)
      << fps.err;
  const CliRun alone =
      wr::test::run_cli("rig init " + glb + " --out " + (dir.path / "b.json").string() + " --capture-fps 60",
                        dir.path.string());
  EXPECT_EQ(alone.code, 2);
  EXPECT_NE(alone.err.find("--capture-fps needs --capture"), std::string::npos) << alone.err;
}

TEST(RigInit, AMorphNameTheMeshLacksIsSaidOnLoad) {
  // A region driven by "Nope" on a mesh whose targets are Frown and Smile reads 0, with a warning.
  wr::test::TempFolder dir;
  const std::string glb = quad_with_targets(dir, {"Frown", "Smile"});
  const std::string rig = (dir.path / "char.json").string();
  ASSERT_EQ(wr::test::run_cli("rig init " + glb + " --out " + rig + " --size 16", dir.path.string()).code, 0);
  nlohmann::json j;
  std::ifstream(rig) >> j;
  j["regions"][0]["weight"] = {{"morph", {{"Nope", 1.0}}}};
  std::ofstream(rig) << j.dump();
  wr::io::Character c;
  std::vector<std::string> warnings;
  ASSERT_EQ(wr::io::load_character(rig, c, warnings).message, "");
  bool said = false;
  for (const std::string& w : warnings)
    said |= w.find("regions[0].weight: the mesh has no morph target \"Nope\"") != std::string::npos;
  EXPECT_TRUE(said);
}

}  // namespace
