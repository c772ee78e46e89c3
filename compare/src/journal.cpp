// SPDX-License-Identifier: GPL-3.0-or-later
// The campaign's records: one per finished or failed run, kept in per-rank journals (JSON lines).
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "ringfrag/common/checksum.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/sweep_plan.hpp"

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
  // entry.second rather than a structured binding: clang-tidy 14 does not see a move out of
  // one and takes `other` for a copy that a const reference would do.
  for (auto& entry : other.finished) add(std::move(entry.second));
  for (auto& entry : other.failed) add(std::move(entry.second));
}

namespace {

nlohmann::json point_json(const SweepPoint& p) {
  return {{"run_id", p.run_id},
          {"thickness", p.thickness},
          {"rate", p.rate},
          {"realization", p.realization},
          {"seed", p.seed}};
}

/// A line that is not a valid record of the plan: why.
struct InvalidLine : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const nlohmann::json& field(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw InvalidLine(fmt::format("no {}", key));
  return *it;
}

std::uint64_t unsigned_field(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = field(j, key);
  if (!v.is_number_unsigned()) throw InvalidLine(fmt::format("{} is no non-negative integer", key));
  return v.get<std::uint64_t>();
}

double finite_field(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = field(j, key);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw InvalidLine(fmt::format("{} is no finite number", key));
  return v.get<double>();
}

const nlohmann::json& array_field(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = field(j, key);
  if (!v.is_array()) throw InvalidLine(fmt::format("{} is no array", key));
  return v;
}

/// A line of a refinement run beyond the plan as far as it is rebuilt yet (refinement.hpp): not
/// invalid, a run of a later round (or of one that the finished runs no longer ask for).
struct BeyondPlan : InvalidLine {
  using InvalidLine::InvalidLine;
};

/// The grid point of a journal line: the plan's point of its run_id, once the line's thickness,
/// rate, realization and seed are checked to be that point's (so the indices come from the plan).
SweepPoint point_from_json(const nlohmann::json& j, const SweepPlan& plan) {
  const std::uint64_t id = unsigned_field(j, "run_id");
  if (id >= plan.points.size() && plan.refine && id >= plan.grid_runs())
    throw BeyondPlan(fmt::format("run_id {} is beyond the plan", id));
  if (id >= plan.points.size())
    throw InvalidLine(
        fmt::format("run_id {} is not in the plan ({} runs)", id, plan.points.size()));
  const SweepPoint& p = plan.points[id];
  const auto differs = [&](const char* key, const auto& theirs, const auto& ours) {
    return InvalidLine(
        fmt::format("{} {} is not the plan's {} for run {}", key, theirs, ours, p.run_id));
  };
  if (const double t = finite_field(j, "thickness"); t != p.thickness)
    throw differs("thickness", t, p.thickness);
  if (const double r = finite_field(j, "rate"); r != p.rate) throw differs("rate", r, p.rate);
  if (const auto z = unsigned_field(j, "realization"); z != p.realization)
    throw differs("realization", z, p.realization);
  if (const auto seed = unsigned_field(j, "seed"); seed != p.seed)
    throw differs("seed", seed, p.seed);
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

double optional_finite_field(const nlohmann::json& j, const char* key, double otherwise) {
  return j.contains(key) ? finite_field(j, key) : otherwise;
}

RunRecord record_from_journal(const nlohmann::json& j, const SweepPlan& plan) {
  RunRecord r;
  r.point = point_from_json(j, plan);
  r.mean_cell_mass = finite_field(j, "mean_cell_mass");
  r.wall_time_s = optional_finite_field(j, "wall_time_s", 0.0);
  r.time_step_factor = optional_finite_field(j, "time_step_factor", 1.0);
  if (!(r.time_step_factor > 0 && r.time_step_factor <= 1))
    throw InvalidLine(fmt::format("time_step_factor {} is not in (0, 1]", r.time_step_factor));
  const nlohmann::json& mass = array_field(j, "fragment_mass");
  const nlohmann::json& type = array_field(j, "fragment_type");
  const nlohmann::json& powder = array_field(j, "fragment_powder");
  if (type.size() != mass.size() || powder.size() != mass.size())
    throw InvalidLine(
        fmt::format("fragment_mass, fragment_type and fragment_powder have {}, {} "
                    "and {} entries",
                    mass.size(), type.size(), powder.size()));
  constexpr auto kLastType = static_cast<std::uint64_t>(FragmentType::bulk);
  for (std::size_t f = 0; f < mass.size(); ++f) {
    if (!mass[f].is_number() || !std::isfinite(mass[f].get<double>()) || mass[f].get<double>() < 0)
      throw InvalidLine(fmt::format("fragment_mass[{}] is no finite non-negative number", f));
    if (!type[f].is_number_unsigned() || type[f].get<std::uint64_t>() > kLastType)
      throw InvalidLine(
          fmt::format("fragment_type[{}] is no fragment type (0 to {})", f, kLastType));
    if (!powder[f].is_number_unsigned() || powder[f].get<std::uint64_t>() > 1)
      throw InvalidLine(fmt::format("fragment_powder[{}] is neither 0 nor 1", f));
    r.fragment_mass.push_back(mass[f].get<double>());
    r.fragment_type.push_back(static_cast<std::int8_t>(type[f].get<std::uint64_t>()));
    r.fragment_powder.push_back(static_cast<std::uint8_t>(powder[f].get<std::uint64_t>()));
  }
  r.summary = run_summary_from_json(field(j, "summary"));
  r.summary.fragments = summarize_record(r);
  return r;
}

FailedRun failure_from_journal(const nlohmann::json& j, const SweepPlan& plan) {
  FailedRun f;
  f.point = point_from_json(j, plan);
  read_failure_json(j, f);
  f.wall_time_s = optional_finite_field(j, "wall_time_s", 0.0);
  return f;
}

/// The campaign of a header line {"campaign": {key: text, …}}, or nothing for any other line.
/// The CRC-64 of a campaign header's {key: text} table as 16 hex digits.
std::string identity_hash(const nlohmann::json& campaign) {
  return crc64_hex(campaign.dump());
}

/// `j` with "check": the checksum of the rest of it (a journal line or header as written).
nlohmann::json with_check(nlohmann::json j) {
  j["check"] = text_checksum(j.dump());
  return j;
}

/// Whether the "check" of `j` (removed from it) is the checksum of the rest; InvalidLine when it
/// is no text.
bool check_holds(nlohmann::json& j) {
  if (!j.at("check").is_string()) throw InvalidLine("its check is no text");
  const std::string check = j.at("check").get<std::string>();
  j.erase("check");
  return text_checksum(j.dump()) == check;
}

/// A journal header: {"campaign": {…}} (its id then empty: written before headers had one) or
/// {"campaign": {…}, "campaign_id": ID, "check": CRC} with CRC the checksum of the rest.
std::optional<std::map<std::string, std::string>> header_identity(nlohmann::json j,
                                                                  std::string& id) {
  if (!j.is_object() || !j.contains("campaign")) return std::nullopt;
  const bool current = j.contains("campaign_id") && j.contains("check");
  if (j.size() != (current ? 3U : 1U)) return std::nullopt;
  if (current) {
    if (!j.at("campaign_id").is_string())
      throw InvalidLine("the campaign header's campaign_id is no text");
    if (!check_holds(j))
      throw InvalidLine(
          "the campaign header's checksum does not match (it was changed after it "
          "was written)");
    id = j.at("campaign_id").get<std::string>();
  }
  const nlohmann::json& campaign = j.at("campaign");
  if (!campaign.is_object()) throw InvalidLine("the campaign header is no table");
  std::map<std::string, std::string> identity;
  for (const auto& [key, value] : campaign.items()) {
    if (!value.is_string()) throw InvalidLine(fmt::format("campaign header: {} is no text", key));
    identity.emplace(key, value.get<std::string>());
  }
  return identity;
}

nlohmann::json identity_table(const CampaignIdentity& identity) {
  nlohmann::json campaign = nlohmann::json::object();
  for (const auto& [key, text] : identity) campaign[key] = text;
  return campaign;
}

nlohmann::json header_json(const CampaignIdentity& identity, const std::string& id) {
  return with_check({{"campaign", identity_table(identity)}, {"campaign_id", id}});
}

/// Checks a run line's campaign and checksum; returns false for a line of another campaign
/// (counted in `file`), throws InvalidLine for one whose checksum fails or that lacks them in a
/// journal whose lines have them. Removes both fields from `j`.
bool own_checked_line(nlohmann::json& j, const std::string& campaign, JournalFile& file) {
  const bool has_id = j.contains("campaign_id"), has_check = j.contains("check");
  if (!has_id || !has_check) {
    if (!file.campaign_id.empty())
      throw InvalidLine(
          fmt::format("no {} (the lines of this journal have one: this one was "
                      "written by hand or by another program)",
                      has_id ? "check" : "campaign_id"));
    return true;  // a journal of an earlier version, or a header-less one
  }
  if (!j.at("campaign_id").is_string()) throw InvalidLine("its campaign_id is no text");
  if (!check_holds(j))
    throw InvalidLine("its checksum does not match (the line was changed after it was written)");
  const std::string id = j.at("campaign_id").get<std::string>();
  j.erase("campaign_id");
  const std::string& own = !campaign.empty() ? campaign : file.campaign_id;
  if (own.empty() || id == own) return true;
  if (file.foreign_lines++ == 0) file.foreign_campaign = id;
  return false;
}

std::string read_whole_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the sweep journal " + path.string());
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("cannot read the sweep journal " + path.string());
  return text;
}

/// One journal file's header and runs.
void read_journal_file(const std::filesystem::path& path, const SweepPlan& plan, CampaignRuns& runs,
                       JournalFile& file) {
  std::error_code status;
  if (!std::filesystem::is_regular_file(path, status))
    throw ConfigError("--out", fmt::format("{} is not a file, so not a sweep journal; remove it or "
                                           "use another --out directory",
                                           path.string()));
  const std::string text = read_whole_file(path);
  std::size_t begin = 0, number = 0;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    const bool cut_short = end == std::string::npos;  // the last line, unfinished by a kill
    const std::string line = text.substr(begin, cut_short ? std::string::npos : end - begin);
    begin = cut_short ? text.size() : end + 1;
    ++number;
    if (line.empty()) continue;
    bool run_line = false;  // counted in file.run_lines
    try {
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(line);
      } catch (const nlohmann::json::parse_error&) {
        if (cut_short) return;
        throw InvalidLine("not JSON");
      }
      if (!j.is_object()) throw InvalidLine("no JSON object");
      std::string header_id;
      if (auto identity = header_identity(j, header_id)) {
        if (number != 1) throw InvalidLine("a campaign header after the first line");
        file.identity = std::move(identity);
        file.campaign_id = std::move(header_id);
        continue;
      }
      run_line = true;
      ++file.run_lines;
      if (!own_checked_line(j, plan.campaign_id, file)) {
        --file.run_lines;  // not this campaign's
        continue;
      }
      const nlohmann::json& status_field = j.contains("status") ? j.at("status") : nlohmann::json();
      if (status_field.is_string() && status_field.get<std::string>() == "failed")
        runs.add(failure_from_journal(j, plan));
      else if (status_field.is_null())
        runs.add(record_from_journal(j, plan));
      else
        throw InvalidLine("status is neither absent nor \"failed\"");
    } catch (const BeyondPlan&) {
      ++file.beyond_plan_lines;
    } catch (const std::exception& e) {
      if (!run_line) ++file.run_lines;
      if (file.invalid_lines++ == 0)
        file.first_invalid = fmt::format("line {}: {}", number, e.what());
    }
  }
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

std::string campaign_id(const CampaignIdentity& identity) {
  return identity_hash(identity_table(identity));
}

namespace {
constexpr const char* kCampaignLine = "# campaign ";
}

std::string recorded_configuration_text(const std::string& header, const std::string& id,
                                        const std::string& body) {
  return header +
         fmt::format(
             "{}{}, checksum {} of what follows (the sweep and the analysis refuse this "
             "campaign when it changes)\n",
             kCampaignLine, id, text_checksum(body)) +
         body;
}

std::string recorded_campaign_id(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The campaign line among the leading comments.
  std::size_t begin = 0;
  while (begin < text.size() && text[begin] == '#') {
    const std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) break;
    const std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    if (line.rfind(kCampaignLine, 0) != 0) continue;
    const std::size_t id_begin = std::string(kCampaignLine).size();
    std::string id = line.substr(id_begin, 16);
    const std::size_t check_at = line.find(", checksum ");
    const std::string check =
        check_at == std::string::npos ? std::string() : line.substr(check_at + 11, 8);
    if (id.size() != 16 || check.size() != 8 || text_checksum(text.substr(begin)) != check)
      throw ConfigError(path,
                        "was changed after the campaign began (its checksum does not "
                        "match): a campaign's grid and parameters are those of its "
                        "journals; restore the file, or sweep the new configuration into "
                        "another --out directory");
    return id;
  }
  return {};
}

Journal::Journal(const std::string& path, const CampaignIdentity& identity, std::string id)
    : path_(path), campaign_id_(id.empty() ? campaign_id(identity) : std::move(id)) {
  // Drop a partial last line left by a kill.
  if (std::filesystem::exists(path)) {
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto last = text.rfind('\n');
    const std::size_t keep = last == std::string::npos ? 0 : last + 1;
    if (keep != text.size()) std::filesystem::resize_file(path, keep);
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd_ < 0)
    throw std::runtime_error(
        fmt::format("cannot open the sweep journal {}: {}", path, std::strerror(errno)));
  struct stat file_status {};
  if (::fstat(fd_, &file_status) == 0 && file_status.st_size == 0) {
    try {
      append_line(header_json(identity, campaign_id_).dump() + "\n");
    } catch (...) {
      ::close(fd_);
      throw;
    }
  }
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::append(const RunRecord& record) {
  append_checked(to_journal(record));
}

void Journal::append(const FailedRun& failure) {
  append_checked(to_journal(failure));
}

void Journal::append_checked(nlohmann::json line) {
  line["campaign_id"] = campaign_id_;
  append_line(with_check(std::move(line)).dump() + "\n");
}

void Journal::append_line(const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  if (const int error = write_all(fd_, line.data(), line.size())) {
    // No part of the line stays (a full disk takes what fits): the journal ends with a whole line.
    if (before >= 0 && ::ftruncate(fd_, before) != 0) {
      // The partial line stays; reading the journal drops it (the constructor, read_journals).
    }
    throw std::runtime_error(
        fmt::format("cannot write the sweep journal {}: {}", path_, std::strerror(error)));
  }
  ::fsync(fd_);
}

JournalContents read_journals(const std::string& dir, const SweepPlan& plan) {
  JournalContents contents;
  if (!std::filesystem::is_directory(dir)) return contents;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("journal.", 0) == 0 && e.path().extension() == ".jsonl")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& path : files) {
    JournalFile file;
    file.path = path.string();
    read_journal_file(path, plan, contents.runs, file);
    contents.files.push_back(std::move(file));
  }
  return contents;
}

std::vector<std::string> journal_warnings(const JournalFile& file, const std::string& campaign) {
  std::vector<std::string> lines;
  if (file.invalid_lines > 0)
    lines.push_back(fmt::format(
        "ringfrag: warning: {}: {} invalid journal line{} skipped (the first, {})", file.path,
        file.invalid_lines, file.invalid_lines == 1 ? "" : "s", file.first_invalid));
  if (file.foreign_lines > 0) {
    const std::string& own = !campaign.empty() ? campaign : file.campaign_id;
    lines.push_back(fmt::format(
        "ringfrag: warning: {}: {} journal line{} of another campaign ignored (campaign {}; this "
        "campaign is {})",
        file.path, file.foreign_lines, file.foreign_lines == 1 ? "" : "s", file.foreign_campaign,
        own));
  }
  return lines;
}

}  // namespace ringfrag::compare
