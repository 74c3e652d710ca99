// Ctrl-C (SIGINT) and SIGTERM. main() installs the handler first thing, for every command. A long
// command (render, composite, demo, the viewer) says it polls; from then on a signal only sets a flag,
// which its work loop checks between steps (frames), so every file already written stays whole and it
// can say what it kept. A command that does not poll is terminated by the signal as usual.
#pragma once

#include <csignal>

namespace wr::tools {

inline volatile std::sig_atomic_t g_stop_requested = 0;
inline volatile std::sig_atomic_t g_stop_polled = 0;

inline void on_stop_signal(int signal) {
  if (!g_stop_polled) {  // nobody checks the flag: the default action (async-signal-safe calls only)
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_stop_requested = 1;
}

// Installed even where the signal was ignored (a background job of a non-interactive shell starts with
// SIGINT ignored), so that `kill -INT` stops a long command the same way everywhere.
inline void install_stop_handler() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

// A long command calls this before it loads anything; a signal that arrives while it loads is kept
// and seen at the first check.
inline void poll_stop_requests() { g_stop_polled = 1; }

inline bool stop_requested() { return g_stop_requested != 0; }

}  // namespace wr::tools
