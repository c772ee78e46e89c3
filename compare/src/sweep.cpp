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
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/compare/calibration.hpp"
#include "ringfrag/compare/comparison.hpp"
#include "ringfrag/compare/refinement.hpp"

namespace ringfrag::compare {

void declare_sweep_parameters(ParameterRegistry& r, const std::vector<std::string>& method_names) {
  const bool has_dem =
      std::find(method_names.begin(), method_names.end(), "dem") != method_names.end();
  r.declare_string("sweep.method", has_dem || method_names.empty() ? "dem" : method_names.front(),
                   "solver of every run of the campaign", method_names);
  r.declare_real_list("sweep.thicknesses", {0.1, 0.3}, "1", "relative thicknesses dR/R of the grid",
                      Range{0.0, 1.0, true, false});
  r.declare_real_list("sweep.strain_rates", {0.002, 0.005, 0.02, 0.1, 0.5, 2.0}, "1",
                      "normalised strain rates eps_dot R / v_e of the grid",
                      Range{0.0, 1000.0, true, false});
  r.declare_integer("sweep.realizations", 4, "", "random lattices per grid point",
                    Range{1.0, 1e6, false, false});
  r.declare_integer("sweep.seed", 1, "", "seed of realisation 0 (realisation k uses seed + k)",
                    Range{0.0, 9.007199254740992e15, false, false});
  r.declare_integer("sweep.workers", 0, "",
                    "runs in parallel on this process without MPI (0 = all cores)",
                    Range{0.0, 1024.0, false, false});
  r.declare_real("sweep.store_interval", 60.0, "s",
                 "how often store.h5 is rewritten during the sweep", Range{0.0, {}, true, false});
  r.declare_boolean("sweep.retry_halved_step", false,
                    "retry a failed run once at half the method's time-step safety factor");
  r.declare_real_list("sweep.keep_states", {}, "1",
                      "normalised rates (of sweep.strain_rates) at which realisation 0 of every "
                      "thickness keeps its final state in DIR/states",
                      Range{0.0, 1000.0, true, false});
  r.declare_boolean("sweep.refine", false,
                    "after the grid, bisect in ln rate around each characteristic rate of each "
                    "thickness until its bracket is narrower than sweep.rate_resolution");
  r.declare_real("sweep.rate_resolution", 1.15, "1",
                 "sweep.refine: the ratio upper/lower of a bracket that needs no more bisection",
                 Range{1.0, {}, true, false});
  r.declare_integer("sweep.refine_max_rounds", 8, "",
                    "sweep.refine: at most this many rounds of bisection after the grid",
                    Range{0.0, 64.0, false, false});
  r.declare_integer("analysis.rate_bootstrap_samples", 400, "",
                    "bootstrap replicates over realisations for the characteristic rates' errors",
                    Range{0.0, 1e6, false, false});
  r.declare_real("analysis.tau_min_mass", 2.0, "cells",
                 "smallest candidate lower cutoff xmin of the tau fit of the non-spanning masses "
                 "(in mean cell masses; the window is chosen above it)",
                 Range{0.0, {}, true, false});
  r.declare_integer("analysis.tau_min_tail", 50, "",
                    "fewest masses at or above a candidate xmin of the tau fit",
                    Range{3.0, 1e9, false, false});
  r.declare_integer("analysis.tau_xmin_candidates", 50, "",
                    "most candidate xmin of the tau fit (1 = the window starts at the first mass "
                    "at or above analysis.tau_min_mass)",
                    Range{1.0, 1e9, false, false});
  r.declare_integer("analysis.tau_bootstrap", 50, "",
                    "synthetic data sets of the p-value of the tau fit (0 = no p-value)",
                    Range{0.0, 1e9, false, false});
}

ParameterRegistry campaign_parameter_registry(const MethodRegistry& methods) {
  ParameterRegistry r;
  declare_mesh_parameters(r);
  declare_run_parameters(r);
  for (const Method& m : methods.all())
    if (m.declare_parameters) m.declare_parameters(r);
  declare_sweep_parameters(r, methods.names());
  declare_calibration_parameters(r);
  declare_comparison_parameters(r);
  return r;
}

namespace {

void check_ascending(const std::vector<double>& v, const char* key) {
  for (std::size_t k = 1; k < v.size(); ++k)
    if (!(v[k] > v[k - 1])) throw ConfigError(key, "values must be strictly ascending");
}

}  // namespace

SweepPlan SweepPlan::from_config(const Config& c) {
  SweepPlan plan;
  plan.method = c.string("sweep.method");
  plan.thicknesses = c.real_list("sweep.thicknesses");
  plan.rates = c.real_list("sweep.strain_rates");
  check_ascending(plan.thicknesses, "sweep.thicknesses");
  check_ascending(plan.rates, "sweep.strain_rates");
  plan.realizations = static_cast<std::size_t>(c.integer("sweep.realizations"));
  plan.base_seed = static_cast<std::uint64_t>(c.integer("sweep.seed"));
  for (std::size_t t = 0; t < plan.thicknesses.size(); ++t)
    for (std::size_t r = 0; r < plan.rates.size(); ++r)
      for (std::size_t z = 0; z < plan.realizations; ++z) {
        SweepPoint p;
        p.run_id = plan.points.size();
        p.thickness_index = t;
        p.rate_index = r;
        p.realization = z;
        p.thickness = plan.thicknesses[t];
        p.rate = plan.rates[r];
        p.seed = plan.base_seed + z;
        plan.points.push_back(p);
      }
  for (const double kept : c.real_list("sweep.keep_states")) {
    // The rates are read from the same kind of text, so a rate of the grid is found exactly;
    // the relative tolerance only forgives a rate written with other digits (0.50 for 0.5).
    const auto on_grid = std::find_if(plan.rates.begin(), plan.rates.end(), [kept](double rate) {
      return std::abs(rate - kept) <= 1e-9 * rate;
    });
    if (on_grid == plan.rates.end())
      throw ConfigError("sweep.keep_states",
                        fmt::format("rate {} is not one of sweep.strain_rates [{}]", kept,
                                    fmt::join(plan.rates, ", ")));
    const auto index = static_cast<std::size_t>(on_grid - plan.rates.begin());
    if (std::find(plan.kept_rate_indices.begin(), plan.kept_rate_indices.end(), index) ==
        plan.kept_rate_indices.end())
      plan.kept_rate_indices.push_back(index);
  }
  std::sort(plan.kept_rate_indices.begin(), plan.kept_rate_indices.end());
  plan.refine = c.boolean("sweep.refine");
  plan.rate_resolution = c.real("sweep.rate_resolution");
  plan.refine_max_rounds = static_cast<std::size_t>(c.integer("sweep.refine_max_rounds"));
  plan.added.assign(plan.thicknesses.size(), {});
  return plan;
}

const std::vector<AddedRate>& SweepPlan::added_at(std::size_t t) const {
  static const std::vector<AddedRate> none;
  return t < added.size() ? added[t] : none;
}

double SweepPlan::rate(std::size_t t, std::size_t q) const {
  return q < rates.size() ? rates[q] : added_at(t).at(q - rates.size()).rate;
}

std::size_t SweepPlan::round(std::size_t t, std::size_t q) const {
  return q < rates.size() ? 0 : added_at(t).at(q - rates.size()).round;
}

std::size_t SweepPlan::run_id(std::size_t t, std::size_t q, std::size_t z) const {
  if (q < rates.size()) return (t * rates.size() + q) * realizations + z;
  return added_at(t).at(q - rates.size()).first_run_id + z;
}

std::vector<std::size_t> SweepPlan::rate_order(std::size_t t) const {
  std::vector<std::size_t> order(n_rates(t));
  for (std::size_t q = 0; q < order.size(); ++q) order[q] = q;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return rate(t, a) < rate(t, b); });
  return order;
}

void SweepPlan::add_rates(const std::vector<std::vector<double>>& new_rates) {
  ++rounds;
  added.resize(std::max(added.size(), thicknesses.size()));
  for (std::size_t t = 0; t < thicknesses.size() && t < new_rates.size(); ++t)
    for (const double r : new_rates[t]) {
      added[t].push_back({r, rounds, points.size()});
      for (std::size_t z = 0; z < realizations; ++z) {
        SweepPoint p;
        p.run_id = points.size();
        p.thickness_index = t;
        p.rate_index = n_rates(t) - 1;
        p.realization = z;
        p.thickness = thicknesses[t];
        p.rate = r;
        p.seed = base_seed + z;
        points.push_back(p);
      }
    }
}

bool SweepPlan::keeps_state(const SweepPoint& point) const {
  return point.realization == 0 && point.rate_index < rates.size() &&
         std::binary_search(kept_rate_indices.begin(), kept_rate_indices.end(), point.rate_index);
}

Config SweepPlan::run_config(const Config& campaign, const SweepPoint& p) const {
  Config c = campaign;
  c.set("ring.thickness", p.thickness);
  c.set("load.strain_rate", p.rate);
  c.set("lattice.seed", static_cast<std::int64_t>(p.seed));
  c.set("beam.threshold_seed", static_cast<std::int64_t>(p.seed));
  c.set("run.threads", std::int64_t{1});
  c.set("run.snapshots", std::int64_t{0});
  return c;
}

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

SweepOutcome run_sweep(const Config& campaign_config, const std::string& dir,
                       const MethodRegistry& methods, SweepOptions options) {
  // The grid's plan; with sweep.refine extended below by the rounds that finished runs determine.
  SweepPlan plan = SweepPlan::from_config(campaign_config);
  const Method& method = methods.find(plan.method);
  const bool retry_halved_step = campaign_config.boolean("sweep.retry_halved_step");
  if (retry_halved_step && !method.scale_time_step)
    throw ConfigError("sweep.retry_halved_step",
                      fmt::format("method {} has no time-step safety factor to halve; set it to "
                                  "false",
                                  method.name));
  // The set-up's errors are agreed between the ranks (SweepOptions::agree, collective like a
  // barrier): every rank ends with the same one, said once by rank 0, and no MPI abort.
  auto agreed = [&options](const std::function<void()>& step) {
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
  };

  // Rank 0 owns the directory for the whole sweep (a second sweep of it is refused) and checks
  // the configuration as given against sweep.toml before anything expensive.
  DirectoryLock directory_lock;
  const std::string recorded_configuration = dir + "/sweep.toml";
  bool recorded = false;
  agreed([&] {
    if (options.rank != 0) return;
    directory_lock = claim_output_dir(dir, OutputKind::campaign);
    recorded = std::filesystem::exists(recorded_configuration);
    check_recorded_configuration(campaign_config, dir, method);
  });  // the directory exists for everyone

  std::optional<Config> prepared;
  CampaignIdentity identity;
  JournalContents journals;
  std::optional<Journal> journal;
  agreed([&] {
    // Whatever every run would otherwise redo (the wave-speed probe), done once for the
    // campaign: part of its identity.
    prepared = method.prepare_campaign ? method.prepare_campaign(campaign_config) : campaign_config;
    identity = campaign_identity(*prepared, method);
    // The id the campaign began with (sweep.toml's, checked: an edited file is refused), so that
    // a version that knows more parameters continues the same campaign; else this identity's.
    const std::string begun = std::filesystem::exists(recorded_configuration)
                                  ? recorded_campaign_id(recorded_configuration)
                                  : std::string();
    plan.campaign_id = begun.empty() ? campaign_id(identity) : begun;
    // What is left to do; every rank computes the same list before anyone appends. A failed run
    // is done (deterministic: it would fail again) unless the caller asks for it again. An
    // invalid journal line is no run done: it is reported and its run is done again. The
    // refinement's rounds so far are rebuilt from the finished runs (refinement.hpp).
    journals = extend_refinement(plan, dir);
    if (options.rank == 0) {
      check_journal_identity(journals, identity, Config(prepared->registry()), dir, recorded);
      if (!recorded)
        write_text_file(
            recorded_configuration,
            recorded_configuration_text(provenance_toml_header(current_provenance()),
                                        plan.campaign_id, campaign_config.to_toml(true)));
      for (const JournalFile& file : journals.files)
        for (const std::string& warning : journal_warnings(file, plan.campaign_id))
          std::fprintf(stderr, "%s\n", warning.c_str());
    }
  });
  // Every rank's journal opens only once every check passed (rank 0 wrote its header first).
  agreed([&] {
    journal.emplace(fmt::format("{}/journal.{}.jsonl", dir, options.rank), identity,
                    plan.campaign_id);
  });
  if (options.started) options.started();
  const Config& config = *prepared;
  const CampaignRuns& before = journals.runs;  // of this pass: read again before each
  const std::size_t finished_before = before.finished.size();
  const std::size_t failed_before = options.retry_failed ? 0 : before.failed.size();
  // A run of sweep.keep_states that finished earlier without its state file (the key was added
  // on resuming, or the sweep was killed between the journal line and the file) runs again for
  // its state alone: runs are deterministic, so the state is that of its journalled record
  // (checked before it is written). These come first: a handful of runs whose states the user
  // asked for now, before what is left of the grid. Failed runs are retried in the first pass
  // only (a refinement round's failures are this session's).
  std::vector<SweepPoint> pending;
  auto plan_pass = [&](bool first_pass) {
    pending.clear();
    if (first_pass)
      for (const SweepPoint& p : plan.points)
        if (plan.keeps_state(p) && before.finished.count(p.run_id) &&
            !std::filesystem::exists(kept_state_path(dir, p)))
          pending.push_back(p);
    for (const SweepPoint& p : plan.points)
      if (!before.finished.count(p.run_id) &&
          ((first_pass && options.retry_failed) || !before.failed.count(p.run_id)))
        pending.push_back(p);
  };
  plan_pass(true);

  std::atomic<long> local_next{0};
  long n_pending = static_cast<long>(pending.size());
  std::function<long(void)> next = [&] {
    if (options.next_index) return options.next_index(n_pending);
    const long k = local_next.fetch_add(1);
    return k < n_pending ? k : -1;
  };

  const auto start = std::chrono::steady_clock::now();
  auto pass_start = start;  // of the grid's pass, then of each refinement round's
  std::atomic<long> done_here{0};
  std::mutex store_mutex;
  auto last_store = start;
  auto last_log = start;
  const double store_interval = config.real("sweep.store_interval");
  std::exception_ptr failure;  // what stops the campaign (ConfigError, RunInterrupted, …)
  std::mutex failure_mutex;
  std::vector<FailedRun> failed_here;  // failed runs of this rank; under failure_mutex

  // One grid point to its end, journalled: a record (from the retry at the halved time step if
  // the first attempt failed and sweep.retry_halved_step asks for it) or a failure.
  auto finished = [&](const RunRecord& record, const RunResult& result) {
    journal->append(record);
    if (plan.keeps_state(record.point))
      write_kept_state(kept_state_path(dir, record.point), record, method.name, result);
  };
  // A finished run again, for its kept state only: nothing is journalled, and the state is kept
  // only when the run repeats its record (else the record stays and the state is not written).
  auto rerun_for_state = [&](const RunRecord& journalled) {
    Config run_config = plan.run_config(config, journalled.point);
    if (journalled.time_step_factor != 1.0)
      run_config = method.scale_time_step(run_config, journalled.time_step_factor);
    const Attempt attempt = attempt_run(method, run_config);
    const char* why = nullptr;
    if (!attempt.result)
      why = "it failed";
    else if (RunRecord again = make_record(journalled.point, *attempt.result);
             !same_outcome(again, journalled))
      why = "its outcome differs from its journal record";
    else
      write_kept_state(kept_state_path(dir, journalled.point), again, method.name, *attempt.result);
    if (why)
      std::fprintf(stderr,
                   "ringfrag: warning: run %zu was run again for its kept state, but %s; "
                   "state not kept\n",
                   journalled.point.run_id, why);
  };
  auto run_point = [&](const SweepPoint& point) -> std::optional<FailedRun> {
    if (const auto journalled = before.finished.find(point.run_id);
        journalled != before.finished.end()) {
      rerun_for_state(journalled->second);
      return std::nullopt;
    }
    const auto started = std::chrono::steady_clock::now();
    const Config run_config = plan.run_config(config, point);
    const Attempt attempt = attempt_run(method, run_config);
    if (attempt.result) {
      finished(make_record(point, *attempt.result), *attempt.result);
      return std::nullopt;
    }
    FailedRun failed{point, attempt.failure, std::nullopt, 0.0};
    if (retry_halved_step) {
      const Attempt retry =
          attempt_run(method, method.scale_time_step(run_config, kRetryTimeStepFactor));
      if (retry.result) {
        RunRecord record = make_record(point, *retry.result);
        record.time_step_factor = kRetryTimeStepFactor;
        finished(record, *retry.result);
        return std::nullopt;
      }
      failed.retry = retry.failure;
    }
    failed.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    journal->append(failed);
    return failed;
  };

  auto worker = [&] {
    omp_set_num_threads(1);
    while (true) {
      long index = -1;
      {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (failure) return;
      }
      index = next();
      if (index < 0 || index >= n_pending) return;
      const SweepPoint& point = pending[static_cast<std::size_t>(index)];
      std::size_t n_failed_here = 0;
      try {
        std::optional<FailedRun> failed = run_point(point);
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (failed) failed_here.push_back(std::move(*failed));
        n_failed_here = failed_here.size();
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        return;
      }
      const long done = ++done_here;
      if (options.rank == 0) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - pass_start).count();
        // Rank 0 sees the runs handed out (its own and, under MPI, everybody's).
        const long handed = std::min(n_pending, std::max(done, index + 1));
        const double rate = static_cast<double>(handed) / elapsed;
        if (options.progress) {
          // Its failed runs are its own (under MPI every rank journals its own).
          std::fprintf(stderr,
                       "\r  sweep: %zu of %zu runs done before (%zu failed), %ld of %ld started "
                       "now (%zu failed), ETA %s    ",
                       finished_before + failed_before, plan.points.size(), failed_before, handed,
                       n_pending, n_failed_here,
                       format_eta(static_cast<double>(n_pending - handed) / rate).c_str());
          std::fflush(stderr);
        }
        std::lock_guard<std::mutex> lock(store_mutex);
        if (!options.progress && options.log_interval_s > 0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - last_log).count() >=
                options.log_interval_s) {
          std::fprintf(stderr,
                       "sweep: %zu of %zu runs done before (%zu failed), %ld of %ld started now "
                       "(%zu failed), %s elapsed; the rest in about %s at this pace\n",
                       finished_before + failed_before, plan.points.size(), failed_before, handed,
                       n_pending, n_failed_here, format_eta(elapsed).c_str(),
                       format_eta(static_cast<double>(n_pending - handed) / rate).c_str());
          std::fflush(stderr);
          last_log = std::chrono::steady_clock::now();
        }
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_store).count() >
            store_interval) {
          write_store(dir + "/store.h5", plan, read_journals(dir, plan).runs);
          last_store = std::chrono::steady_clock::now();
        }
      }
    }
  };

  unsigned n_workers = 1;
  if (options.n_ranks == 1) {
    const auto configured = config.integer("sweep.workers");
    n_workers = configured > 0 ? static_cast<unsigned>(configured)
                               : std::max(1u, std::thread::hardware_concurrency());
  }
  // One pass: the grid (what is left of it), then with sweep.refine one per refinement round,
  // each planned alike by every rank from every rank's complete journal.
  std::size_t runs_this_session = 0;
  for (bool first_pass = true;; first_pass = false) {
    if (!first_pass) {
      journals = extend_refinement(plan, dir);
      plan_pass(false);
      if (pending.empty()) break;  // every rank sees the same: the refinement is done
      n_pending = static_cast<long>(pending.size());
      local_next = 0;
      done_here = 0;
      pass_start = std::chrono::steady_clock::now();
      if (options.rank == 0 && (options.progress || options.log_interval_s > 0)) {
        std::fprintf(stderr, "%ssweep: refinement round %zu: %ld runs\n",
                     options.progress ? "\r" : "", plan.rounds, n_pending);
        std::fflush(stderr);
      }
    }
    runs_this_session += pending.size();
    std::vector<std::thread> threads;
    for (unsigned w = 1; w < n_workers; ++w) threads.emplace_back(worker);
    worker();
    for (auto& t : threads) t.join();
    if (options.finish) options.finish();
    if (options.progress && options.rank == 0) std::fprintf(stderr, "\r%120s\r", "");
    if (failure) std::rethrow_exception(failure);
    if (options.barrier) options.barrier();  // every journal is complete
    if (!plan.refine) break;
  }

  SweepOutcome outcome;
  outcome.runs_planned = plan.points.size();
  outcome.runs_finished_before = finished_before;
  outcome.runs_failed_before = failed_before;
  outcome.runs_this_session = runs_this_session;
  outcome.failures_this_session = std::move(failed_here);
  if (options.rank != 0) return outcome;
  const CampaignRuns runs = read_journals(dir, plan).runs;
  outcome.runs_failed = runs.failed.size();
  write_store(dir + "/store.h5", plan, runs);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // The wall time of the last session that ran something: a resume of a finished campaign (or
  // one that only re-analyses it) keeps the timing of the session that did the work.
  if (runs_this_session > 0 || !std::filesystem::exists(dir + "/timing.json"))
    write_json_file(dir + "/timing.json", {{"wall_time_s", wall},
                                           {"runs_this_session", runs_this_session},
                                           {"ranks", options.n_ranks},
                                           {"workers_per_rank", n_workers}});
  return outcome;
}

}  // namespace ringfrag::compare
