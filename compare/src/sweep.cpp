// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/compare/sweep.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "ringfrag/common/checkpoint.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/compare/refinement.hpp"

namespace ringfrag::compare {

namespace {

/// Every parameter except those that cannot change a result: the method's (e.g. threads), the
/// campaign's workers, store interval and kept states (they keep more of some runs, they change
/// none), the analysis's (it can be redone with other choices)
/// and the comparison's (its tolerances and pictures: an arm's campaign is the same without).
bool affects_results(const std::string& key, const Method& method) {
  for (const std::string& k : method.keys_without_effect)
    if (key == k) return false;
  for (const std::string& k : restart_keys_without_effect())
    if (key == k) return false;
  return key != "sweep.workers" && key != "sweep.store_interval" && key != "sweep.keep_states" &&
         key.rfind("analysis.", 0) != 0 && key.rfind("compare.", 0) != 0;
}

ConfigError another_configuration(const std::string& dir, const std::string& key,
                                  const std::string& there, const std::string& here) {
  return ConfigError(
      "--out", fmt::format("{} holds a sweep with another configuration ({} = {} there, {} here); "
                           "use another --out directory or the same configuration",
                           dir, key, there, here));
}

/// Refuses DIR when its sweep.toml (the configuration as given, before the campaign's
/// preparation) differs from `config` in a key that can change a result.
void check_recorded_configuration(const Config& config, const std::string& dir,
                                  const Method& method) {
  const std::string path = dir + "/sweep.toml";
  if (!std::filesystem::exists(path)) return;
  (void)recorded_campaign_id(path);  // an edited sweep.toml is refused, naming it
  const Config previous = load_config(config.registry(), path, {});
  for (const auto& spec : config.registry().specs()) {
    if (!affects_results(spec.name, method)) continue;
    if (previous.value_text(spec.name) != config.value_text(spec.name))
      throw another_configuration(dir, spec.name, previous.value_text(spec.name),
                                  config.value_text(spec.name));
  }
}

/// Refuses DIR when a journal's header holds another identity (a key missing there, written by
/// a version that did not have it, counts as its default), and when journals without a header
/// (of an earlier version) are there but no sweep.toml says which campaign they belong to.
void check_journal_identity(const JournalContents& journals, const CampaignIdentity& identity,
                            const Config& defaults, const std::string& dir, bool recorded) {
  for (const JournalFile& file : journals.files) {
    if (!file.identity) {
      if (!recorded && file.run_lines > 0)
        throw ConfigError(
            "--out", fmt::format("{} holds runs of an unknown campaign ({} has no campaign header "
                                 "and sweep.toml is missing); use another --out directory",
                                 dir, file.path));
      continue;
    }
    for (const auto& [key, here] : identity) {
      const auto it = file.identity->find(key);
      const std::string there = it != file.identity->end() ? it->second : defaults.value_text(key);
      if (there != here) throw another_configuration(dir, key, there, here);
    }
  }
}

/// The message of an exception on one line, as the journal keeps a reason.
std::string one_line(const char* what) {
  std::string text(what);
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  return text;
}

/// One attempt at a run: its result, or why it failed.
struct Attempt {
  std::optional<RunResult> result;
  RunFailure failure;
};

/// Runs `run_config` once. An InstabilityError or any other std::exception is a failure of this
/// run; a ConfigError (the same for every run) and RunInterrupted (the user's) propagate: they
/// stop the campaign.
Attempt attempt_run(const Method& method, const Config& run_config) {
  RunControl control;
  control.keep_outputs = false;
  control.communicator = Communicator::self;  // a campaign spreads runs, not cells
  try {
    return {method.run(run_config, control), {}};
  } catch (const ConfigError&) {
    throw;
  } catch (const RunInterrupted&) {
    throw;
  } catch (const InstabilityError& e) {
    return {std::nullopt, {FailureKind::instability, one_line(e.what())}};
  } catch (const std::exception& e) {
    return {std::nullopt, {FailureKind::error, one_line(e.what())}};
  }
}

std::string format_eta(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  if (s < 90) return fmt::format("{:.0f} s", s);
  if (s < 5400) return fmt::format("{:.0f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}

}  // namespace

CampaignIdentity campaign_identity(const Config& prepared, const Method& method) {
  CampaignIdentity identity;
  for (const auto& spec : prepared.registry().specs())
    if (affects_results(spec.name, method))
      identity.emplace_back(spec.name, prepared.value_text(spec.name));
  return identity;
}

namespace {

/// Runs one set-up step on every rank and agrees on its outcome (SweepOptions::agree, collective
/// like a barrier): every rank ends with the same error, said once by rank 0, and no MPI abort.
void agreed(const SweepOptions& options, const std::function<void()>& step) {
  std::exception_ptr failure;
  try {
    step();
  } catch (...) {
    failure = std::current_exception();
  }
  if (options.agree)
    options.agree(failure);
  else if (failure)
    std::rethrow_exception(failure);
}

/// One session of a campaign in DIR: its set-up, its passes (the grid's, then one per
/// refinement round) and its end. Each step is one member; the state they share (the plan, the
/// journal, the runs done before, the counters of this session) is the object's.
class SweepSession {
 public:
  SweepSession(const Config& campaign_config, const std::string& dir, const MethodRegistry& methods,
               SweepOptions options)
      : campaign_config_(campaign_config),
        dir_(dir),
        options_(std::move(options)),
        parameters_(read_parameters<SweepParameters>(campaign_config)),
        plan_(SweepPlan::from_parameters(parameters_)),
        method_(methods.find(plan_.method)) {
    if (parameters_.retry_halved_step && !method_.scale_time_step)
      throw ConfigError("sweep.retry_halved_step",
                        fmt::format("method {} has no time-step safety factor to halve; set it "
                                    "to false",
                                    method_.name));
  }

  /// Claims DIR, checks it holds no other campaign, prepares the campaign (once, e.g. the
  /// wave-speed probe), records its configuration and opens this rank's journal.
  void set_up();
  /// Runs every pass; throws what stopped the campaign (ConfigError, RunInterrupted, …).
  void run_passes();
  /// The outcome; on rank 0 also store.h5 and timing.json.
  SweepOutcome finish();
  /// What a stop leaves: the runs kept in the journals (read on rank 0) and how to go on.
  std::string interrupted_message() const;

 private:
  void plan_pass(bool first_pass);
  void run_pass();
  void work();
  std::optional<FailedRun> run_point(const SweepPoint& point);
  void journal_finished(const RunRecord& record, const RunResult& result);
  void rerun_for_state(const RunRecord& journalled);
  void report(long index, std::size_t n_failed_here);
  unsigned n_workers() const;

  const Config& campaign_config_;
  const std::string dir_;
  const SweepOptions options_;
  const SweepParameters parameters_;
  SweepPlan plan_;  ///< the grid's; with sweep.refine extended by the rounds runs determine
  const Method& method_;
  std::chrono::steady_clock::time_point start_;  ///< when the runs began (after the set-up)

  DirectoryLock directory_lock_;  ///< rank 0 owns DIR for the whole sweep
  std::optional<Config> prepared_;
  CampaignIdentity identity_;
  JournalContents journals_;  ///< of this pass: read again before each
  std::optional<Journal> journal_;
  std::size_t finished_before_ = 0, failed_before_ = 0;

  std::vector<SweepPoint> pending_;  ///< the runs of this pass
  long n_pending_ = 0;
  std::atomic<long> local_next_{0}, done_here_{0};
  std::chrono::steady_clock::time_point pass_start_, last_store_, last_log_;
  std::mutex store_mutex_;
  std::exception_ptr failure_;  ///< what stops the campaign; under failure_mutex_
  std::mutex failure_mutex_;
  std::vector<FailedRun> failed_here_;  ///< failed runs of this rank; under failure_mutex_
  std::size_t runs_this_session_ = 0;
};

void SweepSession::set_up() {
  // Rank 0 checks the configuration as given against sweep.toml before anything expensive.
  const std::string recorded_configuration = dir_ + "/sweep.toml";
  bool recorded = false;
  agreed(options_, [&] {
    if (options_.rank != 0) return;
    directory_lock_ = claim_output_dir(dir_, OutputKind::campaign);
    recorded = std::filesystem::exists(recorded_configuration);
    check_recorded_configuration(campaign_config_, dir_, method_);
  });  // the directory exists for everyone

  agreed(options_, [&] {
    // Whatever every run would otherwise redo (the wave-speed probe), done once for the
    // campaign: part of its identity.
    prepared_ =
        method_.prepare_campaign ? method_.prepare_campaign(campaign_config_) : campaign_config_;
    identity_ = campaign_identity(*prepared_, method_);
    // The id the campaign began with (sweep.toml's, checked: an edited file is refused), so that
    // a version that knows more parameters continues the same campaign; else this identity's.
    const std::string begun = std::filesystem::exists(recorded_configuration)
                                  ? recorded_campaign_id(recorded_configuration)
                                  : std::string();
    plan_.campaign_id = begun.empty() ? campaign_id(identity_) : begun;
    // What is left to do; every rank computes the same list before anyone appends. A failed run
    // is done (deterministic: it would fail again) unless the caller asks for it again. An
    // invalid journal line is no run done: it is reported and its run is done again. The
    // refinement's rounds so far are rebuilt from the finished runs (refinement.hpp).
    journals_ = extend_refinement(plan_, dir_);
    if (options_.rank == 0) {
      check_journal_identity(journals_, identity_, Config(prepared_->registry()), dir_, recorded);
      if (!recorded)
        write_text_file(
            recorded_configuration,
            recorded_configuration_text(provenance_toml_header(current_provenance()),
                                        plan_.campaign_id, campaign_config_.to_toml(true)));
      for (const JournalFile& file : journals_.files)
        for (const std::string& warning : journal_warnings(file, plan_.campaign_id))
          std::fprintf(stderr, "%s\n", warning.c_str());
    }
  });
  // Every rank's journal opens only once every check passed (rank 0 wrote its header first).
  agreed(options_, [&] {
    journal_.emplace(fmt::format("{}/journal.{}.jsonl", dir_, options_.rank), identity_,
                     plan_.campaign_id);
  });
  if (options_.started) options_.started();
  finished_before_ = journals_.runs.finished.size();
  failed_before_ = options_.retry_failed ? 0 : journals_.runs.failed.size();
}

void SweepSession::plan_pass(bool first_pass) {
  // A run of sweep.keep_states that finished earlier without its state file (the key was added
  // on resuming, or the sweep was killed between the journal line and the file) runs again for
  // its state alone: runs are deterministic, so the state is that of its journalled record
  // (checked before it is written). These come first: a handful of runs whose states the user
  // asked for now, before what is left of the grid. Failed runs are retried in the first pass
  // only (a refinement round's failures are this session's).
  const CampaignRuns& before = journals_.runs;
  pending_.clear();
  if (first_pass)
    for (const SweepPoint& p : plan_.points)
      if (plan_.keeps_state(p) && before.finished.count(p.run_id) &&
          !std::filesystem::exists(kept_state_path(dir_, p)))
        pending_.push_back(p);
  for (const SweepPoint& p : plan_.points)
    if (!before.finished.count(p.run_id) &&
        ((first_pass && options_.retry_failed) || !before.failed.count(p.run_id)))
      pending_.push_back(p);
  n_pending_ = static_cast<long>(pending_.size());
  local_next_ = 0;
  done_here_ = 0;
  pass_start_ = std::chrono::steady_clock::now();
}

void SweepSession::journal_finished(const RunRecord& record, const RunResult& result) {
  journal_->append(record);
  if (plan_.keeps_state(record.point))
    write_kept_state(kept_state_path(dir_, record.point), record, method_.name, result);
}

void SweepSession::rerun_for_state(const RunRecord& journalled) {
  // A finished run again, for its kept state only: nothing is journalled, and the state is kept
  // only when the run repeats its record (else the record stays and the state is not written).
  Config run_config = plan_.run_config(*prepared_, journalled.point);
  if (journalled.time_step_factor != 1.0)
    run_config = method_.scale_time_step(run_config, journalled.time_step_factor);
  const Attempt attempt = attempt_run(method_, run_config);
  const char* why = nullptr;
  if (!attempt.result)
    why = "it failed";
  else if (RunRecord again = make_record(journalled.point, *attempt.result);
           !same_outcome(again, journalled))
    why = "its outcome differs from its journal record";
  else
    write_kept_state(kept_state_path(dir_, journalled.point), again, method_.name, *attempt.result);
  if (why)
    std::fprintf(stderr,
                 "ringfrag: warning: run %zu was run again for its kept state, but %s; "
                 "state not kept\n",
                 journalled.point.run_id, why);
}

std::optional<FailedRun> SweepSession::run_point(const SweepPoint& point) {
  // One grid point to its end, journalled: a record (from the retry at the halved time step if
  // the first attempt failed and sweep.retry_halved_step asks for it) or a failure.
  const CampaignRuns& before = journals_.runs;
  if (const auto journalled = before.finished.find(point.run_id);
      journalled != before.finished.end()) {
    rerun_for_state(journalled->second);
    return std::nullopt;
  }
  const auto started = std::chrono::steady_clock::now();
  const Config run_config = plan_.run_config(*prepared_, point);
  const Attempt attempt = attempt_run(method_, run_config);
  if (attempt.result) {
    journal_finished(make_record(point, *attempt.result), *attempt.result);
    return std::nullopt;
  }
  FailedRun failed{point, attempt.failure, std::nullopt, 0.0};
  if (parameters_.retry_halved_step) {
    const Attempt retry =
        attempt_run(method_, method_.scale_time_step(run_config, kRetryTimeStepFactor));
    if (retry.result) {
      RunRecord record = make_record(point, *retry.result);
      record.time_step_factor = kRetryTimeStepFactor;
      journal_finished(record, *retry.result);
      return std::nullopt;
    }
    failed.retry = retry.failure;
  }
  failed.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  journal_->append(failed);
  return failed;
}

void SweepSession::report(long index, std::size_t n_failed_here) {
  // Rank 0 sees the runs handed out (its own and, under MPI, everybody's); its failed runs are
  // its own (under MPI every rank journals its own).
  const long done = ++done_here_;
  if (options_.rank != 0) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - pass_start_).count();
  const long handed = std::min(n_pending_, std::max(done, index + 1));
  const double rate = static_cast<double>(handed) / elapsed;
  const std::string eta = format_eta(static_cast<double>(n_pending_ - handed) / rate);
  if (options_.progress) {
    std::fprintf(stderr,
                 "\r  sweep: %zu of %zu runs done before (%zu failed), %ld of %ld started "
                 "now (%zu failed), ETA %s    ",
                 finished_before_ + failed_before_, plan_.points.size(), failed_before_, handed,
                 n_pending_, n_failed_here, eta.c_str());
    std::fflush(stderr);
  }
  std::lock_guard<std::mutex> lock(store_mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (!options_.progress && options_.log_interval_s > 0 &&
      std::chrono::duration<double>(now - last_log_).count() >= options_.log_interval_s) {
    std::fprintf(stderr,
                 "sweep: %zu of %zu runs done before (%zu failed), %ld of %ld started now "
                 "(%zu failed), %s elapsed; the rest in about %s at this pace\n",
                 finished_before_ + failed_before_, plan_.points.size(), failed_before_, handed,
                 n_pending_, n_failed_here, format_eta(elapsed).c_str(), eta.c_str());
    std::fflush(stderr);
    last_log_ = std::chrono::steady_clock::now();
  }
  if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_store_).count() >
      parameters_.store_interval) {
    write_store(dir_ + "/store.h5", plan_, read_journals(dir_, plan_).runs);
    last_store_ = std::chrono::steady_clock::now();
  }
}

void SweepSession::work() {
  omp_set_num_threads(1);
  while (true) {
    {
      std::lock_guard<std::mutex> lock(failure_mutex_);
      if (failure_) return;
    }
    // Indices into the pending runs, from rank 0 under MPI, else from a local counter.
    long index = -1;
    if (options_.next_index) {
      index = options_.next_index(n_pending_);
    } else {
      const long k = local_next_.fetch_add(1);
      index = k < n_pending_ ? k : -1;
    }
    if (index < 0 || index >= n_pending_) return;
    const SweepPoint& point = pending_[static_cast<std::size_t>(index)];
    std::size_t n_failed_here = 0;
    try {
      std::optional<FailedRun> failed = run_point(point);
      std::lock_guard<std::mutex> lock(failure_mutex_);
      if (failed) failed_here_.push_back(std::move(*failed));
      n_failed_here = failed_here_.size();
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex_);
      if (!failure_) failure_ = std::current_exception();
      return;
    }
    report(index, n_failed_here);
  }
}

unsigned SweepSession::n_workers() const {
  if (options_.n_ranks != 1) return 1;
  return parameters_.workers > 0 ? static_cast<unsigned>(parameters_.workers)
                                 : std::max(1u, std::thread::hardware_concurrency());
}

void SweepSession::run_pass() {
  runs_this_session_ += pending_.size();
  std::vector<std::thread> threads;
  for (unsigned w = 1; w < n_workers(); ++w) threads.emplace_back([this] { work(); });
  work();
  for (auto& t : threads) t.join();
  if (options_.finish) options_.finish();
  if (options_.progress && options_.rank == 0) std::fprintf(stderr, "\r%120s\r", "");
  if (failure_) std::rethrow_exception(failure_);
  if (options_.barrier) options_.barrier();  // every journal is complete
}

void SweepSession::run_passes() {
  // One pass: the grid (what is left of it), then with sweep.refine one per refinement round,
  // each planned alike by every rank from every rank's complete journal.
  plan_pass(true);
  start_ = last_store_ = last_log_ = pass_start_;
  run_pass();
  while (plan_.refine) {
    journals_ = extend_refinement(plan_, dir_);
    plan_pass(false);
    if (pending_.empty()) break;  // every rank sees the same: the refinement is done
    if (options_.rank == 0 && (options_.progress || options_.log_interval_s > 0)) {
      std::fprintf(stderr, "%ssweep: refinement round %zu: %ld runs\n",
                   options_.progress ? "\r" : "", plan_.rounds, n_pending_);
      std::fflush(stderr);
    }
    run_pass();
  }
}

std::string SweepSession::interrupted_message() const {
  std::string kept;
  if (options_.rank == 0) {
    const CampaignRuns runs = read_journals(dir_, plan_).runs;
    kept = fmt::format("{} of {} runs of the campaign are kept in the journals of {} ({} failed)",
                       runs.done(), plan_.points.size(), dir_, runs.failed.size());
  } else {
    kept = fmt::format("the finished runs of the campaign are kept in the journals of {}", dir_);
  }
  return "interrupted: " + kept +
         "; the same command continues it (the runs that were in flight are done again)";
}

SweepOutcome SweepSession::finish() {
  SweepOutcome outcome;
  outcome.runs_planned = plan_.points.size();
  outcome.runs_finished_before = finished_before_;
  outcome.runs_failed_before = failed_before_;
  outcome.runs_this_session = runs_this_session_;
  outcome.failures_this_session = std::move(failed_here_);
  if (options_.rank != 0) return outcome;
  const CampaignRuns runs = read_journals(dir_, plan_).runs;
  outcome.runs_failed = runs.failed.size();
  write_store(dir_ + "/store.h5", plan_, runs);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  // The wall time of the last session that ran something: a resume of a finished campaign (or
  // one that only re-analyses it) keeps the timing of the session that did the work.
  if (runs_this_session_ > 0 || !std::filesystem::exists(dir_ + "/timing.json"))
    write_json_file(dir_ + "/timing.json", {{"wall_time_s", wall},
                                            {"runs_this_session", runs_this_session_},
                                            {"ranks", options_.n_ranks},
                                            {"workers_per_rank", n_workers()}});
  return outcome;
}

}  // namespace

SweepOutcome run_sweep(const Config& campaign_config, const std::string& dir,
                       const MethodRegistry& methods, SweepOptions options) {
  SweepSession session(campaign_config, dir, methods, std::move(options));
  session.set_up();
  try {
    session.run_passes();
  } catch (const RunInterrupted&) {
    // A run's "no results written" is not the campaign's: its finished runs are kept.
    throw RunInterrupted(session.interrupted_message());
  }
  return session.finish();
}

}  // namespace ringfrag::compare
