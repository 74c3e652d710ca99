// One table of bad command lines for every subcommand (tools/cli.h): each exits 2 with one line on
// stderr that says what is wrong, suggests the option meant where one is near, and writes nothing.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "../temp_folder.h"

namespace {

TEST(Cli, BadCommandLinesOfEverySubcommand) {
  wr::test::TempFolder dir;
  const std::string s = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  const struct {
    std::string args, message;
  } table[] = {
      // A misspelled option at the end of the line is unknown, not "needs a value".
      {"demo --fast", "wrinkles demo: unknown option '--fast' (try --help)"},
      {"render " + s + " --tim",
       "wrinkles render: unknown option '--tim'; did you mean --time? (try --help)"},
      {"render " + s + " --tim 3 --out x.png",
       "wrinkles render: unknown option '--tim'; did you mean --time? (try --help)"},
      {"weights " + s + " --jsno", "wrinkles weights: unknown option '--jsno' (try --help)"},
      {"inspect " + s + " --jsno",
       "wrinkles inspect: unknown option '--jsno'; did you mean --json? (try --help)"},
      {"view --hepl", "wrinkles view: unknown option '--hepl'; did you mean --help? (try --help)"},
      {"composite --frobnicate", "wrinkles composite: unknown option '--frobnicate' (try --help)"},
      {"composite --foo", "wrinkles composite: unknown option '--foo'; did you mean --fps? (try --help)"},
      {"rig init " + s + " --outt x.json",
       "wrinkles rig init: unknown option '--outt'; did you mean --out? (try --help)"},
      {"example --bnd 3", "wrinkles example: unknown option '--bnd'; did you mean --bend? (try --help)"},
      {"render " + s + " -o a.png", "wrinkles render: unknown option '-o'; did you mean --out? (try --help)"},
      // Values, inputs.
      {"weights " + s + " --time", "wrinkles weights: --time needs a value"},
      {"composite --base", "wrinkles composite: --base needs a value"},
      {"inspect a.glb b.glb", "wrinkles inspect: one input file only, got 'a.glb' and 'b.glb'"},
      {"render a.glb b.glb --out x.png", "wrinkles render: one input file only, got 'a.glb' and 'b.glb'"},
      {"demo extra", "wrinkles demo: unexpected argument 'extra' (try --help)"},
      {"render --out x.png", "wrinkles render: no input file (try --help)"},
      {"weights " + s + " --smoothing nearest",
       "wrinkles weights: --smoothing must be angle, uniform, none or vertex-index, got 'nearest'"},
      {"example --bend nope",
       "wrinkles example: --bend must be a number of degrees in [-170, 170], got 'nope'"},
      // The temporal simulation is bounded by its work (once 990,000 steps ran past a minute).
      {"weights " + s + " --time 99 --temporal-attack 0.1 --step 1e-4 --out w.csv",
       "wrinkles weights: --time / --step is 990001 steps of temporal simulation on 672 vertices (665280672 vertex-steps); at most 134217728: raise "
       "--step or lower --time"},
      {"render " + s + " --time 99 --temporal-attack 0.1 --step 1e-4 --out r.png",
       "wrinkles render: --time / --step is 990001 steps of temporal simulation on 672 vertices (665280672 vertex-steps); at most 134217728: raise "
       "--step or lower --time"},
  };
  for (const auto& row : table) {
    const std::string err_file = dir / "err.txt";
    const int status = std::system(("cd " + dir.path.string() + " && " + std::string(WRINKLES_CLI) + " " +
                                    row.args + " > out.txt 2> " + err_file)
                                       .c_str());
    std::ifstream in(err_file);
    const std::string err((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(WEXITSTATUS(status), 2) << row.args;
    EXPECT_EQ(err, row.message + "\n") << row.args;
  }
  for (const auto& e : std::filesystem::directory_iterator(dir.path))
    EXPECT_TRUE(e.path().filename() == "err.txt" || e.path().filename() == "out.txt") << e.path();
}

TEST(Cli, HelpAndEqualsSyntax) {
  wr::test::TempFolder dir;
  for (const char* command : {"demo", "render", "weights", "view", "composite", "inspect", "example"}) {
    const int status =
        std::system((std::string(WRINKLES_CLI) + " " + command + " --help > " + dir / "help.txt").c_str());
    EXPECT_EQ(WEXITSTATUS(status), 0) << command;
    std::ifstream in(dir / "help.txt");
    const std::string help((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(help.rfind(std::string("usage: wrinkles ") + command, 0), 0u) << command << ": " << help;
  }
  // --option=value is the same as --option value.
  const std::string s = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  const int a = std::system(
      (std::string(WRINKLES_CLI) + " weights " + s + " --time=0.8 --out=" + dir / "a.csv").c_str());
  const int b = std::system(
      (std::string(WRINKLES_CLI) + " weights " + s + " --time 0.8 --out " + dir / "b.csv").c_str());
  ASSERT_EQ(WEXITSTATUS(a), 0);
  ASSERT_EQ(WEXITSTATUS(b), 0);
  std::ifstream fa(dir / "a.csv"), fb(dir / "b.csv");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(fa)), {}),
            std::string((std::istreambuf_iterator<char>(fb)), {}));
}

TEST(Cli, OutputsToDevices) {
  // `wrinkles weights --out /dev/full` fails with one line; `--out /dev/null` succeeds and leaves it a
  // device (as root, the old code replaced /dev/full with a regular file).
  const std::string sleeve = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  const int full = std::system(
      (std::string(WRINKLES_CLI) + " weights " + sleeve + " --out /dev/full 2>/dev/null").c_str());
  EXPECT_NE(WEXITSTATUS(full), 0);
  const int null =
      std::system((std::string(WRINKLES_CLI) + " weights " + sleeve + " --out /dev/null").c_str());
  EXPECT_EQ(WEXITSTATUS(null), 0);
  struct stat st;
  ASSERT_EQ(stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  ASSERT_EQ(stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

}  // namespace
