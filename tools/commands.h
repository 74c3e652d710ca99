// The subcommands of the `wrinkles` tool, one file each.
#pragma once

namespace wr::tools {

// How the user called the tool (argv[0], e.g. "build/wrinkles"), for hints that show a command to run.
inline const char* g_program = "wrinkles";

// Each returns the process exit code; args excludes the program and subcommand names.
int example(int argc, char** argv);
int composite(int argc, char** argv);
int inspect(int argc, char** argv);
int weights(int argc, char** argv);
int render(int argc, char** argv);
int demo(int argc, char** argv);
int rig(int argc, char** argv);

// Each subcommand's one table (cli.h): the parser, --help and the command-line reference read it.
struct CommandSpec;
const CommandSpec& demo_command();
const CommandSpec& example_command();
const CommandSpec& composite_command();
const CommandSpec& inspect_command();
const CommandSpec& weights_command();
const CommandSpec& view_command();
const CommandSpec& render_command();
const CommandSpec& rig_init_command();

}  // namespace wr::tools
