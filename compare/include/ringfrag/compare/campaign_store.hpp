// SPDX-License-Identifier: GPL-3.0-or-later
// What a campaign keeps of each finished run, and where: the per-rank journals (the record,
// appended as each run ends) and store.h5 (rewritten from the journals). Layout: docs/campaigns.md.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "ringfrag/common/run_result.hpp"

namespace ringfrag::compare {

struct SweepPlan;

/// One run of the grid.
struct SweepPoint {
  std::size_t run_id = 0;
  std::size_t thickness_index = 0, rate_index = 0, realization = 0;
  double thickness = 0, rate = 0;  ///< ΔR/R and the normalised rate ε̇R/v_e
  std::uint64_t seed = 0;          ///< lattice.seed and beam.threshold_seed of the run
};

/// A finished run as the campaign keeps it: its summary without the machine-dependent
/// performance figures (so that the store does not depend on where or how often a campaign was
/// resumed; the wall time is kept apart) and its fragment list.
struct RunRecord {
  SweepPoint point;
  RunSummary summary;
  std::vector<double> fragment_mass;       ///< every fragment's mass
  std::vector<std::int8_t> fragment_type;  ///< FragmentType as an integer (0 spanning … 3 bulk)
  std::vector<std::uint8_t> fragment_powder;
  double mean_cell_mass = 0;  ///< total mass / number of cells
  double wall_time_s = 0;     ///< of the run (machine-dependent)
};

/// The fragment summary of a record, rebuilt from its fragment list exactly as the run built it.
FragmentSummary summarize_record(const RunRecord& record);

/// The record of a run that has just finished.
RunRecord make_record(const SweepPoint& point, const RunResult& result);

/// Append-only journal of one rank, DIR/journal.<rank>.jsonl: each finished run is one JSON
/// line, written with a single write() and fsync'ed, so a kill leaves at most one incomplete last
/// line (cut off when the journal is opened again). Thread-safe.
class Journal {
 public:
  explicit Journal(const std::string& path);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  void append(const RunRecord& record);

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mutex_;
};

/// Every finished run found in DIR's journals (a line cut short by a kill is ignored).
std::map<std::size_t, RunRecord> read_journals(const std::string& dir);

/// Writes store.h5 atomically from the finished runs, in run_id order (format version 2: the
/// column /runs/n_links_broken holds the links broken by either method).
void write_store(const std::string& path, const SweepPlan& plan,
                 const std::map<std::size_t, RunRecord>& runs);
/// Reads the runs back from a store of version 2, or of version 1 (before the links were named
/// alike: DEM summaries with n_beams, n_beams_broken).
std::map<std::size_t, RunRecord> read_store(const std::string& path);

}  // namespace ringfrag::compare
