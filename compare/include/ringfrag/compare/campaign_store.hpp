// SPDX-License-Identifier: GPL-3.0-or-later
// What a campaign keeps of each finished or failed run, and where: the per-rank journals (the
// record, appended as each run ends) and store.h5 (rewritten from the journals). Layout:
// docs/campaigns.md.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ringfrag/common/checksum.hpp"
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
  /// The method's time-step safety factor relative to the configured one: 1, or
  /// kRetryTimeStepFactor when the run succeeded only on its retry (sweep.retry_halved_step).
  double time_step_factor = 1;
};

/// The time-step factor of the one retry of a failed run under sweep.retry_halved_step.
inline constexpr double kRetryTimeStepFactor = 0.5;

/// Why a run threw: InstabilityError (NaN or blow-up) or any other std::exception (std::bad_alloc
/// included). ConfigError and RunInterrupted are no run failures: they stop the campaign.
enum class FailureKind { instability, error };
/// "instability" or "error", as in the journal and the store.
const char* failure_kind_name(FailureKind kind);

/// One failed attempt at a run.
struct RunFailure {
  FailureKind kind = FailureKind::error;
  std::string reason;  ///< the exception's message, on one line
};

/// A run of the grid that failed: it counts as done (a resumed sweep does not retry it unless
/// asked to: SweepOptions::retry_failed) and the analysis reports it next to its grid point.
struct FailedRun {
  SweepPoint point;
  RunFailure failure;               ///< at the configured time step
  std::optional<RunFailure> retry;  ///< at kRetryTimeStepFactor of it (sweep.retry_halved_step)
  double wall_time_s = 0;           ///< of all attempts (machine-dependent)
};

/// The failure fields of the journal line and of the store: {"failure", "reason"} and, when the
/// run was retried, "retry" {"time_step_factor", "failure", "reason"}. One place for both edges.
nlohmann::json failure_json(const FailedRun& run);
/// Reads them back into `run` (the point and the wall time are the caller's).
void read_failure_json(const nlohmann::json& j, FailedRun& run);

/// The runs of a campaign that are done: finished or failed, each run id in at most one of the
/// two (a finished record supersedes any failure of the same run, whichever was written first).
struct CampaignRuns {
  std::map<std::size_t, RunRecord> finished;
  std::map<std::size_t, FailedRun> failed;

  /// Adds a finished run, dropping a failure recorded for it.
  void add(RunRecord record);
  /// Adds a failure unless the run has finished; replaces an earlier failure of the same run.
  void add(FailedRun failure);
  /// Adds every run of `other` by the two rules above.
  void merge(CampaignRuns other);
  std::size_t done() const { return finished.size() + failed.size(); }
};

/// The fragment summary of a record, rebuilt from its fragment list exactly as the run built it.
FragmentSummary summarize_record(const RunRecord& record);

/// The record of a run that has just finished.
RunRecord make_record(const SweepPoint& point, const RunResult& result);

/// The outcome of two records is the same: fragment lists, mean cell mass, steps and broken links
/// (what a deterministic run repeats bit for bit; the wall time is not compared).
bool same_outcome(const RunRecord& a, const RunRecord& b);

/// DIR/states/t<thickness index>_r<rate index>.h5, where a run of sweep.keep_states keeps its
/// final state.
std::string kept_state_path(const std::string& dir, const SweepPoint& point);

/// Writes the final state of a finished run (`result`, and `record`, its record) atomically to
/// `path` (layout: docs/campaigns.md):
/// /cells/vertices (the cells' polygons in their original positions, N × 2 [l0]),
/// /cells/offsets (n_cells + 1: cell c is vertices offsets[c] … offsets[c+1]−1),
/// /cells/fragment (each cell's fragment), /fragments/type (FragmentType: 0 spanning, 1 inner
/// surface, 2 outer surface, 3 bulk), /fragments/powder, /fragments/mass [solver mass unit];
/// root attributes thickness, strain_rate (normalised), seed, realization, method, run_id,
/// thickness_index, rate_index, mean_cell_mass.
void write_kept_state(const std::string& path, const RunRecord& record, const std::string& method,
                      const RunResult& result);

/// A campaign's identity: every resolved parameter that can change a result, after the method's
/// campaign preparation (so the measured wave speed is one of them), as (key, TOML value text) in
/// declaration order. The first line of every journal, {"campaign": {key: text, …}}, keeps it.
using CampaignIdentity = std::vector<std::pair<std::string, std::string>>;

/// The campaign's identity as 16 hex digits: the CRC-64 (ECMA-182, as xz) of its identity as the
/// journal header holds it ({key: text, …}, serialised with sorted keys) when the campaign
/// began. Every journal header and line, the store and sweep.toml carry it; a campaign resumed
/// by a version that knows more parameters keeps the id it began with (sweep.toml's).
std::string campaign_id(const CampaignIdentity& identity);

/// sweep.toml as written by the sweep: `header` (the provenance comment), then the comment line
/// "# campaign ID, checksum CRC of what follows …", then `body` (the configuration as given).
std::string recorded_configuration_text(const std::string& header, const std::string& id,
                                        const std::string& body);

/// The campaign id recorded in the sweep.toml at `path`; empty for a file written before
/// campaigns had one. Throws ConfigError(path, "… was changed after the campaign began …") when
/// the text after the campaign line no longer has its recorded checksum.
std::string recorded_campaign_id(const std::string& path);

/// Append-only journal of one rank, DIR/journal.<rank>.jsonl: the campaign's identity as its first
/// line ({"campaign": {…}, "campaign_id": ID, "check": CRC}), then each finished or failed run as
/// one JSON line carrying "campaign_id" and "check" (text_checksum of the line without it; the
/// header's likewise), each written with
/// a single write() and fsync'ed, so a kill leaves at most one incomplete last line (cut off when
/// the journal is opened again). Thread-safe.
class Journal {
 public:
  /// Opens the journal at `path` for the campaign `id` (empty: campaign_id(identity)); a new (or
  /// empty) one begins with the header line of `identity` and `id`. A journal of an earlier
  /// version (no header) is appended to as it is.
  Journal(const std::string& path, const CampaignIdentity& identity, std::string id = {});
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  void append(const RunRecord& record);
  void append(const FailedRun& failure);  ///< a line with "status": "failed"

 private:
  void append_line(const std::string& line);
  void append_checked(nlohmann::json line);
  std::string path_;
  std::string campaign_id_;
  int fd_ = -1;
  std::mutex mutex_;
};

/// What one journal file held.
struct JournalFile {
  std::string path;
  /// The campaign of its header line; empty for a journal written before journals had one.
  std::optional<std::map<std::string, std::string>> identity;
  /// The campaign id of its header line; empty for a journal written before headers had one.
  std::string campaign_id;
  std::size_t run_lines = 0;      ///< lines of runs, valid or not (a line cut short by a kill not)
  std::size_t invalid_lines = 0;  ///< of those, the ones skipped
  std::string first_invalid;      ///< "line N: reason" of the first one skipped
  /// Lines of refinement runs (sweep.refine) beyond the plan they were read with: not invalid,
  /// not read (extend_refinement reads them again once the plan holds their round).
  std::size_t beyond_plan_lines = 0;
  /// Lines of another campaign (their campaign_id is not the plan's, or — with the plan's id
  /// unknown — not their journal header's): ignored, not invalid; their runs are not done.
  std::size_t foreign_lines = 0;
  std::string foreign_campaign;  ///< the campaign id of the first of them
};

/// The runs of DIR's journals and what each journal file held.
struct JournalContents {
  CampaignRuns runs;
  std::vector<JournalFile> files;  ///< in rank order
};

/// Every finished and failed run found in DIR's journals, journal by journal in rank order, each
/// line checked against `plan`: a line of another campaign (its campaign_id is not
/// plan.campaign_id, or with that empty not its journal header's) is counted in foreign_lines and
/// not read; a line is valid when it parses, its check (where it has one) is its checksum, a
/// line without campaign_id or check is in a journal whose header has none (written before
/// lines carried them), its run_id is one of the plan's
/// (with sweep.refine, a run_id beyond the grid and the plan is counted in beyond_plan_lines),
/// its thickness, rate, realization and seed are those of that run of the plan, and a finished
/// run's fragment arrays have one length, finite non-negative masses and known fragment types.
/// Invalid lines are skipped and counted (their runs are not done); a last line cut short by a
/// kill is ignored without counting. Of several failure lines of one run the last read is kept.
/// Never throws for what a file holds (only when a journal cannot be read at all).
JournalContents read_journals(const std::string& dir, const SweepPlan& plan);

/// The warnings about one journal file, one line each: "ringfrag: warning: FILE: N invalid
/// journal line(s) skipped (the first, line K: REASON)" and "ringfrag: warning: FILE: N journal
/// line(s) of another campaign ignored (campaign X; this campaign is Y)" (Y: `campaign`, or the
/// journal header's when that is empty); none when it has neither.
std::vector<std::string> journal_warnings(const JournalFile& file, const std::string& campaign);

/// Writes store.h5 atomically from the finished runs (/runs, in run_id order) and the failed ones
/// (/failed_runs), format version 3, with plan.campaign_id (where known) as /campaign_id.
void write_store(const std::string& path, const SweepPlan& plan, const CampaignRuns& runs);
/// Reads the runs back from a store of version 3; or of version 2 or 1 (no failed runs; version 1
/// before the links were named alike: DEM summaries with n_beams, n_beams_broken).
CampaignRuns read_store(const std::string& path);
/// The campaign id a store was written for (/campaign_id); empty for a store written before
/// stores had one.
std::string store_campaign_id(const std::string& path);

}  // namespace ringfrag::compare
