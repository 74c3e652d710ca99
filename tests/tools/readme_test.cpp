// Every command of the ```sh blocks of the README and of docs/*.md (in that order, the pages by name)
// runs and exits 0, in order, in a fresh folder where
// `assets/` is the repository's and `build/wrinkles` is the tool under test, so the README stays
// true. Left out, with the reason: the package install and the CMake build (this test runs inside
// that build), `bash scripts/test.sh` (CI itself) and the benchmarks (minutes; the bench smoke run in
// scripts/test.sh covers them). Interactive `wrinkles view` lines run under xvfb-run with --exit.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../temp_folder.h"

namespace {

// The README, then every page of docs/ by name: what a reader follows, in that order.
std::vector<std::filesystem::path> doc_pages() {
  const std::filesystem::path source(WRINKLES_SOURCE_DIR);
  std::vector<std::filesystem::path> pages;
  for (const auto& entry : std::filesystem::directory_iterator(source / "docs"))
    if (entry.path().extension() == ".md") pages.push_back(entry.path());
  std::sort(pages.begin(), pages.end());
  pages.insert(pages.begin(), source / "README.md");
  return pages;
}

// The ```sh blocks of the pages as commands: continuation lines joined, comments after " #" dropped,
// `a && b` split.
std::vector<std::string> readme_commands() {
  std::vector<std::string> out;
  for (const std::filesystem::path& page : doc_pages()) {
    std::ifstream in(page);
    std::string line, pending;
    bool inside = false;
    while (std::getline(in, line)) {
      if (line.rfind("```", 0) == 0) {
        inside = !inside && line == "```sh";
        continue;
      }
      if (!inside) continue;
      if (!line.empty() && line.back() == '\\') {
        pending += line.substr(0, line.size() - 1) + " ";
        continue;
      }
      line = pending + line;
      pending.clear();
      if (const size_t hash = line.find(" #"); hash != std::string::npos) line = line.substr(0, hash);
      for (size_t start = 0;;) {
        const size_t amp = line.find("&&", start);
        std::string part = line.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
        part.erase(0, part.find_first_not_of(' '));
        part.erase(part.find_last_not_of(' ') + 1);
        if (!part.empty()) out.push_back(part);
        if (amp == std::string::npos) break;
        start = amp + 2;
      }
    }
  }
  return out;
}

TEST(Readme, EveryCommandBlockRuns) {
  const std::vector<std::string> commands = readme_commands();
  ASSERT_GT(commands.size(), 15u);
  wr::test::TempFolder dir;
  std::filesystem::create_symlink(std::string(WRINKLES_SOURCE_DIR) + "/assets", dir.path / "assets");
  size_t ran = 0;
  for (std::string c : commands) {
    if (c.rfind("bash scripts/", 0) == 0 || c.rfind("cmake ", 0) == 0 || c.rfind("build/bench/", 0) == 0)
      continue;
    ASSERT_TRUE(c.rfind("build/wrinkles ", 0) == 0 || c.rfind("xvfb-run -a build/wrinkles ", 0) == 0)
        << "a README command this test does not know: " << c;
#ifndef WRINKLES_HAVE_VIEWER
    if (c.find("wrinkles view") != std::string::npos)
      continue;  // built without the viewer (CMakeLists.txt says when)
#endif
    if (c.rfind("build/wrinkles view", 0) == 0) c = "xvfb-run -a " + c + " --exit";
    c.replace(c.find("build/wrinkles"), std::string("build/wrinkles").size(), WRINKLES_CLI);
    // A command on Vulkan runs without leak checking in a sanitizer build (lavapipe leaves 256 bytes
    // from a module it unloaded; tests/CMakeLists.txt); the other checks stay on.
    const std::string env =
        c.find("--device vulkan") != std::string::npos ? "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 " : "";
    const std::string line = "cd " + dir.path.string() + " && " + env + c + " > out.txt 2> err.txt";
    const int status = std::system(line.c_str());
    std::ifstream err(dir / "err.txt");
    const std::string message((std::istreambuf_iterator<char>(err)), {});
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << c << "\n" << message;
    ++ran;
  }
  EXPECT_GE(ran, 15u);
}

// The printed examples of the README and docs/ (a fenced block whose first line is
// "$ build/wrinkles ...") are what the command prints now, line for line; lines with a time in ms are
// left out (they vary).
TEST(Readme, PrintedExamplesAreWhatTheToolPrints) {
  std::vector<std::pair<std::string, std::vector<std::string>>> examples;
  for (const std::filesystem::path& page : doc_pages()) {
    std::ifstream in(page);
    std::string line;
    bool inside = false, example = false;
    while (std::getline(in, line)) {
      if (line.rfind("```", 0) == 0) {
        inside = !inside;
        example = false;
        continue;
      }
      if (!inside) continue;
      if (line.rfind("$ build/wrinkles ", 0) == 0 && !example) {
        examples.push_back({line.substr(2), {}});
        example = true;
      } else if (example) {
        examples.back().second.push_back(line);
      }
    }
  }
  ASSERT_GE(examples.size(), 2u);
  wr::test::TempFolder dir;
  std::filesystem::create_symlink(std::string(WRINKLES_SOURCE_DIR) + "/assets", dir.path / "assets");
  for (auto& [command, expected] : examples) {
    std::string c = command;
    c.replace(0, std::string("build/wrinkles").size(), WRINKLES_CLI);
    ASSERT_EQ(std::system(("cd " + dir.path.string() + " && " + c + " > out.txt").c_str()), 0) << command;
    std::ifstream out(dir / "out.txt");
    std::vector<std::string> got;
    for (std::string l; std::getline(out, l);) got.push_back(l);
    auto timed = [](const std::string& l) { return l.find(" ms ") != std::string::npos; };
    std::erase_if(got, timed);
    std::erase_if(expected, timed);
    EXPECT_EQ(got, expected) << command;
  }
}

}  // namespace
