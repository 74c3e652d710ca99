// The command-line reference and the docs cannot drift from the parser: docs/cli.md is what
// `wrinkles help --markdown` prints (made from each subcommand's one table, tools/cli.h), each usage
// text names exactly the options its parser takes, its value lists are the name tables' (names.h),
// and every option the README and docs/ mention is one the tool takes, with values it accepts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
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

// The `--name` tokens of `text` (a letter, then letters, digits, '-' or '_'), each where it starts,
// when not inside another word ("x--y" is none). No std::regex: GCC 12's <regex> trips
// -Wmaybe-uninitialized in the sanitizer build.
struct Token {
  size_t at;
  std::string name;
};
bool word_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'; }
std::vector<Token> option_tokens(const std::string& text) {
  std::vector<Token> out;
  for (size_t i = 0; i + 2 < text.size(); ++i) {
    if (text[i] != '-' || text[i + 1] != '-' || !std::islower(static_cast<unsigned char>(text[i + 2])))
      continue;
    if (i > 0 && word_char(text[i - 1])) continue;
    size_t end = i + 2;
    while (end < text.size() &&
           (std::islower(static_cast<unsigned char>(text[end])) ||
            std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '-' || text[end] == '_'))
      ++end;
    out.push_back({i, text.substr(i, end - i)});
    i = end - 1;
  }
  return out;
}
// The value list right after an option token ("--path geometry|compute"): its values when there are
// at least two (words of lower-case letters, digits, '.' and '-', joined by '|'), else none.
std::vector<std::string> listed_values(const std::string& text, const Token& t) {
  size_t i = t.at + t.name.size();
  if (i >= text.size() || text[i] != ' ') return {};
  std::vector<std::string> values;
  for (++i;;) {
    const size_t start = i;
    while (i < text.size() &&
           (std::islower(static_cast<unsigned char>(text[i])) ||
            std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.' || text[i] == '-'))
      ++i;
    if (i == start) break;
    values.push_back(text.substr(start, i - start));
    if (i >= text.size() || text[i] != '|') break;
    ++i;
  }
  return values.size() >= 2 ? values : std::vector<std::string>{};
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
      for (const Token& t : option_tokens(line))
        if (t.at > 0 && line[t.at - 1] == '`') out.back().options.insert(t.name);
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
  wr::test::TempFolder dir;
  for (const Section& s : sections) {
    std::set<std::string> named;
    for (const Token& t : option_tokens(s.usage)) {
      // "as composite --color-out bakes them": another command's option, named with its command.
      const std::string before = s.usage.substr(0, t.at);
      bool other = false;
      for (const char* command :
           {"demo", "example", "composite", "inspect", "weights", "view", "render", "init"}) {
        const std::string word = std::string(command) + " ";
        other |= before.size() >= word.size() &&
                 before.compare(before.size() - word.size(), word.size(), word) == 0 &&
                 s.command.find(command) == std::string::npos;
      }
      if (!other && t.name != "--help") named.insert(t.name);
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
  size_t checked = 0;
  for (const Section& s : reference_sections(markdown()))
    for (const Token& t : option_tokens(s.usage)) {
      const std::vector<std::string> listed = listed_values(s.usage, t);
      const auto table = tables.find(t.name);
      if (listed.empty() || table == tables.end()) continue;
      std::string expected = table->second, got;
      std::replace(expected.begin(), expected.end(), ',', '|');
      expected.erase(std::remove(expected.begin(), expected.end(), ' '), expected.end());
      for (const std::string& v : listed) got += (got.empty() ? "" : "|") + v;
      EXPECT_EQ(got, expected) << s.command << " " << t.name;
      ++checked;
    }
  EXPECT_GE(checked, 10u);
}

// Options named in the README and docs/ (but cli.md, which is the reference) are options of the tool,
// and where a page lists an option's values ("--path geometry|compute"), each is one the usage lists.
// Options of other programs the pages show (CMake, Google Benchmark, Blender, ...) are listed here.
TEST(CliReference, EveryOptionTheDocsNameIsOneTheToolTakes) {
  std::set<std::string> known = {
      // cmake, ctest, pkg-config, Google Benchmark, Blender, the validators and translators, pytest,
      // pip and venv
      "--no-build-isolation",
      "--system-site-packages",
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
  for (const Section& s : reference_sections(markdown())) {
    known.insert(s.options.begin(), s.options.end());
    for (const Token& t : option_tokens(s.usage))
      for (const std::string& v : listed_values(s.usage, t)) values[t.name].insert(v);
  }
  std::vector<std::filesystem::path> pages = {std::filesystem::path(WRINKLES_SOURCE_DIR) / "README.md"};
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(WRINKLES_SOURCE_DIR) / "docs"))
    if (e.path().extension() == ".md" && e.path().filename() != "cli.md") pages.push_back(e.path());
  size_t seen = 0;
  for (const auto& page : pages) {
    const std::string text = read_text(page);
    for (const Token& t : option_tokens(text)) {
      ++seen;
      EXPECT_TRUE(known.count(t.name))
          << page.filename() << " names " << t.name << ", which no command takes";
      const auto usage = values.find(t.name);
      if (usage == values.end()) continue;
      for (const std::string& v : listed_values(text, t))
        EXPECT_TRUE(usage->second.count(v))
            << page.filename() << ": " << t.name << " " << v << " is not a value the tool's usage lists";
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
  const std::string out = dir.path.string() + "/";  // every output in the test's own folder
  const struct {
    std::string row, range, accepted, refused, message;
  } limits[] = {
      {"| `--time` |", "0 .. 10^6 s", "weights " + sleeve + " --time 1000000 --out /dev/null",
       "weights " + sleeve + " --time 1000001", "--time must be a number in [0, 1e+06]"},
      {"| `--size WxH` |", "each side 16 .. 16384",
       "render " + sleeve + " --size 16x16 --samples 1 --out " + out + "a.png",
       "render " + sleeve + " --size 16385x16 --out " + out + "b.png", "each side in 16..16384"},
      {"| `--size WxH` |", "each side 16 .. 16384",
       "render " + sleeve + " --size 16x16 --samples 1 --out " + out + "a.png",
       "render " + sleeve + " --size 15x16 --out " + out + "b.png", "each side in 16..16384"},
      {"| `rig init --size N` |", "16 .. 8192",
       "rig init " + character + " --size 16 --out " + out + "r.rig.json",
       "rig init " + character + " --size 8193 --out " + out + "s.rig.json",
       "--size must be a whole number in [16, 8192]"},
      {"| `rig init --capture-fps F` |", "[0.001, 1000]",
       "rig init " + character + " --capture " + out + "missing.csv --capture-fps 0.001 --out " + out +
           "t.rig.json",
       "rig init " + character + " --capture " + out + "missing.csv --capture-fps 0.0009 --out " + out +
           "t.rig.json",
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
