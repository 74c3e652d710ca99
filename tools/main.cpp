// `wrinkles`: the command-line tool. One subcommand per file (tools/*.cpp).
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "interrupt.h"
#include "viewer.h"

namespace {

// Every subcommand's table, in the order `wrinkles --help` and the reference list them.
std::vector<const wr::tools::CommandSpec*> commands() {
  using namespace wr::tools;
  return {&demo_command(),    &example_command(), &composite_command(), &inspect_command(),
          &weights_command(), &view_command(),    &render_command(),    &rig_init_command()};
}

void usage(FILE* out) {
  std::fprintf(out, "usage: wrinkles <command> [options]\n\ncommands:\n");
  for (const wr::tools::CommandSpec* c : commands()) std::fprintf(out, "  %-10s %s\n", c->name, c->summary);
  std::fprintf(out,
               "\nRun 'wrinkles <command> --help' for a command's options; 'wrinkles --version' prints the "
               "version;\n'wrinkles help --markdown' prints the command-line reference.\n");
}

// The command-line reference (docs/cli.md is this output; a test checks that they agree).
void reference(FILE* out) {
  std::fprintf(
      out,
      "# Command-line reference\n\n"
      "Every subcommand of `wrinkles`, its usage text (what `wrinkles COMMAND --help` prints) and the\n"
      "options its parser accepts. This page is the output of `wrinkles help --markdown`, made from\n"
      "the same table each subcommand parses its command line with, and a test checks that it is.\n"
      "An option may be given as `--name value` or `--name=value`; a mistake is one line on stderr\n"
      "and exit code 2 (a bad input file or a failed write: 1). The guide is [tool.md](tool.md).\n\n"
      "| command | what it does |\n|---|---|\n");
  for (const wr::tools::CommandSpec* c : commands())
    std::fprintf(out, "| [`%s`](#wrinkles-%s) | %s |\n", c->name,
                 std::string(c->name) == "rig init" ? "rig-init" : c->name, c->summary);
  for (const wr::tools::CommandSpec* c : commands())
    std::fprintf(out, "\n%s", wr::tools::reference_markdown(*c).c_str());
}

}  // namespace

namespace {

int dispatch(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  wr::tools::install_stop_handler();  // first thing: see interrupt.h
  const char* command = argv[1];
  wr::tools::g_program = argv[0];
  if (!std::strcmp(command, "help") && argc == 3 && !std::strcmp(argv[2], "--markdown")) {
    reference(stdout);
    return 0;
  }
  if (!std::strcmp(command, "--help") || !std::strcmp(command, "-h") || !std::strcmp(command, "help")) {
    usage(stdout);
    return 0;
  }
  if (!std::strcmp(command, "--version") || !std::strcmp(command, "version")) {
    std::printf("wrinkles %s\n", WRINKLES_VERSION_STRING);
    return 0;
  }
  if (!std::strcmp(command, "example")) return wr::tools::example(argc - 2, argv + 2);
  if (!std::strcmp(command, "composite")) return wr::tools::composite(argc - 2, argv + 2);
  if (!std::strcmp(command, "inspect")) return wr::tools::inspect(argc - 2, argv + 2);
  if (!std::strcmp(command, "weights")) return wr::tools::weights(argc - 2, argv + 2);
  if (!std::strcmp(command, "render")) return wr::tools::render(argc - 2, argv + 2);
  if (!std::strcmp(command, "demo")) return wr::tools::demo(argc - 2, argv + 2);
  if (!std::strcmp(command, "rig")) return wr::tools::rig(argc - 2, argv + 2);
  if (!std::strcmp(command, "view")) {
#if WRINKLES_HAVE_VIEWER
    return wr::viewer::view(argc - 2, argv + 2);
#else
    std::fprintf(
        stderr,
        "wrinkles view: this build has no viewer (Dear ImGui's backend sources from libimgui-dev were missing at build time)\n");
    return 1;
#endif
  }
  const std::string nearest = wr::tools::nearest_name(
      command, {"demo", "example", "composite", "inspect", "weights", "view", "render", "rig", "help"});
  std::fprintf(stderr, "wrinkles: unknown command '%s'%s (try 'wrinkles --help')\n", command,
               nearest.empty() ? "" : ("; did you mean '" + nearest + "'?").c_str());
  return 2;
}

}  // namespace

// Allocation failure anywhere (a file that asks for more memory than there is, past every limit the
// readers check first) is one line and exit 1, never an abort.
int main(int argc, char** argv) {
  try {
    return dispatch(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "wrinkles %s: out of memory\n", argc > 1 ? argv[1] : "");
    return 1;
  }
}
