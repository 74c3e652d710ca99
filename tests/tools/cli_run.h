// Runs the `wrinkles` tool (WRINKLES_CLI) with a command line, as a user's shell would, and keeps its
// exit code, standard output and standard error apart.
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <fstream>
#include <iterator>
#include <string>

extern char** environ;

namespace wr::test {

struct CliRun {
  int code;  // the exit code, 128 when it did not exit (a signal)
  std::string out, err;
};

// `folder` holds the captured stderr (stderr.txt).
inline CliRun run_cli(const std::string& args, const std::string& folder) {
  const std::string err_file = folder + "/stderr.txt";
  const std::string command = std::string(WRINKLES_CLI) + " " + args + " 2>" + err_file;
  CliRun r{-1, "", ""};
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  size_t got;
  while ((got = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), got);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  std::ifstream e(err_file);
  r.err.assign((std::istreambuf_iterator<char>(e)), {});
  return r;
}

// A command started in the background (`/bin/sh -c "exec COMMAND"`, so the pid is the command's own):
// for tests that signal a running command. No fixed sleeps: wait_for() polls for a condition the
// command itself brings about (a file it writes), with a generous deadline.
struct Background {
  pid_t pid = -1;
  mutable int status = 0;
  mutable bool ended = false;
  explicit Background(const std::string& command) {
    const std::string line = "exec " + command;
    const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
    if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) pid = -1;
  }
  // True once `path` exists (false after `seconds`, or when the command ended first).
  bool wait_for(const std::filesystem::path& path, double seconds = 120) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (std::filesystem::exists(path)) return true;
      if (pid < 0 || ended || (ended = waitpid(pid, &status, WNOHANG) == pid))
        return std::filesystem::exists(path);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  // Sends `signal` and waits; the exit code, or 128 + the signal that ended it.
  int stop(int signal) const {
    if (pid < 0) return -1;
    if (!ended) {
      kill(pid, signal);
      if (waitpid(pid, &status, 0) != pid) return -1;
      ended = true;
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
};

}  // namespace wr::test
