// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag`: blocks SIGINT and SIGTERM, then becomes `ringfrag-program` (the program itself, next
// to this file) with exec. Loading the program's libraries (HDF5, MPI, CGAL's, cairo: some 60
// shared objects; the FEM's ~150 more when a plugin opens them, common/plugin.hpp) takes time
// before any of its code runs; a signal in that time would kill it with status 143. Blocked, the
// signal waits through the exec until the program's own interruption handling
// (common/interruption.hpp) takes it. Plain POSIX calls only, so that this step costs a
// millisecond.
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include <cstdio>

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
  char* slash = strrchr(self, '/');
  const char program_name[] = "ringfrag-program";
  if (!slash || static_cast<std::size_t>(slash - self) + sizeof program_name + 1 > sizeof self) {
    std::fprintf(stderr, "ringfrag: failed: cannot place %s next to %s\n", program_name, self);
    return 1;
  }
  memcpy(slash + 1, program_name, sizeof program_name);
  execv(self, argv);
  std::fprintf(stderr, "ringfrag: failed: cannot start %s: %s\n", self, strerror(errno));
  return 1;
}
