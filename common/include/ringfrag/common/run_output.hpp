// SPDX-License-Identifier: GPL-3.0-or-later
// What every solver's run driver shares: the errors a run ends with, the schedule of samples,
// snapshots and the end of the run, the progress line, and the fragment products (the /fragments table of run.h5 and
// fragments.png), so that DEM and FEM results read the same.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag {

/// "42 s", "3 min 07 s", "2 h 05 min".
std::string format_duration(double seconds);

/// The time line every run follows, DEM and FEM alike (the run.* keys, SPEC §3): samples of the
/// time series every run.output_interval, run.snapshots snapshots spread evenly over [0, t_max]
/// (snapshot 0, the initial state, is written by the caller before the loop, always), and the
/// end-of-run rule: t_max at the latest, otherwise the quiet time after the last break, but
/// not before t_min. Times in the solver's unit.
class RunSchedule {
 public:
  /// From run.t_max, run.t_min, run.quiet_time, run.output_interval [R/v_e] and run.snapshots;
  /// `time_unit` = R/v_e in the solver's time unit.
  RunSchedule(const Config& config, double time_unit);

  double t_max() const { return t_max_; }
  double time_unit() const { return time_unit_; }
  /// True when a sample of the time series is due at `t` (the next one is then scheduled).
  bool sample_due(double t);
  /// True when the next of the run.snapshots snapshots is due at `t`.
  bool snapshot_due(double t) const;
  /// True after the loop when the final state still has to be written as a snapshot.
  bool final_snapshot_due() const { return n_snapshots_ > 0 && written_ < n_snapshots_; }
  /// The index of the snapshot about to be written (counts it).
  std::size_t next_snapshot() { return written_++; }
  /// "t_max" or "quiet" when the run ends at `t`, else empty. `last_break_time` < 0: no break yet.
  std::string end_reason(double t, double last_break_time) const;
  /// The latest time the run can end, given the breaks so far (for the ETA).
  double end_bound(double last_break_time) const;

 private:
  double time_unit_, t_max_, t_min_, quiet_, sample_interval_, next_sample_;
  std::size_t n_snapshots_, written_;
};

/// The progress line on stderr while a run goes (a terminal only): time, step, `detail` (e.g.
/// the broken links) and an ETA bounded by the end-of-run rule; refreshed at most twice a
/// second, looked at every 64 steps. The elapsed time counts from construction.
class ProgressLine {
 public:
  explicit ProgressLine(bool enabled);
  /// Whether to redraw after `step` (cheap: reads the clock every 64 steps only).
  bool due(std::uint64_t step);
  void show(std::uint64_t step, double t, const RunSchedule& schedule, double last_break_time,
            const std::string& detail);
  /// Erases the line.
  void finish();

 private:
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_;
};

/// The fragment table under /fragments: cell_fragment, mass, n_cells, type, powder,
/// center_of_mass, velocity (layout in docs/output.md).
void write_fragment_table(Hdf5File& file, const FragmentAnalysis& fragments);

/// The final state as people look at it: every cell at its original position, coloured by
/// fragment, powder dark grey.
void draw_fragments_png(const std::string& path, const RingMesh& mesh, const FragmentAnalysis& fragments,
                        const std::string& title);

}  // namespace ringfrag
