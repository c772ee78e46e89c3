// SPDX-License-Identifier: GPL-3.0-or-later
// The campaign's records: one per finished or failed run, kept in per-rank journals (JSON lines).
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "ringfrag/compare/campaign_store.hpp"

namespace ringfrag::compare {

FragmentSummary summarize_record(const RunRecord& r) {
  std::vector<Fragment> fragments(r.fragment_mass.size());
  for (std::size_t f = 0; f < fragments.size(); ++f) {
    fragments[f].mass = r.fragment_mass[f];
    fragments[f].type = static_cast<FragmentType>(r.fragment_type[f]);
    fragments[f].powder = r.fragment_powder[f] != 0;
  }
  return summarize_fragments(fragments);
}

const char* failure_kind_name(FailureKind kind) {
  return kind == FailureKind::instability ? "instability" : "error";
}

namespace {

FailureKind failure_kind_from_name(const std::string& name) {
  if (name == "instability") return FailureKind::instability;
  if (name == "error") return FailureKind::error;
  throw std::runtime_error("unknown failure kind " + name);
}

nlohmann::json failure_fields(const RunFailure& f) {
  return {{"failure", failure_kind_name(f.kind)}, {"reason", f.reason}};
}

RunFailure read_failure_fields(const nlohmann::json& j) {
  return {failure_kind_from_name(j.at("failure").get<std::string>()),
          j.at("reason").get<std::string>()};
}

}  // namespace

nlohmann::json failure_json(const FailedRun& run) {
  nlohmann::json j = failure_fields(run.failure);
  if (run.retry) {
    j["retry"] = failure_fields(*run.retry);
    j["retry"]["time_step_factor"] = kRetryTimeStepFactor;
  }
  return j;
}

void read_failure_json(const nlohmann::json& j, FailedRun& run) {
  run.failure = read_failure_fields(j);
  run.retry.reset();
  if (j.contains("retry")) run.retry = read_failure_fields(j.at("retry"));
}

void CampaignRuns::add(RunRecord record) {
  const std::size_t id = record.point.run_id;
  failed.erase(id);
  finished.insert_or_assign(id, std::move(record));
}

void CampaignRuns::add(FailedRun failure) {
  const std::size_t id = failure.point.run_id;
  if (!finished.count(id)) failed.insert_or_assign(id, std::move(failure));
}

void CampaignRuns::merge(CampaignRuns other) {
  for (auto& [id, r] : other.finished) add(std::move(r));
  for (auto& [id, f] : other.failed) add(std::move(f));
}

namespace {

nlohmann::json point_json(const SweepPoint& p) {
  return {{"run_id", p.run_id},
          {"thickness", p.thickness},
          {"rate", p.rate},
          {"realization", p.realization},
          {"seed", p.seed}};
}

/// The grid point of a journal line; the indices follow from run_id and the plan, which the
/// journal does not know, and are not needed by its readers.
SweepPoint point_from_json(const nlohmann::json& j) {
  SweepPoint p;
  p.run_id = j.at("run_id").get<std::size_t>();
  p.thickness = j.at("thickness").get<double>();
  p.rate = j.at("rate").get<double>();
  p.realization = j.at("realization").get<std::size_t>();
  p.seed = j.at("seed").get<std::uint64_t>();
  return p;
}

nlohmann::json to_journal(const RunRecord& r) {
  nlohmann::json j = point_json(r.point);
  j["mean_cell_mass"] = r.mean_cell_mass;
  j["wall_time_s"] = r.wall_time_s;
  // Only a run that needed the retry says so: the lines of other runs stay as before.
  if (r.time_step_factor != 1.0) j["time_step_factor"] = r.time_step_factor;
  j["summary"] = to_json(r.summary, false);
  j["fragment_mass"] = r.fragment_mass;
  j["fragment_type"] = r.fragment_type;
  j["fragment_powder"] = r.fragment_powder;
  return j;
}

nlohmann::json to_journal(const FailedRun& f) {
  nlohmann::json j = point_json(f.point);
  j["status"] = "failed";
  j.update(failure_json(f));
  j["wall_time_s"] = f.wall_time_s;
  return j;
}

RunRecord record_from_journal(const nlohmann::json& j) {
  RunRecord r;
  r.point = point_from_json(j);
  r.mean_cell_mass = j.at("mean_cell_mass").get<double>();
  r.wall_time_s = j.value("wall_time_s", 0.0);
  r.time_step_factor = j.value("time_step_factor", 1.0);
  r.fragment_mass = j.at("fragment_mass").get<std::vector<double>>();
  r.fragment_type = j.at("fragment_type").get<std::vector<std::int8_t>>();
  r.fragment_powder = j.at("fragment_powder").get<std::vector<std::uint8_t>>();
  r.summary = run_summary_from_json(j.at("summary"));
  r.summary.fragments = summarize_record(r);
  return r;
}

FailedRun failure_from_journal(const nlohmann::json& j) {
  FailedRun f;
  f.point = point_from_json(j);
  read_failure_json(j, f);
  f.wall_time_s = j.value("wall_time_s", 0.0);
  return f;
}

}  // namespace

RunRecord make_record(const SweepPoint& point, const RunResult& result) {
  RunRecord record;
  record.point = point;
  record.wall_time_s = result.summary.performance.wall_time_s;
  record.summary = result.summary;
  record.summary.performance = {};
  double total = 0;
  for (const Fragment& f : result.fragments.fragments) {
    record.fragment_mass.push_back(f.mass);
    record.fragment_type.push_back(static_cast<std::int8_t>(f.type));
    record.fragment_powder.push_back(f.powder);
    total += f.mass;
  }
  record.mean_cell_mass = total / static_cast<double>(result.fragments.fragment_of_cell.size());
  return record;
}

Journal::Journal(const std::string& path) : path_(path) {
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

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::append(const RunRecord& record) {
  append_line(to_journal(record).dump() + "\n");
}

void Journal::append(const FailedRun& failure) {
  append_line(to_journal(failure).dump() + "\n");
}

void Journal::append_line(const std::string& line) {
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

CampaignRuns read_journals(const std::string& dir) {
  CampaignRuns runs;
  if (!std::filesystem::is_directory(dir)) return runs;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("journal.", 0) == 0 && e.path().extension() == ".jsonl")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      try {
        const nlohmann::json j = nlohmann::json::parse(line);
        if (j.value("status", "finished") == "failed")
          runs.add(failure_from_journal(j));
        else
          runs.add(record_from_journal(j));
      } catch (const std::exception&) {
        // A line cut short by a kill: that run is simply not finished.
      }
    }
  }
  return runs;
}

}  // namespace ringfrag::compare
