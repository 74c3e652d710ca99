// Ctrl-C (SIGINT) and SIGTERM for the long-running subcommands: the handler only sets a flag, which
// the work loop checks between frames, so every file already written stays whole.
#pragma once

#include <csignal>

namespace wr::tools {

inline volatile std::sig_atomic_t g_stop_requested = 0;

inline void install_stop_handler() {
  struct sigaction action {};
  action.sa_handler = [](int) { g_stop_requested = 1; };
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

inline bool stop_requested() { return g_stop_requested != 0; }

}  // namespace wr::tools
