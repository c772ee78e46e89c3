// SPDX-License-Identifier: GPL-3.0-or-later
// store.h5: every finished and failed run of a campaign in one HDF5 file, and the final states
// kept by sweep.keep_states (layouts in docs/campaigns.md).
#include <fmt/format.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/sweep_plan.hpp"

namespace ringfrag::compare {

namespace {

/// 1: the DEM's column /runs/n_beams_broken (all zeros for the FEM); 2: /runs/n_links_broken for
/// both methods; 3: /runs/time_step_factor and the failed runs in /failed_runs. Versions 1 and 2
/// are read (version 1 summaries carry the DEM key names).
constexpr std::int64_t kStoreFormatVersion = 3;

/// The grid-point columns of GROUP (/runs, /failed_runs): run_id, thickness,
/// strain_rate_normalized, realization, seed.
template <class Map>
void write_point_columns(Hdf5File& h5, const std::string& group, const Map& runs) {
  std::vector<std::int64_t> run_id, realization, seed;
  std::vector<double> thickness, rate;
  for (const auto& [id, r] : runs) {
    run_id.push_back(static_cast<std::int64_t>(id));
    realization.push_back(static_cast<std::int64_t>(r.point.realization));
    seed.push_back(static_cast<std::int64_t>(r.point.seed));
    thickness.push_back(r.point.thickness);
    rate.push_back(r.point.rate);
  }
  h5.write(group + "/run_id", run_id, "1");
  h5.write(group + "/thickness", thickness, "1");
  h5.write(group + "/strain_rate_normalized", rate, "1");
  h5.write(group + "/realization", realization, "1");
  h5.write(group + "/seed", seed, "1");
}

/// The grid points written by write_point_columns (grid indices are not stored).
std::vector<SweepPoint> read_point_columns(const Hdf5File& h5, const std::string& group) {
  const auto run_id = h5.read_integers(group + "/run_id");
  const auto thickness = h5.read_doubles(group + "/thickness");
  const auto rate = h5.read_doubles(group + "/strain_rate_normalized");
  const auto realization = h5.read_integers(group + "/realization");
  const auto seed = h5.read_integers(group + "/seed");
  std::vector<SweepPoint> points(run_id.size());
  for (std::size_t k = 0; k < run_id.size(); ++k) {
    points[k].run_id = static_cast<std::size_t>(run_id[k]);
    points[k].thickness = thickness[k];
    points[k].rate = rate[k];
    points[k].realization = static_cast<std::size_t>(realization[k]);
    points[k].seed = static_cast<std::uint64_t>(seed[k]);
  }
  return points;
}

/// /failed_runs: the grid point and wall time of each failed run as columns, its failure fields
/// (failure_json) as one JSON array.
void write_failed_runs(Hdf5File& h5, const std::map<std::size_t, FailedRun>& failed) {
  write_point_columns(h5, "/failed_runs", failed);
  std::vector<double> wall;
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& [id, f] : failed) {
    wall.push_back(f.wall_time_s);
    failures.push_back(failure_json(f));
  }
  h5.write("/failed_runs/wall_time_s", wall, "s");
  h5.write_text("/failed_runs/failures", failures.dump());
}

std::map<std::size_t, FailedRun> read_failed_runs(const Hdf5File& h5) {
  std::map<std::size_t, FailedRun> failed;
  const std::vector<SweepPoint> points = read_point_columns(h5, "/failed_runs");
  if (points.empty()) return failed;
  const auto wall = h5.read_doubles("/failed_runs/wall_time_s");
  const auto failures = nlohmann::json::parse(h5.read_text("/failed_runs/failures"));
  for (std::size_t k = 0; k < points.size(); ++k) {
    FailedRun f;
    f.point = points[k];
    f.wall_time_s = wall[k];
    read_failure_json(failures.at(k), f);
    failed.emplace(f.point.run_id, std::move(f));
  }
  return failed;
}

/// The check of a store's run data: the CRC-32 of what the analysis reads of it (the summaries,
/// and the bytes of the per-run and per-fragment columns as written).
std::string store_checksum(const std::string& summaries, const std::vector<double>& mean_cell_mass,
                           const std::vector<std::int64_t>& offset, const std::vector<double>& mass,
                           const std::vector<std::int32_t>& type,
                           const std::vector<std::uint8_t>& powder) {
  std::string bytes = summaries;
  const auto add = [&bytes](const auto& values) {
    bytes.append(reinterpret_cast<const char*>(values.data()),
                 values.size() * sizeof(values.front()));
  };
  add(mean_cell_mass);
  add(offset);
  add(mass);
  add(type);
  add(powder);
  return text_checksum(bytes);
}

}  // namespace

void write_store(const std::string& path, const SweepPlan& plan, const CampaignRuns& runs) {
  {
    Hdf5File h5(path, Hdf5File::Mode::create);
    std::vector<std::int64_t> offset{0}, n_fragments, n_links_broken;
    std::vector<double> mean_cell_mass, mass, wall, time_step_factor;
    std::vector<std::int32_t> type;
    std::vector<std::uint8_t> powder;
    std::string summaries = "[";
    for (const auto& [id, r] : runs.finished) {
      mean_cell_mass.push_back(r.mean_cell_mass);
      wall.push_back(r.wall_time_s);
      time_step_factor.push_back(r.time_step_factor);
      n_fragments.push_back(static_cast<std::int64_t>(r.fragment_mass.size()));
      n_links_broken.push_back(static_cast<std::int64_t>(r.summary.n_links_broken));
      mass.insert(mass.end(), r.fragment_mass.begin(), r.fragment_mass.end());
      for (auto t : r.fragment_type) type.push_back(t);
      powder.insert(powder.end(), r.fragment_powder.begin(), r.fragment_powder.end());
      offset.push_back(static_cast<std::int64_t>(mass.size()));
      summaries += (summaries.size() > 1 ? "," : "") + to_json(r.summary, false).dump();
    }
    summaries += "]";
    write_point_columns(h5, "/runs", runs.finished);
    h5.write("/runs/mean_cell_mass", mean_cell_mass, "rho*l0^2");
    h5.write("/runs/wall_time_s", wall, "s");
    h5.write("/runs/time_step_factor", time_step_factor, "1");
    h5.write("/runs/n_fragments", n_fragments, "1");
    h5.write("/runs/n_links_broken", n_links_broken, "1");
    h5.write("/runs/fragment_offset", offset, "1");
    h5.write("/fragments/mass", mass, "rho*l0^2");
    h5.write("/fragments/type", type, "1");
    h5.write("/fragments/powder", powder, "1");
    h5.write_text("/runs/summaries", summaries);
    write_failed_runs(h5, runs.failed);
    h5.set_attribute("/", "format_version", kStoreFormatVersion);
    h5.set_attribute("/", "method", plan.method);
    if (!plan.campaign_id.empty()) h5.write_text("/campaign_id", plan.campaign_id);
    h5.write_text("/checksum",
                  store_checksum(summaries, mean_cell_mass, offset, mass, type, powder));
    write_provenance(h5, current_provenance());
    h5.set_attribute("/", "n_runs_planned", static_cast<std::int64_t>(plan.points.size()));
    h5.set_attribute("/", "n_runs_finished", static_cast<std::int64_t>(runs.finished.size()));
    h5.set_attribute("/", "n_runs_failed", static_cast<std::int64_t>(runs.failed.size()));
    h5.write("/grid/thicknesses", plan.thicknesses, "1");
    h5.write("/grid/strain_rates", plan.rates, "1");
    h5.set_attribute("/grid", "realizations", static_cast<std::int64_t>(plan.realizations));
    h5.set_attribute("/grid", "seed", static_cast<std::int64_t>(plan.base_seed));
    h5.close();  // store.h5 appears, complete, here
  }
}

namespace {

/// A store that HDF5 cannot read (damaged, cut short, another file) is the campaign's input: a
/// ConfigError naming it, with the reason and what to do, rather than HDF5's own words.
[[noreturn]] void unreadable_store(const std::string& path, const std::exception& e) {
  throw ConfigError(path, fmt::format("cannot be read as a campaign store ({}); remove it: the "
                                      "sweep writes it again from the journals",
                                      e.what()));
}

CampaignRuns read_store_file(const std::string& path) {
  Hdf5File h5(path, Hdf5File::Mode::read);
  CampaignRuns runs;
  // Versions 1 and 2 have neither failed runs nor retried ones.
  if (h5.exists("/failed_runs/run_id")) runs.failed = read_failed_runs(h5);
  const std::vector<SweepPoint> points = read_point_columns(h5, "/runs");
  if (points.empty()) return runs;
  const auto mean_cell_mass = h5.read_doubles("/runs/mean_cell_mass");
  const auto wall = h5.read_doubles("/runs/wall_time_s");
  const auto time_step_factor = h5.exists("/runs/time_step_factor")
                                    ? h5.read_doubles("/runs/time_step_factor")
                                    : std::vector<double>(points.size(), 1.0);
  const auto offset = h5.read_integers("/runs/fragment_offset");
  const auto mass = h5.read_doubles("/fragments/mass");
  const auto type = h5.read_integers("/fragments/type");
  const auto powder = h5.read_integers("/fragments/powder");
  const std::string summaries_text = h5.read_text("/runs/summaries");
  // The arrays fit together (a store written before stores had checksums is not checked by one).
  const std::size_t n = points.size();
  bool fits = mean_cell_mass.size() == n && wall.size() == n && time_step_factor.size() == n &&
              offset.size() == n + 1 && type.size() == mass.size() &&
              powder.size() == mass.size() && offset.front() == 0;
  for (std::size_t k = 0; fits && k < n; ++k)
    fits = offset[k] <= offset[k + 1] && static_cast<std::size_t>(offset[k + 1]) <= mass.size();
  if (!fits) throw std::runtime_error("its arrays do not fit together");
  if (h5.exists("/checksum")) {
    const std::vector<std::int32_t> type32(type.begin(), type.end());
    const std::vector<std::uint8_t> powder8(powder.begin(), powder.end());
    if (h5.read_text("/checksum") !=
        store_checksum(summaries_text, mean_cell_mass, offset, mass, type32, powder8))
      throw ConfigError(path,
                        "is corrupt: its checksum does not match its runs (remove it: the "
                        "sweep writes it again from the journals)");
  }
  const auto summaries = nlohmann::json::parse(summaries_text);
  for (std::size_t k = 0; k < points.size(); ++k) {
    RunRecord r;
    r.point = points[k];
    r.mean_cell_mass = mean_cell_mass[k];
    r.wall_time_s = wall[k];
    r.time_step_factor = time_step_factor[k];
    for (auto i = offset[k]; i < offset[k + 1]; ++i) {
      r.fragment_mass.push_back(mass[static_cast<std::size_t>(i)]);
      r.fragment_type.push_back(static_cast<std::int8_t>(type[static_cast<std::size_t>(i)]));
      r.fragment_powder.push_back(static_cast<std::uint8_t>(powder[static_cast<std::size_t>(i)]));
    }
    r.summary = run_summary_from_json(summaries.at(k));
    r.summary.fragments = summarize_record(r);
    runs.add(std::move(r));
  }
  return runs;
}

}  // namespace

CampaignRuns read_store(const std::string& path) {
  try {
    return read_store_file(path);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    unreadable_store(path, e);
  }
}

std::string store_campaign_id(const std::string& path) {
  try {
    Hdf5File h5(path, Hdf5File::Mode::read);
    return h5.exists("/campaign_id") ? h5.read_text("/campaign_id") : std::string();
  } catch (const std::exception& e) {
    unreadable_store(path, e);
  }
}

// --- Kept final states (sweep.keep_states) ---------------------------------------------------

bool same_outcome(const RunRecord& a, const RunRecord& b) {
  return a.fragment_mass == b.fragment_mass && a.fragment_type == b.fragment_type &&
         a.fragment_powder == b.fragment_powder && a.mean_cell_mass == b.mean_cell_mass &&
         a.summary.n_steps == b.summary.n_steps &&
         a.summary.n_links_broken == b.summary.n_links_broken;
}

std::string kept_state_path(const std::string& dir, const SweepPoint& point) {
  return dir + "/states/t" + std::to_string(point.thickness_index) + "_r" +
         std::to_string(point.rate_index) + ".h5";
}

void write_kept_state(const std::string& path, const RunRecord& record, const std::string& method,
                      const RunResult& result) {
  const RingMesh& mesh = *result.mesh;
  const SweepPoint& point = record.point;
  std::vector<double> vertices;
  vertices.reserve(2 * mesh.vertices.size());
  for (const Vec2& v : mesh.vertices) vertices.insert(vertices.end(), {v.x, v.y});
  const std::vector<std::int64_t> offsets(mesh.vertex_offset.begin(), mesh.vertex_offset.end());
  const std::vector<std::int64_t> cell_fragment(result.fragments.fragment_of_cell.begin(),
                                                result.fragments.fragment_of_cell.end());
  // The fragments as the journal has them (make_record: the same list, in the same order).
  const std::vector<std::int32_t> type(record.fragment_type.begin(), record.fragment_type.end());
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  Hdf5File h5(path, Hdf5File::Mode::create);
  h5.write("/cells/vertices", vertices, "l0", 2);
  h5.write("/cells/offsets", offsets, "1");
  h5.write("/cells/fragment", cell_fragment, "1");
  h5.write("/fragments/type", type, "1");
  h5.write("/fragments/powder", record.fragment_powder, "1");
  h5.write("/fragments/mass", record.fragment_mass, "rho*l0^2");
  std::string type_names;
  for (const FragmentType t : {FragmentType::spanning, FragmentType::inner_surface,
                               FragmentType::outer_surface, FragmentType::bulk})
    type_names +=
        (type_names.empty() ? "" : ", ") + std::to_string(static_cast<int>(t)) + " " + to_string(t);
  h5.set_attribute("/fragments", "type_names", type_names);
  write_provenance(h5, current_provenance());
  h5.set_attribute("/", "thickness", point.thickness);
  h5.set_attribute("/", "strain_rate", point.rate);
  h5.set_attribute("/", "seed", static_cast<std::int64_t>(point.seed));
  h5.set_attribute("/", "realization", static_cast<std::int64_t>(point.realization));
  h5.set_attribute("/", "method", method);
  h5.set_attribute("/", "run_id", static_cast<std::int64_t>(point.run_id));
  h5.set_attribute("/", "thickness_index", static_cast<std::int64_t>(point.thickness_index));
  h5.set_attribute("/", "rate_index", static_cast<std::int64_t>(point.rate_index));
  h5.set_attribute("/", "mean_cell_mass", record.mean_cell_mass);
  h5.close();
}

}  // namespace ringfrag::compare
