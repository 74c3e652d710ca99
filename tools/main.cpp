// `wrinkles`: the command-line tool. One subcommand per file (tools/*.cpp).
#include <cstdio>
#include <cstring>
#include <new>

#include "cli.h"
#include "commands.h"
#include "interrupt.h"
#include "viewer.h"

namespace {

void usage(FILE* out) {
  std::fprintf(
      out,
      "usage: wrinkles <command> [options]\n"
      "\n"
      "commands:\n"
      "  demo       the whole talk on two built-in scenes: frames, videos, a contact sheet\n"
      "  example    dynamic wrinkle weights of a built-in bent tube (a sleeve at the elbow)\n"
      "  composite  bake a wrinkled normal map: base + stretch/compress maps, masks, weights\n"
      "  inspect    what a glTF file holds: meshes, points after welding, skins, animations\n"
      "  weights    per-vertex dynamic wrinkle weights of a glTF character at a time, as CSV\n"
      "  view       the interactive viewer: sliders per region, timeline, settings, debug views\n"
      "  render     images of a character with wrinkles on the GPU (headless OpenGL 4.5)\n"
      "  rig        rig init: a starter wrinkle rig for a character (regions from its morph targets)\n"
      "\n"
      "Run 'wrinkles <command> --help' for a command's options; 'wrinkles --version' prints the version.\n");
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
