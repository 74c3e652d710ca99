// `wrinkles inspect` (tools/inspect.cpp) on Blender's files: the JSON and the text say what the file
// holds, with the counts of its mesh after welding.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "../temp_folder.h"
#include "cli_run.h"

namespace {

using wr::test::CliRun;

CliRun run(const std::string& args, const std::string& folder) { return wr::test::run_cli(args, folder); }

TEST(InspectCli, PrintsJsonAndText) {
  wr::test::TempFolder dir;
  const CliRun r = run("inspect " + std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb --json",
                       dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["meshes"][0]["points"], 272);
  EXPECT_EQ(j["meshes"][0]["seam_vertices"], 672);
  EXPECT_EQ(j["skins"][0]["joints"], 2);
  EXPECT_EQ(j["animations"][0]["name"], "bend");
  EXPECT_EQ(j["deformed_instances"].size(), 1u);
  const CliRun text =
      run("inspect " + std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/squash.glb", dir.path.string());
  EXPECT_NE(text.out.find("1 morph targets"), std::string::npos) << text.out;
}

// A file whose name is not UTF-8 (byte 0xEC alone) is described in JSON with U+FFFD for that byte
// (JSON is UTF-8 text; the fuzzer's cli_fuzz found `--json` aborting on such a name).
TEST(InspectCli, AFileNameThatIsNotUtf8IsShownWithAReplacementCharacter) {
  wr::test::TempFolder dir;
  const std::string copy = (dir.path / "\xec.glb").string();
  std::filesystem::copy_file(std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb", copy);
  const CliRun r = run("inspect '" + copy + "' --json", dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NE(j["file"].get<std::string>().find("\xef\xbf\xbd.glb"), std::string::npos) << j["file"];
  EXPECT_EQ(j["meshes"][0]["points"], 272);
}

TEST(InspectCli, AFileWithoutAnimationsSaysSoAndWeightsWarnsAboutTime) {
  // A static triangle with a morph target (deformed, no animation): inspect says "animations: none";
  // `weights --time 2` warns that the time gives the rest pose; `--node nosuch` lists the mesh nodes.
  wr::test::TempFolder dir;
  const std::string path = dir / "still.gltf";
  std::ofstream(dir / "still.bin", std::ios::binary)
      .write(
          "\0\0\0\0\0\0\0\0\0\0\0\0\0\0\x80\x3f\0\0\0\0\0\0\0\0\0\0\0\0\0\0\x80\x3f\0\0\0\0"
          "\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0",
          72);
  std::ofstream(path)
      << R"({"asset":{"version":"2.0"},"buffers":[{"uri":"still.bin","byteLength":72}],)"
         R"("bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":36}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
         R"({"bufferView":1,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[0,0,0]}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"targets":[{"POSITION":1}]}],"weights":[0]}],)"
         R"("nodes":[{"name":"Tri","mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
  const CliRun inspect = run("inspect " + path, dir.path.string());
  ASSERT_EQ(inspect.code, 0) << inspect.err;
  EXPECT_NE(inspect.out.find("  animations: none\n"), std::string::npos) << inspect.out;
  const CliRun weights = run("weights " + path + " --time 2 --out " + dir / "w.csv", dir.path.string());
  EXPECT_EQ(weights.code, 0) << weights.err;
  EXPECT_NE(weights.err.find("has no animations: --time 2 gives the rest pose"), std::string::npos)
      << weights.err;
  const CliRun node = run("weights " + path + " --node nosuch --out " + dir / "w.csv", dir.path.string());
  EXPECT_NE(node.err.find("--node nosuch: no mesh node named or numbered so (mesh nodes: \"Tri\")"),
            std::string::npos)
      << node.err;
}

TEST(InspectCli, ABrokenFileIsOneLine) {
  wr::test::TempFolder dir;
  const CliRun r = run("inspect " + (dir.path / "none.glb").string(), dir.path.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.rfind("wrinkles inspect: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("none.glb: cannot open"), std::string::npos) << r.err;
}

}  // namespace
