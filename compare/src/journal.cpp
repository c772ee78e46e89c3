// SPDX-License-Identifier: GPL-3.0-or-later
// The campaign's records: one per finished run, kept in per-rank journals (JSON lines).
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "ringfrag/compare/campaign_store.hpp"

namespace ringfrag::compare {

namespace {}  // namespace

FragmentSummary summarize_record(const RunRecord& r) {
  std::vector<Fragment> fragments(r.fragment_mass.size());
  for (std::size_t f = 0; f < fragments.size(); ++f) {
    fragments[f].mass = r.fragment_mass[f];
    fragments[f].type = static_cast<FragmentType>(r.fragment_type[f]);
    fragments[f].powder = r.fragment_powder[f] != 0;
  }
  return summarize_fragments(fragments);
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
          {"summary", to_json(r.summary, false)},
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
  r.fragment_mass = j.at("fragment_mass").get<std::vector<double>>();
  r.fragment_type = j.at("fragment_type").get<std::vector<std::int8_t>>();
  r.fragment_powder = j.at("fragment_powder").get<std::vector<std::uint8_t>>();
  r.summary = run_summary_from_json(j.at("summary"));
  r.summary.fragments = summarize_record(r);
  return r;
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

std::map<std::size_t, RunRecord> read_journals(const std::string& dir) {
  std::map<std::size_t, RunRecord> runs;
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
        RunRecord r = from_journal(nlohmann::json::parse(line));
        runs.emplace(r.point.run_id, std::move(r));
      } catch (const std::exception&) {
        // A line cut short by a kill: that run is simply not finished.
      }
    }
  }
  return runs;
}

}  // namespace ringfrag::compare
