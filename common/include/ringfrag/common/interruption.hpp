// SPDX-License-Identifier: GPL-3.0-or-later
// The user's request to stop (Ctrl-C, SIGTERM), one place for the whole process. SIGINT and
// SIGTERM are blocked in every thread and taken by one waiting thread (sigwait: no handler that a
// library could replace, no spinning), which raises the stop flag that runs, probes and campaigns
// poll. A command that is inside a call that cannot poll (gmsh meshing, a PETSc solve, a Voronoi
// construction) is ended by that thread after a grace period with status 130: the temporaries of
// the files being written are removed first, and no file under a final name is touched.
#pragma once

#include <chrono>
#include <csignal>
#include <string>

namespace ringfrag {

/// Blocks SIGINT and SIGTERM and starts the waiting thread; call it first thing in main, before
/// any other thread exists (threads inherit the blocked set). A second call does nothing.
/// `grace`: how long a raised stop may go unanswered before the process ends itself.
void install_interruption_handling(
    std::chrono::milliseconds grace = std::chrono::milliseconds(1000));

/// The flag (0 or 1) runs poll through RunControl::stop_requested.
const volatile std::sig_atomic_t* interruption_flag();
bool interruption_requested();
/// The signal that raised the flag (0 if none).
int interruption_signal();
/// Its name as a user knows it: "SIGINT" (Ctrl-C), "SIGTERM", else "signal N" (0: "no signal").
std::string interruption_signal_name();

/// Throws RunInterrupted("interrupted during <during>; no results written") when a stop was
/// requested: the polling point of set-up work (probes, calibration) outside the time loop.
/// Cheap enough for every step (one read of the flag).
[[noreturn]] void throw_interrupted(const char* during);
inline void check_interruption(const char* during) {
  if (interruption_requested()) throw_interrupted(during);
}

/// For a program that embeds ringfrag and keeps its own signal handling (the Python module,
/// which installs no waiting thread): raises the stop flag for `signal` as the waiting thread
/// does, without forwarding it to child processes. Async-signal-safe: a signal handler may call
/// it.
void request_interruption(int signal) noexcept;
/// Lowers the stop flag again once the embedding program has answered the stop, so that its next
/// job runs (a command line process never needs it: it ends).
void clear_interruption() noexcept;

/// Said by the command when it has printed why it stops, so that the waiting thread, should the
/// grace period end during the rest of the shutdown, ends the process without a second message.
void interruption_reported();

/// How long after the signal the waiting thread lets a FinishingWrite finish before it ends the
/// process anyway. A batch system's warning signal (Slurm's --signal=TERM@120) leaves more than
/// that before the kill.
inline constexpr std::chrono::seconds kCheckpointGraceLimit{60};

/// While one exists, the grace period of a raised stop is extended: what is being written would
/// be lost by the stop — the time loop's checkpoint (common/run_output.hpp), or the results of a
/// run that has finished (a command publishes them, then says that the stop came too late to
/// act). The process then ends by itself no earlier than the grace period after the writing
/// finished (time for the command to say so), and at the latest kCheckpointGraceLimit after the
/// signal.
class FinishingWrite {
 public:
  FinishingWrite();
  ~FinishingWrite();
  FinishingWrite(const FinishingWrite&) = delete;
  FinishingWrite& operator=(const FinishingWrite&) = delete;
};

/// Child processes of the command (the figure script): a stop is forwarded to each at once (the
/// same signal, to its pid), and when the process has to end itself it kills them first
/// (SIGKILL), so that none outlives the command. Register right after starting one (a stop
/// already raised is forwarded then), unregister once it has been waited for.
void register_child_process(int pid);
void unregister_child_process(int pid);

/// Files and directories being written now (the temporaries of AtomicFile, an OutputStage):
/// removed by the waiting thread when it has to end the process.
void register_temporary_file(const std::string& path);
void unregister_temporary_file(const std::string& path);

}  // namespace ringfrag
