// `wrinkles view`'s command line: its usage text and options, in the tool's commands library, so the
// tool's help and its command-line reference know the viewer even in a build without it.
#include "cli.h"
#include "commands.h"

namespace wr::tools {
namespace {

constexpr const char* kUsage =
    "usage: wrinkles view [FILE.glb|FILE.gltf|RIG.json] [--size WxH] [--time T] [--set REGION[.MAP]=VALUE]...\n"
    "                     [--view shaded|weights|masks|seams|normals|influence|color|occlusion]\n"
    "                     [--path geometry|compute|texture] [--no-layers] [--measure area|edge|directional] [--iterations N]\n"
    "                     [--power G] [--temporal-attack S] [--temporal-release S]\n"
    "                     [--no-animated] [--no-dynamic] [--drop FILE]... [--screenshot OUT.png] [--key] [--save]\n"
    "                     [--window-screenshot OUT.png] [--exit] [--node NAME|INDEX]... [--no-generic-maps]\n"
    "                     [--follow] [--frame-time T]\n"
    "Opens a window (needs a display; Xvfb works) with the character and a panel: timeline, a signed\n"
    "slider per region (-1 stretch .. +1 compress; held, it overrides the animation; 'key' stores it\n"
    "in the rig's curve), or for a rig with `maps` one slider per region and map (0 .. 1; --set\n"
    "REGION.MAP=V), colour layers on/off (--no-layers), top-K, wrinkle settings, debug views, frame\n"
    "times; 'Save rig' writes the rig back (a built-in scene's to ./wrinkles-view-scenes/)\n"
    "(the previous file kept as RIG.json.bak). Without a file: the built-in demo scenes. Mouse: left\n"
    "drag orbits, right drag pans, wheel zooms; Space plays/pauses; P saves a screenshot; R resets the\n"
    "camera, F frames the character as `render` frames it at the current time, Esc or Q quits (each\n"
    "scene keeps its own camera). The 3D view takes the window beside the panel. Drop a file on\n"
    "the window to load it. A file without a rig shows its dynamic wrinkles through built-in generic\n"
    "wrinkle maps (--no-generic-maps: flat maps). --follow (the panel's 'follow') moves the camera\n"
    "with the character, for a walk or a run. Scripted: --set and --time fix the pose, --frame-time T\n"
    "frames the pose at T instead of --time's, --screenshot writes the 3D view\n"
    "(without the panel), --key stores the --set values as keys at --time in the rig's curves, --save\n"
    "writes the rig back, --window-screenshot writes the whole window with the panel, --exit quits\n"
    "after the first frame.\n";

}  // namespace

const tools::CommandSpec& view_command() {
  static const tools::CommandSpec spec{
      "view",
      "the interactive viewer: sliders per region, timeline, settings, debug views",
      kUsage,
      {"--time", "--frame-time", "--screenshot", "--window-screenshot", "--drop", "--node", "--size", "--set",
       "--view", "--path", "--measure", "--iterations", "--power", "--temporal-attack", "--temporal-release"},
      {"--exit", "--key", "--save", "--no-animated", "--no-dynamic", "--no-layers", "--no-generic-maps",
       "--follow"},
      true};
  return spec;
}

}  // namespace wr::tools
