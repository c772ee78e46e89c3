// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/interruption.hpp"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/mpi_process.hpp"

namespace ringfrag {

namespace {

volatile std::sig_atomic_t stop_flag = 0;
std::atomic<int> stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the stop signal is set in signal handlers");
std::atomic<bool> reported{false};
std::atomic<int> finishing_writes{0};

std::mutex temporaries_mutex;
std::vector<std::string>& temporaries() {
  static std::vector<std::string> files;
  return files;
}

std::mutex children_mutex;
std::vector<int>& children() {
  static std::vector<int> pids;
  return pids;
}

void signal_children(int signal) {
  std::lock_guard<std::mutex> lock(children_mutex);
  for (const int pid : children()) ::kill(pid, signal);
}

[[noreturn]] void end_process_now() {
  signal_children(SIGKILL);
  {
    std::lock_guard<std::mutex> lock(temporaries_mutex);
    for (const std::string& path : temporaries()) {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);  // a file, or a stage directory
    }
  }
  // Under an MPI launch every rank ends here alike: rank 0 says it for the launch.
  if (!reported.load() && mpi_launch_rank() == 0) {
    // A thread of its own, not a signal handler: the name may be built as a string.
    char line[160];
    const int n =
        std::snprintf(line, sizeof line, "\nringfrag: interrupted (%s); no results written\n",
                      interruption_signal_name().c_str());
    if (n > 0) {
      const ssize_t written = ::write(STDERR_FILENO, line, static_cast<std::size_t>(n));
      (void)written;
    }
  }
  std::_Exit(130);
}

}  // namespace

void install_interruption_handling(std::chrono::milliseconds grace) {
  static std::once_flag once;
  std::call_once(once, [grace] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set, grace] {
      int signal = 0;
      while (sigwait(&set, &signal) != 0) {
      }
      stop_signal = signal;
      stop_flag = 1;
      signal_children(signal);
      using Clock = std::chrono::steady_clock;
      const Clock::time_point signalled = Clock::now();
      const Clock::time_point latest =
          signalled + std::max<Clock::duration>(grace, kCheckpointGraceLimit);
      Clock::time_point deadline = signalled + grace;
      while (true) {
        const Clock::time_point now = Clock::now();
        if (finishing_writes.load() > 0) deadline = std::min(latest, now + grace);
        if (now >= deadline) break;
        std::this_thread::sleep_for(
            std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(20)));
      }
      // Still alive: the command is inside a call that does not poll the flag.
      end_process_now();
    }).detach();
  });
}

const volatile std::sig_atomic_t* interruption_flag() {
  return &stop_flag;
}

bool interruption_requested() {
  return stop_flag != 0;
}

int interruption_signal() {
  return stop_signal.load();
}

std::string interruption_signal_name() {
  switch (const int signal = stop_signal.load()) {
    case 0:
      return "no signal";
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "signal " + std::to_string(signal);
  }
}

void request_interruption(int signal) noexcept {
  stop_signal = signal;  // lock-free (static_assert above): safe in a signal handler
  stop_flag = 1;
}

void clear_interruption() noexcept {
  stop_flag = 0;
  stop_signal = 0;
  reported = false;
}

void throw_interrupted(const char* during) {
  throw RunInterrupted(std::string("interrupted during ") + during + "; no results written");
}

void interruption_reported() {
  reported = true;
}

FinishingWrite::FinishingWrite() {
  ++finishing_writes;
}

FinishingWrite::~FinishingWrite() {
  --finishing_writes;
}

void register_child_process(int pid) {
  std::lock_guard<std::mutex> lock(children_mutex);
  children().push_back(pid);
  if (stop_flag != 0) ::kill(pid, stop_signal.load());  // raised before the child was known
}

void unregister_child_process(int pid) {
  std::lock_guard<std::mutex> lock(children_mutex);
  auto& pids = children();
  pids.erase(std::remove(pids.begin(), pids.end(), pid), pids.end());
}

void register_temporary_file(const std::string& path) {
  std::lock_guard<std::mutex> lock(temporaries_mutex);
  temporaries().push_back(path);
}

void unregister_temporary_file(const std::string& path) {
  std::lock_guard<std::mutex> lock(temporaries_mutex);
  auto& files = temporaries();
  const auto it = std::find(files.begin(), files.end(), path);
  if (it != files.end()) files.erase(it);
}

}  // namespace ringfrag
