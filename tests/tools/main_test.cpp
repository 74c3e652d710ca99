// The tool's entry (tools/main.cpp): the subcommands it dispatches to, its usage, and the exit code 2
// with one line for a command it does not know.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>

#include "../temp_folder.h"
#include "cli_run.h"

namespace {

using wr::test::CliRun;

TEST(MainCli, HelpListsEveryCommand) {
  wr::test::TempFolder dir;
  const CliRun r = wr::test::run_cli("--help", dir.path.string());
  EXPECT_EQ(r.code, 0);
  for (const char* command : {"demo", "example", "composite", "inspect", "weights", "view", "render", "rig"})
    EXPECT_NE(r.out.find(std::string("  ") + command + " "), std::string::npos) << command;
}

TEST(MainCli, NoCommandOrAnUnknownOneExitsTwo) {
  wr::test::TempFolder dir;
  const CliRun none = wr::test::run_cli("", dir.path.string());
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("usage: wrinkles <command>"), std::string::npos) << none.err;
  const CliRun unknown = wr::test::run_cli("frobnicate", dir.path.string());
  EXPECT_EQ(unknown.code, 2);
  EXPECT_EQ(unknown.err, "wrinkles: unknown command 'frobnicate' (try 'wrinkles --help')\n");
  // A near miss names the command meant.
  const CliRun typo = wr::test::run_cli("rendr", dir.path.string());
  EXPECT_EQ(typo.code, 2);
  EXPECT_EQ(typo.err, "wrinkles: unknown command 'rendr'; did you mean 'render'? (try 'wrinkles --help')\n");
}

// --version (and `version`) print the project's version, as CMakeLists.txt sets it.
TEST(MainCli, VersionIsTheProjects) {
  wr::test::TempFolder dir;
  std::ifstream cmake(std::string(WRINKLES_SOURCE_DIR) + "/CMakeLists.txt");
  const std::string text((std::istreambuf_iterator<char>(cmake)), {});
  const std::string key = "set(WRINKLES_VERSION ";
  const size_t at = text.find(key);
  ASSERT_NE(at, std::string::npos);
  const std::string version = text.substr(at + key.size(), text.find(')', at) - at - key.size());
  for (const char* args : {"--version", "version"}) {
    const CliRun r = wr::test::run_cli(args, dir.path.string());
    EXPECT_EQ(r.code, 0);
    EXPECT_EQ(r.out, "wrinkles " + version + "\n");
  }
}

}  // namespace
