// `wrinkles inspect` (tools/inspect.cpp) on Blender's files: the JSON and the text say what the file
// holds, with the counts of its mesh after welding.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "../temp_folder.h"
#include "cli_run.h"

namespace {

using wr::test::CliRun;

CliRun run(const std::string& args, const std::string& folder) { return wr::test::run_cli(args, folder); }

TEST(InspectCli, PrintsJsonAndText) {
  wr::test::TempFolder dir;
  const CliRun r = run("inspect " + std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb --json", dir.path.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["meshes"][0]["points"], 272);
  EXPECT_EQ(j["meshes"][0]["seam_vertices"], 672);
  EXPECT_EQ(j["skins"][0]["joints"], 2);
  EXPECT_EQ(j["animations"][0]["name"], "bend");
  EXPECT_EQ(j["deformed_instances"].size(), 1u);
  const CliRun text = run("inspect " + std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/squash.glb", dir.path.string());
  EXPECT_NE(text.out.find("1 morph targets"), std::string::npos) << text.out;
}

TEST(InspectCli, ABrokenFileIsOneLine) {
  wr::test::TempFolder dir;
  const CliRun r = run("inspect " + (dir.path / "none.glb").string(), dir.path.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.rfind("wrinkles inspect: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("none.glb: cannot open"), std::string::npos) << r.err;
}

}  // namespace
