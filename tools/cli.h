// One command-line parser for every subcommand, on CLI11 (Debian's libcli11-dev). A subcommand names
// its options that take a value and its flags; CLI11 splits the command line (`--opt value` and
// `--opt=value`), and the subcommand then walks the options in the order given, checking each value
// with its own one-line messages. Every mistake is one line on stderr: an unknown option with the
// nearest known one ("did you mean --time?"), a missing value, a second input file.
#pragma once

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "args.h"

namespace wr::tools {

// The edit distance (insertions, deletions, substitutions) between two words.
inline size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The name of `names` nearest to `typed`, if it is near (at most 2 edits, or a third of its length);
// else "". Used for "did you mean ...?" on options and on commands.
inline std::string nearest_name(const std::string& typed, const std::vector<std::string>& names) {
  std::string best;
  size_t best_d = std::string::npos;
  for (const std::string& name : names) {
    const size_t d = edit_distance(typed, name);
    if (d < best_d) {
      best_d = d;
      best = name;
    }
  }
  if (best.empty() || best_d > std::max<size_t>(2, best.size() / 3)) return "";
  return best;
}

// A subcommand's one table: its name, its line in `wrinkles --help`, its usage text (what --help
// prints), the options that take a value, the flags, and whether it takes an input file. The parser,
// the help texts and the command-line reference (docs/cli.md, `wrinkles help --markdown`) all read it.
struct CommandSpec {
  const char* name;     // "weights", "rig init"
  const char* summary;  // one line
  const char* usage;    // the --help text
  std::vector<const char*> values;
  std::vector<const char*> flags;
  bool takes_file = false;
};

// The command-line reference's section for one subcommand, in Markdown.
inline std::string reference_markdown(const CommandSpec& spec) {
  auto list = [](const std::vector<const char*>& names) {
    std::string out;
    for (const char* name : names) out += std::string(out.empty() ? "" : ", ") + "`" + name + "`";
    return out.empty() ? std::string("none") : out;
  };
  std::string summary = spec.summary;
  if (!summary.empty()) summary[0] = char(std::toupper(static_cast<unsigned char>(summary[0])));
  return "## wrinkles " + std::string(spec.name) + "\n\n" + summary + ".\n\n```text\n" + spec.usage +
         "```\n\nOptions that take a value: " + list(spec.values) + ". Flags: " + list(spec.flags) +
         ". Input file: " + (spec.takes_file ? "one" : "none") + ".\n";
}

class CommandLine {
 public:
  explicit CommandLine(const CommandSpec& spec)
      : command_(spec.name), usage_(spec.usage), takes_file_(spec.takes_file) {
    app_.set_help_flag();  // --help prints the subcommand's own usage text
    app_.allow_extras(true);
    app_.add_flag("--help,-h", help_);
    names_.push_back("--help");
    for (const char* name : spec.values) {
      app_.add_option(name)->allow_extra_args(false)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
      names_.push_back(name);
    }
    for (const char* name : spec.flags) {
      app_.add_flag(name)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
      names_.push_back(name);
    }
    if (takes_file_) app_.add_option("file", file_);
  }

  // Returns -1 to go on, or the exit code: 0 after --help, 2 after a mistake (reported in one line).
  int parse(int argc, char** argv) {
    std::vector<std::string> args(argv, argv + argc);
    std::reverse(args.begin(), args.end());  // CLI11 takes them last first
    try {
      app_.parse(args);
    } catch (const CLI::ParseError& e) {
      const std::string what = e.what();
      // CLI11 says "--time: 1 required TEXT missing" when an option ends the line without its value.
      if (const size_t colon = what.find(": ");
          colon != std::string::npos && what.find("required") != std::string::npos)
        return report(command_, what.substr(0, colon) + " needs a value", 2);
      return report(command_, what, 2);
    }
    if (help_) {
      std::fputs(usage_, stdout);
      return 0;
    }
    const std::vector<std::string> extras = app_.remaining();
    if (!extras.empty()) {
      const std::string& a = extras.front();
      if (a.size() > 1 && a[0] == '-')
        return report(command_, "unknown option '" + a + "'" + suggestion(a) + " (try --help)", 2);
      if (takes_file_) return report(command_, "one input file only, got '" + file_ + "' and '" + a + "'", 2);
      return report(command_, "unexpected argument '" + a + "' (try --help)", 2);
    }
    // The options in the order given: (name, value), "" for flags.
    std::map<const CLI::Option*, size_t> seen;
    for (const CLI::Option* o : app_.parse_order()) {
      if (o->get_name() == "file" || o->get_name() == "--help") continue;
      const size_t k = seen[o]++;
      const std::vector<std::string>& results = o->results();
      const bool is_flag = o->get_type_size() == 0;
      options_.emplace_back(o->get_name(), is_flag || k >= results.size() ? std::string() : results[k]);
    }
    return -1;
  }

  const std::vector<std::pair<std::string, std::string>>& options() const { return options_; }
  const std::string& file() const { return file_; }

 private:
  // "; did you mean --x?" for the known option nearest to `typed` by edit distance, if it is near.
  std::string suggestion(const std::string& typed) const {
    // A short option ("-o") means the long one with its letter ("--out").
    if (typed.size() == 2 && typed[0] == '-' && typed[1] != '-')
      for (const std::string& name : names_)
        if (name.size() > 2 && name[2] == typed[1]) return "; did you mean " + name + "?";
    const std::string best = nearest_name(typed, names_);
    return best.empty() ? "" : "; did you mean " + best + "?";
  }

  const char* command_;
  const char* usage_;
  bool takes_file_;
  CLI::App app_;
  bool help_ = false;
  std::string file_;
  std::vector<std::string> names_;
  std::vector<std::pair<std::string, std::string>> options_;
};

}  // namespace wr::tools
