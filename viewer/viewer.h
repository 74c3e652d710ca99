// `wrinkles view`: the interactive viewer (GLFW window, Dear ImGui panel) and its scripted mode.
#pragma once

namespace wr::viewer {

// argc/argv exclude the program and subcommand names. Returns the exit code.
int view(int argc, char** argv);

}  // namespace wr::viewer
