// SPDX-License-Identifier: GPL-3.0-or-later
// What every solver's run driver shares: the errors a run ends with, the schedule of samples,
// snapshots and the end of the run, the progress line, and the fragment products (the /fragments
// table of run.h5 and fragments.png), so that DEM and FEM results read the same.
#pragma once

#include <fmt/format.h>

#include <chrono>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "ringfrag/common/checkpoint.hpp"
#include "ringfrag/common/config.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/interruption.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/run_result.hpp"

namespace ringfrag {

/// "interrupted at step N (t = T R/v_e); no results written", or with a `checkpoint` path:
/// "...; checkpoint written to PATH: continue with --restart".
std::string interrupted_message(std::uint64_t step, double t_normalized,
                                const std::string& checkpoint = {});

/// "42 s", "3 min 07 s", "2 h 05 min".
std::string format_duration(double seconds);

/// The time line every run follows, DEM and FEM alike (the run.* keys, docs/dem.md): samples of the
/// time series every run.output_interval, run.snapshots snapshots over the run (below), and the
/// end-of-run rule: t_max at the latest, otherwise the quiet time after the last break, but
/// not before t_min. Times in the solver's unit.
///
/// Snapshots (docs/output.md, "When snapshots are taken"): of the N = run.snapshots, number 0 is
/// the initial state (written by the caller before the loop, always) and the last the final
/// state. The N − 2 between them start at the first break, t_1 = t_b, and follow geometrically
/// towards the end of the run as far as it is known: t_k = t_{k−1} (T / t_{k−1})^{1/(N−k)},
/// T = earliest_end(last break) re-read every step, so that the remaining snapshots always share
/// the time left and crowd where the cracks form (the breaks come in a burst just after t_b).
/// None is taken at the step that ends the run (that one is the final state). Everything
/// depends only on the break times, so the snapshots are as deterministic as the run.
class RunSchedule {
 public:
  /// From run.t_max, run.t_min, run.quiet_time, run.output_interval [R/v_e] and run.snapshots;
  /// `time_unit` = R/v_e in the solver's time unit.
  RunSchedule(const Config& config, double time_unit);
  RunSchedule(const RunParameters& parameters, double time_unit);

  double t_max() const { return t_max_; }
  double time_unit() const { return time_unit_; }
  /// True when a sample of the time series is due at `t` (the next one is then scheduled).
  bool sample_due(double t);
  /// True when the next snapshot between the initial and the final state is due at `t`, given
  /// the time of the last break so far (< 0: none yet). Call it once every step.
  bool snapshot_due(double t, double last_break_time) const;
  /// True after the loop when the final state still has to be written as a snapshot.
  bool final_snapshot_due() const { return n_snapshots_ > 0 && written_ < n_snapshots_; }
  /// The index of the snapshot about to be written at `t` (counts it).
  std::size_t next_snapshot(double t) {
    last_snapshot_time_ = t;
    return written_++;
  }
  /// "t_max" or "quiet" when the run ends at `t`, else empty. `last_break_time` < 0: no break yet.
  std::string end_reason(double t, double last_break_time) const;
  /// The earliest time the run can end given the breaks so far: the quiet time after the last
  /// break (not before t_min), or t_max if that comes first. A later break moves it later, so the
  /// run never ends before it; t_max() is the latest end.
  double earliest_end(double last_break_time) const;
  /// Where the schedule stands (next sample, snapshots written), for a checkpoint.
  void archive(StateArchive archive);

 private:
  double time_unit_, t_max_, t_min_, quiet_, sample_interval_, next_sample_;
  std::size_t n_snapshots_, written_;
  double last_snapshot_time_ = 0;  ///< time of the snapshot written last [t]
};

/// The progress of a run on stderr: time, step, `detail` (e.g. the broken links) and an ETA
/// bounded by the end-of-run rule. On a terminal one line, redrawn at most twice a second; in a
/// log (stderr is no terminal: a batch job's output file) one plain line every `log_interval_s`
/// of wall time, with no carriage return. Looked at every 64 steps. The elapsed time counts from
/// construction, at run time `t_start` (0, or where a restart continues).
class ProgressLine {
 public:
  enum class Mode { off, terminal, log };
  explicit ProgressLine(Mode mode, double log_interval_s = 60.0, double t_start = 0.0);
  /// Whether to show the progress after `step` (cheap: reads the clock every 64 steps only).
  bool due(std::uint64_t step);
  void show(std::uint64_t step, double t, const RunSchedule& schedule, double last_break_time,
            const std::string& detail);
  /// Erases the line (on a terminal).
  void finish();

 private:
  Mode mode_;
  double interval_s_, t_start_;
  std::chrono::steady_clock::time_point start_, last_;
};

/// Checkpoints of a single run (common/checkpoint.hpp, docs/user-guide.md "Checkpoints and
/// restart"). A campaign's runs have none: the campaign resumes by its journal.
struct RunCheckpoints {
  std::string path;             ///< DIR/checkpoint.h5; empty: no checkpoints
  CheckpointIdentity identity;  ///< the run's method, configuration and ranks, written with each
  double interval_s = 0;  ///< wall time between periodic checkpoints [s]; 0: on interruption only
  /// Test hook (RINGFRAG_CHECKPOINT_AT_STEP): after this step, checkpoint and stop as if
  /// interrupted; 0: never.
  std::uint64_t stop_at_step = 0;
  /// The state to continue from (--restart); null: the run starts at t = 0.
  std::shared_ptr<const RunState> restart;
};

/// Which processes a run spans: every rank of the launch (`ringfrag fem` under mpirun), or this
/// process alone (a campaign spreads runs, not cells). Methods that are not MPI-parallel ignore it.
enum class Communicator { world, self };

/// How a run is driven, the same for every method.
struct RunControl {
  bool progress = false;  ///< progress line on stderr (the CLI sets it on a terminal)
  /// Plain progress lines on stderr every this many seconds of wall time when `progress` is
  /// off (the CLI sets it from run.log_interval when stderr is no terminal); 0: none.
  double log_interval_s = 0;
  RunCheckpoints checkpoints;
  bool keep_outputs =
      true;  ///< keep snapshots and the method's final-state arrays for the run files
  /// Polled while the run goes; when it turns true the run stops with RunInterrupted. The
  /// process's stop flag (common/interruption.hpp) unless a caller gives its own.
  const volatile std::sig_atomic_t* stop_requested = interruption_flag();
  Communicator communicator = Communicator::world;
  bool show_progress_here = true;  ///< false on the ranks that do not print (set by the method)
};

/// The time series so far, saved or restored (a checkpoint); the energies are named by the
/// adaptor before (their names and order are not state).
void archive_time_series(StateArchive archive, RunTimeSeries& series);
/// The run's wave speed and its source, saved; restored, the source is taken and the wave speed
/// found again at the set-up must be the checkpoint's, bit for bit (std::runtime_error if not).
void archive_wave_speed(StateArchive archive, RunSummary& summary);

/// How the time loop ended and what it cost.
struct LoopOutcome {
  std::string end_reason;
  double loop_seconds = 0;
};

/// The loading of a run (load.strain_rate, load.profile; docs/dem.md) once v_e is known: every
/// element gets an outward radial velocity, of uniform speed ε̇R or homogeneous ε̇r.
struct RunLoading {
  RunLoading(const Config& config, double outer_radius, double wave_speed);
  RunLoading(const RunParameters& parameters, double outer_radius, double wave_speed);
  double rate_normalized = 0;  ///< ε̇R/v_e [1]
  double strain_rate = 0;      ///< ε̇ [1/t]
  double time_unit = 0;        ///< R/v_e [t]
  double radius = 0;           ///< R [l0]
  bool homogeneous = false;

  /// Sets the initial velocities of a model with set_radial_velocity_uniform(speed) and
  /// set_radial_velocity_homogeneous(rate).
  template <class Model>
  void apply(Model& model) const {
    if (homogeneous)
      model.set_radial_velocity_homogeneous(strain_rate);
    else
      model.set_radial_velocity_uniform(strain_rate * radius);
  }
  /// The rates, the load profile and how the run ended, into its summary.
  void describe(RunSummary& summary, std::uint64_t n_steps, double t_end,
                const std::string& end_reason) const;
};

/// The energy check of every run's samples (RunStepper::sample): no external work is done after
/// t = 0, so the energy in the balance cannot grow; more than kEnergyGrowthLimit times the
/// initial energy (or NaN) is an instability.
inline constexpr double kEnergyGrowthLimit = 1.5;
inline bool energy_blew_up(double total, double initial) {
  return !(total <= kEnergyGrowthLimit * initial + 1e-300);
}

/// A method's solver as the shared time loop (run_time_loop) drives it: the one interface a
/// method implements to run with the schedule, checkpoints, progress and the stop request of
/// every run. The last four have the answers of a solver on one process.
class RunStepper {
 public:
  virtual ~RunStepper() = default;
  virtual void step() = 0;  ///< one time step; throws InstabilityError (with the step)
  virtual double time() const = 0;
  virtual std::uint64_t n_steps() const = 0;
  virtual double last_break_time() const = 0;  ///< < 0: no break yet
  /// One row of the time series; throws InstabilityError (e.g. the energy grew).
  virtual void sample() = 0;
  virtual double last_sample_time() const = 0;
  /// The state as snapshot `index` (a no-op when the run keeps no outputs).
  virtual void snapshot(std::size_t index) = 0;
  /// The model, the time series and the snapshots kept so far, saved or restored (a checkpoint).
  virtual void archive(StateArchive archive) = 0;
  /// What the progress line shows beside the time, e.g. "broken 12/1658 links".
  virtual std::string progress_detail() const { return {}; }
  /// The stop request as every rank sees it (may be collective).
  virtual bool stop_agreed(bool requested) const { return requested; }
  /// The same for a periodic checkpoint; called every 64 steps when checkpoints are on.
  virtual bool checkpoint_agreed(bool due) const { return due; }
  /// Gathers the ranks' parts of a checkpoint (collective); true where it is written.
  virtual bool collect_state(RunState&) const { return true; }
};

/// The time line of every run, DEM and FEM alike: the initial state is sampled and written as
/// snapshot 0; then step until the schedule ends the run, sampling and writing snapshots when
/// due, then (a step boundary) polling the stop request, writing checkpoints when due and showing
/// progress; finally the last state is sampled (if it was not just sampled) and written as the
/// last snapshot. A stop writes a checkpoint (when control.checkpoints.path is set) and throws
/// RunInterrupted; a run restarted from a checkpoint continues at its step boundary, and so
/// takes the steps the uninterrupted run took, bit for bit.
LoopOutcome run_time_loop(RunStepper& solver, RunSchedule& schedule, const RunControl& control);

/// The snapshots a run keeps for run.h5 and its checkpoints. `Snapshot` has a `double time` and
/// lists each of its arrays once, `static void for_each_array(S& s, F&& f)` calling
/// f(name, values, units, columns): run.h5 writes them as /snapshots/NNNN/<name> (with the
/// snapshot's time and R/v_e-normalised time as attributes), a checkpoint keeps them.
template <class Snapshot>
struct SnapshotSeries {
  std::vector<Snapshot> snapshots;
  double time_unit = 1;  ///< R/v_e [t]

  static std::string group(std::size_t k) { return fmt::format("/snapshots/{:04d}", k); }

  void write_snapshots(Hdf5File& h5) const {
    for (std::size_t k = 0; k < snapshots.size(); ++k) {
      const Snapshot& s = snapshots[k];
      const std::string g = group(k);
      Snapshot::for_each_array(
          s, [&](const char* name, const auto& values, const char* units, std::size_t columns) {
            h5.write(g + "/" + name, values, units, columns);
          });
      h5.set_attribute(g, "time", s.time);
      h5.set_attribute(g, "t_normalized", s.time / time_unit);
    }
  }

  /// Saved or restored under snapshots/count and snapshots/NNNN/.
  void archive_snapshots(StateArchive archive) {
    std::uint64_t n = snapshots.size();
    archive.field("snapshots/count", n);
    snapshots.resize(static_cast<std::size_t>(n));
    for (std::size_t k = 0; k < snapshots.size(); ++k) {
      Snapshot& s = snapshots[k];
      StateArchive g = archive.group(fmt::format("snapshots/{:04d}", k));
      g.field("time", s.time);
      Snapshot::for_each_array(s, [&](const char* name, auto& values, const char*, std::size_t) {
        g.field(name, values);
      });
    }
  }
};

/// The final fragments seen from the cells, as ParaView colours them: for every cell the id,
/// the type (FragmentType's value: 0 spanning, 1 inner_surface, 2 outer_surface, 3 bulk) and the
/// powder flag of its fragment.
struct CellFragmentFields {
  std::vector<std::int64_t> fragment, type;
  std::vector<std::uint8_t> powder;
};
CellFragmentFields cell_fragment_fields(const FragmentAnalysis& fragments);

/// The fragment table under /fragments: cell_fragment, cell_type, cell_powder (per cell), mass,
/// n_cells, type, powder, center_of_mass, velocity (per fragment; layout in docs/output.md).
void write_fragment_table(Hdf5File& file, const FragmentAnalysis& fragments);

/// How fragments.png colours the fragments (run.fragment_colours).
enum class FragmentColours { type, fragment };
FragmentColours fragment_colours_from_config(const Config& config);

/// The final state as people look at it: every cell at its original position, coloured by its
/// fragment's type (one hue per type, the fragments of a type told apart by their shade; powder
/// dark grey; a legend) or by fragment (one colour each, powder dark grey); the cracks between
/// fragments as thick dark lines.
void draw_fragments_png(const std::string& path, const RingMesh& mesh,
                        const FragmentAnalysis& fragments, const std::string& title,
                        FragmentColours colours = FragmentColours::type);

}  // namespace ringfrag
