// The command-line reference and the docs cannot drift from the parser: docs/cli.md is what
// `wrinkles help --markdown` prints (made from each subcommand's one table, tools/cli.h), each usage
// text names exactly the options its parser takes, its value lists are the name tables' (names.h),
// and every option the README and docs/ mention is one the tool takes, with values it accepts.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../temp_folder.h"
#include "cli_run.h"
#include "wrinkles/blend.h"
#include "wrinkles/gl/renderer.h"
#include "wrinkles/names.h"
#include "wrinkles/normal_map.h"
#include "wrinkles/strain.h"
#include "wrinkles/topology.h"

namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

std::set<std::string> split(const std::string& text, char sep) {
  std::set<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, sep);) out.insert(item);
  return out;
}

// The reference's sections: the command, its usage text and the options its parser takes.
struct Section {
  std::string command, usage;
  std::set<std::string> options;
};

std::vector<Section> reference_sections(const std::string& markdown) {
  std::vector<Section> out;
  std::stringstream in(markdown);
  bool in_usage = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("## wrinkles ", 0) == 0) {
      out.push_back({line.substr(12), "", {}});
    } else if (!out.empty() && line == "```text") {
      in_usage = true;
    } else if (in_usage && line == "```") {
      in_usage = false;
    } else if (in_usage) {
      out.back().usage += line + "\n";
    } else if (!out.empty() && line.rfind("Options that take a value:", 0) == 0) {
      static const std::regex option("`(--[a-z0-9-]+)`");
      for (std::sregex_iterator m(line.begin(), line.end(), option), end; m != end; ++m)
        out.back().options.insert((*m)[1]);
    }
  }
  return out;
}

std::string markdown() {
  wr::test::TempFolder dir;
  const wr::test::CliRun r = wr::test::run_cli("help --markdown", dir.path.string());
  EXPECT_EQ(r.code, 0) << r.err;
  return r.out;
}

TEST(CliReference, DocsCliMdIsWhatTheToolPrints) {
  EXPECT_EQ(read_text(std::string(WRINKLES_SOURCE_DIR) + "/docs/cli.md"), markdown())
      << "docs/cli.md is out of date: build/wrinkles help --markdown > docs/cli.md";
}

TEST(CliReference, EachUsageNamesExactlyTheOptionsItsParserTakes) {
  const std::vector<Section> sections = reference_sections(markdown());
  ASSERT_EQ(sections.size(), 8u);
  static const std::regex option("--[a-z][a-z0-9-]*");
  wr::test::TempFolder dir;
  for (const Section& s : sections) {
    std::set<std::string> named;
    for (std::sregex_iterator m(s.usage.begin(), s.usage.end(), option), end; m != end; ++m) {
      // "as composite --color-out bakes them": another command's option, named with its command.
      const std::string before = s.usage.substr(0, size_t(m->position()));
      static const std::regex other("(demo|example|composite|inspect|weights|view|render|init) $");
      std::smatch o;
      if (std::regex_search(before, o, other) && s.command.find(o[1].str()) == std::string::npos) continue;
      if (m->str() != "--help") named.insert(m->str());
    }
    EXPECT_EQ(named, s.options) << s.command;
    // What --help prints is the table's usage text.
    const wr::test::CliRun help = wr::test::run_cli(s.command + " --help", dir.path.string());
    EXPECT_EQ(help.code, 0) << s.command;
    EXPECT_EQ(help.out, s.usage) << s.command;
  }
}

// The value lists the usage texts give ("--smoothing angle|uniform|...") are the name tables'.
TEST(CliReference, ValueListsAreTheNameTables) {
  const std::map<std::string, std::string> tables = {
      {"--smoothing", wr::name_list<wr::Smoothing>("|")}, {"--blend", wr::name_list<wr::Blend>("|")},
      {"--green", wr::name_list<wr::Green>("|")},         {"--measure", wr::name_list<wr::Measure>("|")},
      {"--path", wr::name_list<wr::gl::WeightPath>("|")}, {"--view", wr::name_list<wr::gl::View>("|")}};
  static const std::regex listed("(--[a-z][a-z0-9-]*) ([a-z0-9.-]+(\\|[a-z0-9.-]+)+)");
  size_t checked = 0;
  for (const Section& s : reference_sections(markdown()))
    for (std::sregex_iterator m(s.usage.begin(), s.usage.end(), listed), end; m != end; ++m) {
      const auto table = tables.find((*m)[1]);
      if (table == tables.end()) continue;
      std::string expected = table->second;
      std::replace(expected.begin(), expected.end(), ',', '|');
      expected.erase(std::remove(expected.begin(), expected.end(), ' '), expected.end());
      EXPECT_EQ((*m)[2].str(), expected) << s.command << " " << (*m)[1];
      ++checked;
    }
  EXPECT_GE(checked, 10u);
}

// Options named in the README and docs/ (but cli.md, which is the reference) are options of the tool,
// and where a page lists an option's values ("--path geometry|compute"), each is one the usage lists.
// Options of other programs the pages show (CMake, Google Benchmark, Blender, ...) are listed here.
TEST(CliReference, EveryOptionTheDocsNameIsOneTheToolTakes) {
  std::set<std::string> known = {
      // cmake, ctest, pkg-config, Google Benchmark, Blender, the validators and translators, pytest
      "--build",
      "--install",
      "--prefix",
      "--test-dir",
      "--output-on-failure",
      "--target",
      "--cflags",
      "--libs",
      "--benchmark_filter",
      "--benchmark_format",
      "--benchmark_min_time",
      "--python-use-system-env",
      "--python",
      "--target-env",
      "--hlsl",
      "--shader-model",
      "--msl",
      "--msl-version",
      "--smoke",
      "--rerun-failed",
      "--dry-run",
      "--add-architecture",
      "--factory-startup",
      "--opt",  // conventions.md's placeholder for any option
      "--help",
      "--version",
      "--markdown"};
  std::map<std::string, std::set<std::string>> values;  // option -> every value a usage lists for it
  static const std::regex listed("(--[a-z][a-z0-9-]*) ([a-z0-9.-]+(\\|[a-z0-9.-]+)+)");
  for (const Section& s : reference_sections(markdown())) {
    known.insert(s.options.begin(), s.options.end());
    for (std::sregex_iterator m(s.usage.begin(), s.usage.end(), listed), end; m != end; ++m)
      for (const std::string& v : split((*m)[2], '|')) values[(*m)[1]].insert(v);
  }
  std::vector<std::filesystem::path> pages = {std::filesystem::path(WRINKLES_SOURCE_DIR) / "README.md"};
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(WRINKLES_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".md" && e.path().filename() != "cli.md") pages.push_back(e.path());
  static const std::regex option("(^|[^a-zA-Z0-9_-])(--[a-z][a-z0-9_-]*)");
  size_t seen = 0;
  for (const auto& page : pages) {
    const std::string text = read_text(page);
    for (std::sregex_iterator m(text.begin(), text.end(), option), end; m != end; ++m, ++seen)
      EXPECT_TRUE(known.count((*m)[2]))
          << page.filename() << " names " << (*m)[2] << ", which no command takes";
    for (std::sregex_iterator m(text.begin(), text.end(), listed), end; m != end; ++m) {
      const auto usage = values.find((*m)[1]);
      if (usage == values.end()) continue;
      for (const std::string& v : split((*m)[2], '|'))
        EXPECT_TRUE(usage->second.count(v))
            << page.filename() << ": " << (*m)[1] << " " << v << " is not a value the tool's usage lists";
    }
  }
  EXPECT_GT(seen, 100u);
}

// The limits table of docs/conventions.md ("Limits and outputs") against the parser: each row's range
// is written in the docs as the test says, a value at the bound gets past the parser (exit code not 2)
// and one past it is refused with exit code 2 and a message naming the range.
TEST(CliReference, TheLimitsTableIsWhatTheParserEnforces) {
  const std::string docs = read_text(std::string(WRINKLES_SOURCE_DIR) + "/docs/conventions.md");
  const std::string sleeve = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/sleeve.glb";
  const std::string character = std::string(WRINKLES_SOURCE_DIR) + "/assets/blender/character.glb";
  wr::test::TempFolder dir;
  const struct {
    std::string row, range, accepted, refused, message;
  } limits[] = {
      {"| `--time` |", "0 .. 10^6 s", "weights " + sleeve + " --time 1000000 --out /dev/null",
       "weights " + sleeve + " --time 1000001", "--time must be a number in [0, 1e+06]"},
      {"| `--size WxH` |", "each side 16 .. 16384",
       "render " + sleeve + " --size 16x16 --samples 1 --out a.png",
       "render " + sleeve + " --size 16385x16 --out b.png", "each side in 16..16384"},
      {"| `--size WxH` |", "each side 16 .. 16384",
       "render " + sleeve + " --size 16x16 --samples 1 --out a.png",
       "render " + sleeve + " --size 15x16 --out b.png", "each side in 16..16384"},
      {"| `rig init --size N` |", "16 .. 8192", "rig init " + character + " --size 16 --out r.rig.json",
       "rig init " + character + " --size 8193 --out s.rig.json",
       "--size must be a whole number in [16, 8192]"},
      {"| `rig init --capture-fps F` |", "[0.001, 1000]",
       "rig init " + character + " --capture missing.csv --capture-fps 0.001 --out t.rig.json",
       "rig init " + character + " --capture missing.csv --capture-fps 0.0009 --out t.rig.json",
       "--capture-fps must be a number in [0.001, 1000]"},
  };
  for (const auto& l : limits) {
    const size_t row = docs.find(l.row);
    ASSERT_NE(row, std::string::npos) << l.row;
    const std::string line = docs.substr(row, docs.find('\n', row) - row);
    EXPECT_NE(line.find(l.range), std::string::npos) << line << "\nshould say " << l.range;
    const wr::test::CliRun ok = wr::test::run_cli(l.accepted, dir.path.string());
    EXPECT_NE(ok.code, 2) << l.accepted << "\n" << ok.err;
    const wr::test::CliRun refused = wr::test::run_cli(l.refused, dir.path.string());
    EXPECT_EQ(refused.code, 2) << l.refused;
    EXPECT_NE(refused.err.find(l.message), std::string::npos) << refused.err;
  }
}

}  // namespace
