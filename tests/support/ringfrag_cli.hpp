// SPDX-License-Identifier: GPL-3.0-or-later
// Test helpers for running the `ringfrag` executable (RINGFRAG_BINARY, set by tests/CMakeLists)
// and for scratch directories.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace ringfrag::testing {

struct CliResult {
  int status = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs a shell command and captures its output (stdout and stderr).
inline CliResult run_captured(const std::string& shell_command) {
  CliResult r;
  const std::string command = shell_command + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe)) r.output += buffer.data();
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

/// Runs `ringfrag ARGS` through the shell and captures its output.
inline CliResult run_ringfrag_captured(const std::string& args) {
  return run_captured(std::string(RINGFRAG_BINARY) + " " + args);
}

/// Runs `ringfrag ARGS` through the shell, output discarded; returns the exit status.
inline int run_ringfrag(const std::string& args) {
  const std::string command = std::string(RINGFRAG_BINARY) + " " + args + " > /dev/null 2>&1";
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

/// An empty path under the temporary directory, "ringfrag_<prefix>_<name>_<pid>" (removed if
/// present): the process id keeps the test suites of two checkouts on one machine apart.
inline std::string scratch_dir(const std::string& prefix, const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("ringfrag_" + prefix + "_" + name + "_" + std::to_string(static_cast<long>(getpid())));
  std::filesystem::remove_all(dir);
  return dir.string();
}

}  // namespace ringfrag::testing
