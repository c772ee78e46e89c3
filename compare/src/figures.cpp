// SPDX-License-Identifier: GPL-3.0-or-later
// Runs the figure script of the Python package (compare/figures.hpp) as a child process.
#include "ringfrag/compare/figures.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/interruption.hpp"
#include "ringfrag/common/plugin.hpp"

extern char** environ;

namespace ringfrag::compare {

namespace {

std::string env_or(const char* name, const char* fallback) {
  const char* value = std::getenv(name);
  return value && *value ? std::string(value) : std::string(fallback);
}

/// The script says "matplotlib is not installed" itself and exits with this status.
constexpr int kMatplotlibMissing = 3;
/// … and this one for a directory it cannot read or an unknown figure name.
constexpr int kBadInput = 2;

}  // namespace

FigureScripts figure_scripts() {
  // The installed package (share/ringfrag/python, found from lib/ringfrag), else the source
  // tree's of the build.
  std::string package_dir = RINGFRAG_PYTHON_DIR;
  const std::string installed = library_directory() + "/" + RINGFRAG_PYTHON_FROM_LIBDIR;
  std::error_code error;
  if (std::filesystem::exists(installed + "/ringfrag/draw.py", error)) package_dir = installed;
  return {env_or("RINGFRAG_PYTHON3", RINGFRAG_PYTHON_EXECUTABLE),
          env_or("RINGFRAG_PYTHON", package_dir.c_str())};
}

FiguresOutcome draw_figures(const std::string& dir, const std::vector<std::string>& figures) {
  const FigureScripts scripts = figure_scripts();
  std::vector<std::string> args = {scripts.interpreter, "-m", "ringfrag.draw", dir};
  args.insert(args.end(), figures.begin(), figures.end());
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  // The environment, with the package first on PYTHONPATH, and no byte code written into it
  // (an installed package's folder belongs to the package manager: a __pycache__ left there
  // would outlive the package's removal).
  std::vector<std::string> env_strings;
  const char* python_path = std::getenv("PYTHONPATH");
  env_strings.push_back("PYTHONPATH=" + scripts.package_dir +
                        (python_path && *python_path ? std::string(":") + python_path : ""));
  env_strings.emplace_back("PYTHONDONTWRITEBYTECODE=1");
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "PYTHONPATH=", 11) != 0 &&
        std::strncmp(*e, "PYTHONDONTWRITEBYTECODE=", 24) != 0)
      env_strings.emplace_back(*e);
  std::vector<char*> envp;
  envp.reserve(env_strings.size() + 1);
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);

  // The program blocks SIGINT and SIGTERM in every thread (one thread takes them): the script
  // gets the default mask, so that Ctrl-C ends it too.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  std::cout << std::flush;
  std::cerr << std::flush;
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, scripts.interpreter.c_str(), nullptr, &attributes,
                                   argv.data(), envp.data());
  posix_spawnattr_destroy(&attributes);
  FiguresOutcome outcome;
  if (spawned != 0) {
    outcome.message = fmt::format(
        "ringfrag: figures not drawn: cannot run {} ({}); the tables are written (install "
        "python3-matplotlib, or set RINGFRAG_PYTHON3, and run `ringfrag plot {}`)",
        scripts.interpreter, std::strerror(spawned), dir);
    return outcome;
  }
  // A stop (Ctrl-C, SIGTERM) is forwarded to the script, which removes its temporaries and
  // ends; the command then says what it leaves (common/interruption.hpp).
  register_child_process(pid);
  int status = 0;
  int waited = 0;
  while ((waited = waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
  }
  const int wait_error = errno;
  unregister_child_process(pid);
  if (interruption_requested())
    throw RunInterrupted(
        fmt::format("interrupted while drawing the figures; the tables of {} are "
                    "written, the figures not (draw them with `ringfrag plot "
                    "{}`)",
                    dir, dir));
  if (waited < 0) {
    outcome.message = fmt::format("ringfrag: figures not drawn: waiting for {}: {}",
                                  scripts.interpreter, std::strerror(wait_error));
    return outcome;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    outcome.drawn = true;
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == kMatplotlibMissing) {
    // The script has said why in one line.
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == kBadInput) {
    outcome.bad_input = true;  // said by the script too
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    outcome.message = fmt::format(
        "ringfrag: figures not drawn: cannot run {}; the tables are written (install "
        "python3-matplotlib, or set RINGFRAG_PYTHON3, and run `ringfrag plot {}`)",
        scripts.interpreter, dir);
  } else {
    outcome.message = fmt::format(
        "ringfrag: figures not drawn: the figure script ({} -m ringfrag.draw, from {}) {} "
        "(its messages are above); the tables are written",
        scripts.interpreter, scripts.package_dir,
        WIFEXITED(status) ? fmt::format("exited with status {}", WEXITSTATUS(status))
                          : fmt::format("ended by signal {}", WTERMSIG(status)));
  }
  return outcome;
}

}  // namespace ringfrag::compare
