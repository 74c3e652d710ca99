// Runs the `wrinkles` tool (WRINKLES_CLI) with a command line, as a user's shell would, and keeps its
// exit code, standard output and standard error apart.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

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

}  // namespace wr::test
