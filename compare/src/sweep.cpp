// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/compare/sweep.hpp"

#ifdef RINGFRAG_HAVE_FEM
#include "ringfrag/fem/fem_run.hpp"
#endif

#include <fcntl.h>
#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <initializer_list>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/compare/analysis.hpp"
#include "ringfrag/dem/dem_run.hpp"
#include "ringfrag/dem/wave_speed.hpp"

namespace ringfrag::compare {

void declare_sweep_parameters(ParameterRegistry& r) {
#ifdef RINGFRAG_HAVE_FEM
  r.declare_string("sweep.method", "dem", "solver of every run of the campaign", {"dem", "fem"});
#else
  r.declare_string("sweep.method", "dem", "solver of every run of the campaign (fem: build with RINGFRAG_FEM)",
                   {"dem"});
#endif
  r.declare_real_list("sweep.thicknesses", {0.1, 0.3}, "1", "relative thicknesses dR/R of the grid",
                      Range{0.0, 1.0, true, false});
  r.declare_real_list("sweep.strain_rates", {0.002, 0.005, 0.02, 0.1, 0.5, 2.0}, "1",
                      "normalised strain rates eps_dot R / v_e of the grid", Range{0.0, 1000.0, true, false});
  r.declare_integer("sweep.realizations", 4, "", "random lattices per grid point", Range{1.0, 1e6, false, false});
  r.declare_integer("sweep.seed", 1, "", "seed of realisation 0 (realisation k uses seed + k)",
                    Range{0.0, 9.007199254740992e15, false, false});
  r.declare_integer("sweep.workers", 0, "", "runs in parallel on this process without MPI (0 = all cores)",
                    Range{0.0, 1024.0, false, false});
  r.declare_real("sweep.store_interval", 60.0, "s", "how often store.h5 is rewritten during the sweep",
                 Range{0.0, {}, true, false});
  r.declare_real("analysis.tau_min_mass", 2.0, "cells",
                 "lower cutoff of the tau fit of the non-spanning masses (in mean cell masses)",
                 Range{0.0, {}, true, false});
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
  return plan;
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

/// A finished run as the campaign keeps it: its summary without the machine-dependent
/// `volatile_keys` (so that the store does not depend on where or how often a campaign was
/// resumed; the wall time is kept apart) and its fragment list.
RunRecord make_record(const SweepPoint& point, nlohmann::json summary, const FragmentAnalysis& fragments,
                      std::initializer_list<const char*> volatile_keys) {
  RunRecord record;
  record.point = point;
  record.wall_time_s = summary.value("wall_time_s", 0.0);
  for (const char* key : volatile_keys) summary.erase(key);
  record.summary = std::move(summary);
  double total = 0;
  for (const Fragment& f : fragments.fragments) {
    record.fragment_mass.push_back(f.mass);
    record.fragment_type.push_back(static_cast<std::int8_t>(f.type));
    record.fragment_powder.push_back(f.powder);
    total += f.mass;
  }
  record.mean_cell_mass = total / static_cast<double>(fragments.fragment_of_cell.size());
  return record;
}

}  // namespace

RunMethod method_by_name(const std::string& name) {
  if (name == "dem") {
    return [](const Config& config, const SweepPoint& point) {
      FragmentAnalysis fragments;
      dem::DemRunOptions options;
      options.write_files = false;
      options.timing_table = false;
      options.fragments_out = &fragments;
      return make_record(point, dem::run_dem(config, "", options), fragments,
                         {"wall_time_s", "beam_steps_per_s", "polygon_steps_per_s", "threads", "wave_speed_source"});
    };
  }
#ifdef RINGFRAG_HAVE_FEM
  if (name == "fem") {
    // One FEM run per worker, each on MPI_COMM_SELF (the campaign spreads runs, not cells).
    return [](const Config& config, const SweepPoint& point) {
      FragmentAnalysis fragments;
      fem::FemRunOptions options;
      options.write_files = false;
      options.timing_table = false;
      options.fragments_out = &fragments;
      return make_record(point, fem::run_fem(config, "", options, MPI_COMM_SELF), fragments,
                         {"wall_time_s", "dof_steps_per_s", "ranks", "wave_speed_source"});
    };
  }
#endif
  throw ConfigError("sweep.method", "unknown method '" + name + "'");
}

namespace {

nlohmann::json to_journal(const RunRecord& r) {
  return {{"run_id", r.point.run_id},
          {"thickness", r.point.thickness},
          {"rate", r.point.rate},
          {"realization", r.point.realization},
          {"seed", r.point.seed},
          {"mean_cell_mass", r.mean_cell_mass},
          {"wall_time_s", r.wall_time_s},
          {"summary", r.summary},
          {"fragment_mass", r.fragment_mass},
          {"fragment_type", r.fragment_type},
          {"fragment_powder", r.fragment_powder}};
}

RunRecord from_journal(const nlohmann::json& j) {
  RunRecord r;
  r.point.run_id = j.at("run_id").get<std::size_t>();
  r.point.thickness = j.at("thickness").get<double>();
  r.point.rate = j.at("rate").get<double>();
  r.point.realization = j.at("realization").get<std::size_t>();
  r.point.seed = j.at("seed").get<std::uint64_t>();
  r.mean_cell_mass = j.at("mean_cell_mass").get<double>();
  r.wall_time_s = j.value("wall_time_s", 0.0);
  r.summary = j.at("summary");
  r.fragment_mass = j.at("fragment_mass").get<std::vector<double>>();
  r.fragment_type = j.at("fragment_type").get<std::vector<std::int8_t>>();
  r.fragment_powder = j.at("fragment_powder").get<std::vector<std::uint8_t>>();
  return r;
}

/// Append-only journal of one rank: each finished run is one JSON line, written with a single
/// write() and fsync'ed, so a kill leaves at most one incomplete last line (cut off on open).
class Journal {
 public:
  Journal(const std::string& path) : path_(path) {
    // Drop a partial last line left by a kill.
    if (std::filesystem::exists(path)) {
      std::ifstream in(path, std::ios::binary);
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const auto last = text.rfind('\n');
      const std::size_t keep = last == std::string::npos ? 0 : last + 1;
      if (keep != text.size()) std::filesystem::resize_file(path, keep);
    }
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot open the sweep journal " + path);
  }
  ~Journal() {
    if (fd_ >= 0) ::close(fd_);
  }
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  void append(const RunRecord& record) {
    const std::string line = to_journal(record).dump() + "\n";
    std::lock_guard<std::mutex> lock(mutex_);
    const char* p = line.data();
    std::size_t left = line.size();
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0) throw std::runtime_error("cannot write the sweep journal " + path_);
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    ::fsync(fd_);
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mutex_;
};

/// Every parameter except those that cannot change a result (threads, workers, intervals).
bool affects_results(const std::string& key) {
  return key != "run.threads" && key != "sweep.workers" && key != "sweep.store_interval" &&
         key.rfind("analysis.", 0) != 0;  // the analysis can be redone with other choices
}

void check_or_record_configuration(const Config& config, const std::string& dir) {
  const std::string path = dir + "/sweep.toml";
  if (!std::filesystem::exists(path)) {
    write_text_file(path, config.to_toml(true));
    return;
  }
  const Config previous = load_config(config.registry(), path, {});
  for (const auto& spec : config.registry().specs()) {
    if (!affects_results(spec.name)) continue;
    if (previous.value_text(spec.name) != config.value_text(spec.name))
      throw ConfigError("--out", fmt::format("{} holds a sweep with another configuration ({} = {} there, {} here); "
                                             "use another --out directory or the same configuration",
                                             dir, spec.name, previous.value_text(spec.name),
                                             config.value_text(spec.name)));
  }
}

std::string format_eta(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  if (s < 90) return fmt::format("{:.0f} s", s);
  if (s < 5400) return fmt::format("{:.0f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}

}  // namespace

std::map<std::size_t, RunRecord> read_journals(const std::string& dir) {
  std::map<std::size_t, RunRecord> runs;
  if (!std::filesystem::is_directory(dir)) return runs;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("journal.", 0) == 0 && e.path().extension() == ".jsonl") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      try {
        RunRecord r = from_journal(nlohmann::json::parse(line));
        runs.emplace(r.point.run_id, std::move(r));
      } catch (const std::exception&) {
        // A line cut short by a kill: that run is simply not finished.
      }
    }
  }
  return runs;
}

void write_store(const std::string& path, const SweepPlan& plan, const std::map<std::size_t, RunRecord>& runs) {
  AtomicFile file(path);
  {
    Hdf5File h5(file.temporary_path(), Hdf5File::Mode::create);
    std::vector<std::int64_t> run_id, realization, seed, offset{0}, n_fragments, n_beams_broken;
    std::vector<double> thickness, rate, mean_cell_mass, mass, wall;
    std::vector<std::int32_t> type;
    std::vector<std::uint8_t> powder;
    std::string summaries = "[";
    for (const auto& [id, r] : runs) {
      run_id.push_back(static_cast<std::int64_t>(id));
      realization.push_back(static_cast<std::int64_t>(r.point.realization));
      seed.push_back(static_cast<std::int64_t>(r.point.seed));
      thickness.push_back(r.point.thickness);
      rate.push_back(r.point.rate);
      mean_cell_mass.push_back(r.mean_cell_mass);
      wall.push_back(r.wall_time_s);
      n_fragments.push_back(static_cast<std::int64_t>(r.fragment_mass.size()));
      n_beams_broken.push_back(r.summary.value("n_beams_broken", std::int64_t{0}));
      mass.insert(mass.end(), r.fragment_mass.begin(), r.fragment_mass.end());
      for (auto t : r.fragment_type) type.push_back(t);
      powder.insert(powder.end(), r.fragment_powder.begin(), r.fragment_powder.end());
      offset.push_back(static_cast<std::int64_t>(mass.size()));
      nlohmann::json s = r.summary;
      summaries += (summaries.size() > 1 ? "," : "") + s.dump();
    }
    summaries += "]";
    h5.write("/runs/run_id", run_id);
    h5.write("/runs/thickness", thickness);
    h5.write("/runs/strain_rate_normalized", rate);
    h5.write("/runs/realization", realization);
    h5.write("/runs/seed", seed);
    h5.write("/runs/mean_cell_mass", mean_cell_mass);
    h5.write("/runs/wall_time_s", wall);
    h5.write("/runs/n_fragments", n_fragments);
    h5.write("/runs/n_beams_broken", n_beams_broken);
    h5.write("/runs/fragment_offset", offset);
    h5.write("/fragments/mass", mass);
    h5.write("/fragments/type", type);
    h5.write("/fragments/powder", powder);
    h5.write_text("/runs/summaries", summaries);
    h5.set_attribute("/", "method", plan.method);
    h5.set_attribute("/", "n_runs_planned", static_cast<std::int64_t>(plan.points.size()));
    h5.set_attribute("/", "n_runs_finished", static_cast<std::int64_t>(runs.size()));
    h5.write("/grid/thicknesses", plan.thicknesses);
    h5.write("/grid/strain_rates", plan.rates);
    h5.set_attribute("/grid", "realizations", static_cast<std::int64_t>(plan.realizations));
    h5.set_attribute("/grid", "seed", static_cast<std::int64_t>(plan.base_seed));
  }
  file.commit();
}

std::map<std::size_t, RunRecord> read_store(const std::string& path) {
  Hdf5File h5(path, Hdf5File::Mode::read);
  std::map<std::size_t, RunRecord> runs;
  const auto run_id = h5.read_integers("/runs/run_id");
  if (run_id.empty()) return runs;
  const auto thickness = h5.read_doubles("/runs/thickness");
  const auto rate = h5.read_doubles("/runs/strain_rate_normalized");
  const auto realization = h5.read_integers("/runs/realization");
  const auto seed = h5.read_integers("/runs/seed");
  const auto mean_cell_mass = h5.read_doubles("/runs/mean_cell_mass");
  const auto wall = h5.read_doubles("/runs/wall_time_s");
  const auto offset = h5.read_integers("/runs/fragment_offset");
  const auto mass = h5.read_doubles("/fragments/mass");
  const auto type = h5.read_integers("/fragments/type");
  const auto powder = h5.read_integers("/fragments/powder");
  const auto summaries = nlohmann::json::parse(h5.read_text("/runs/summaries"));
  for (std::size_t k = 0; k < run_id.size(); ++k) {
    RunRecord r;
    r.point.run_id = static_cast<std::size_t>(run_id[k]);
    r.point.thickness = thickness[k];
    r.point.rate = rate[k];
    r.point.realization = static_cast<std::size_t>(realization[k]);
    r.point.seed = static_cast<std::uint64_t>(seed[k]);
    r.mean_cell_mass = mean_cell_mass[k];
    r.wall_time_s = wall[k];
    r.summary = summaries.at(k);
    for (auto i = offset[k]; i < offset[k + 1]; ++i) {
      r.fragment_mass.push_back(mass[static_cast<std::size_t>(i)]);
      r.fragment_type.push_back(static_cast<std::int8_t>(type[static_cast<std::size_t>(i)]));
      r.fragment_powder.push_back(static_cast<std::uint8_t>(powder[static_cast<std::size_t>(i)]));
    }
    runs.emplace(r.point.run_id, std::move(r));
  }
  return runs;
}

nlohmann::json run_sweep(const Config& campaign_config, const std::string& dir, SweepOptions options) {
  const SweepPlan plan = SweepPlan::from_config(campaign_config);
  const RunMethod method = method_by_name(plan.method);
  if (options.rank == 0) {
    prepare_output_dir(dir);
    check_or_record_configuration(campaign_config, dir);
  }
  if (options.barrier) options.barrier();  // the directory and sweep.toml exist for everyone

  // The lattice's wave speed, measured (or read from the cache) once for the whole campaign and
  // handed to every run, so no run repeats the probe.
  Config config = campaign_config;
  if (plan.method == "dem" && config.real("dem.wave_speed") == 0.0) {
    const double v_e = dem::cached_wave_speed(dem::model_parameters_from_config(config),
                                              MeshParameters::from_config(config));
    config.set("dem.wave_speed", v_e);
  }
#ifdef RINGFRAG_HAVE_FEM
  if (plan.method == "fem") {
    fem::ensure_mpi_initialized();
    if (config.real("fem.wave_speed") == 0.0) {
      const double v_e = fem::cached_fem_wave_speed(fem::fem_parameters_from_config(config),
                                                    MeshParameters::from_config(config));
      config.set("fem.wave_speed", v_e);
    }
  }
#endif

  // What is left to do; every rank computes the same list before anyone appends.
  const std::map<std::size_t, RunRecord> finished = read_journals(dir);
  std::vector<SweepPoint> pending;
  for (const SweepPoint& p : plan.points)
    if (!finished.count(p.run_id)) pending.push_back(p);
  if (options.barrier) options.barrier();

  Journal journal(fmt::format("{}/journal.{}.jsonl", dir, options.rank));
  std::atomic<long> local_next{0};
  const long n_pending = static_cast<long>(pending.size());
  std::function<long(void)> next = [&] {
    if (options.next_index) return options.next_index(n_pending);
    const long k = local_next.fetch_add(1);
    return k < n_pending ? k : -1;
  };

  const auto start = std::chrono::steady_clock::now();
  std::atomic<long> done_here{0};
  std::mutex store_mutex;
  auto last_store = start;
  const double store_interval = config.real("sweep.store_interval");
  std::exception_ptr failure;
  std::mutex failure_mutex;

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
      try {
        RunRecord record = method(plan.run_config(config, point), point);
        journal.append(record);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        return;
      }
      const long done = ++done_here;
      if (options.rank == 0) {
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (options.progress) {
          // Rank 0 sees the runs handed out (its own and, under MPI, everybody's).
          const long handed = std::min(n_pending, std::max(done, index + 1));
          const double rate = static_cast<double>(handed) / elapsed;
          std::fprintf(stderr, "\r  sweep: %zu of %zu runs finished before, %ld of %ld started now, ETA %s    ",
                       finished.size(), plan.points.size(), handed, n_pending,
                       format_eta(static_cast<double>(n_pending - handed) / rate).c_str());
          std::fflush(stderr);
        }
        std::lock_guard<std::mutex> lock(store_mutex);
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_store).count() > store_interval) {
          write_store(dir + "/store.h5", plan, read_journals(dir));
          last_store = std::chrono::steady_clock::now();
        }
      }
    }
  };

  unsigned n_workers = 1;
  if (options.n_ranks == 1) {
    const auto configured = config.integer("sweep.workers");
    n_workers = configured > 0 ? static_cast<unsigned>(configured) : std::max(1u, std::thread::hardware_concurrency());
  }
  std::vector<std::thread> threads;
  for (unsigned w = 1; w < n_workers; ++w) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (options.finish) options.finish();
  if (options.progress && options.rank == 0) std::fprintf(stderr, "\r%110s\r", "");
  if (failure) std::rethrow_exception(failure);
  if (options.barrier) options.barrier();  // every journal is complete

  if (options.rank != 0) return nlohmann::json::object();
  const auto runs = read_journals(dir);
  write_store(dir + "/store.h5", plan, runs);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_json_file(dir + "/timing.json", {{"wall_time_s", wall},
                                         {"runs_this_session", n_pending},
                                         {"ranks", options.n_ranks},
                                         {"workers_per_rank", n_workers}});
  return analyze_campaign(dir, campaign_config.registry());
}

}  // namespace ringfrag::compare
