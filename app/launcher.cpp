// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag`: blocks SIGINT and SIGTERM, then becomes `ringfrag-program` (the program itself, next
// to this file in the build tree, in libexec/ringfrag where it is installed) with exec. Loading the
// program's libraries (HDF5, MPI, CGAL's, cairo: some 60 shared objects; the FEM's ~150 more when a
// plugin opens them, common/plugin.hpp) takes time before any of its code runs; a signal in that
// time would kill it with status 143. Blocked, the signal waits through the exec until the
// program's own interruption handling (common/interruption.hpp) takes it. Plain POSIX calls only,
// so that this step costs a millisecond.
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include <cstdio>
#include <initializer_list>

int main(int, char** argv) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigprocmask(SIG_BLOCK, &set, nullptr);

  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::fprintf(stderr, "ringfrag: failed: cannot find this program's directory: %s\n",
                 strerror(errno));
    return 1;
  }
  self[n] = '\0';
  // Next to this file in the build tree; RINGFRAG_PROGRAM_FROM_BIN (e.g.
  // ../libexec/ringfrag/ringfrag-program) where it is installed.
  char* slash = strrchr(self, '/');
  if (!slash) {
    std::fprintf(stderr, "ringfrag: failed: cannot find this program's directory in %s\n", self);
    return 1;
  }
  slash[1] = '\0';
  const std::size_t dir_length = strlen(self);
  char program[PATH_MAX];
  for (const char* relative : {"ringfrag-program", RINGFRAG_PROGRAM_FROM_BIN}) {
    if (dir_length + strlen(relative) + 1 > sizeof program) continue;
    memcpy(program, self, dir_length);
    memcpy(program + dir_length, relative, strlen(relative) + 1);
    if (access(program, X_OK) == 0) {
      execv(program, argv);
      break;
    }
  }
  std::fprintf(stderr,
               "ringfrag: failed: cannot start ringfrag-program (next to %s, or %s%s): %s\n", self,
               self, RINGFRAG_PROGRAM_FROM_BIN, strerror(errno));
  return 1;
}
