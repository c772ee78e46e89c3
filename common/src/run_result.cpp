// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/run_result.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ringfrag {

const char* to_string(WaveSpeedSource source) {
  switch (source) {
    case WaveSpeedSource::measured:
      return "measured";
    case WaveSpeedSource::cache:
      return "cache";
    case WaveSpeedSource::configured:
      return "configured";
  }
  return "configured";
}

namespace {

WaveSpeedSource wave_speed_source_from(const std::string& text) {
  if (text == "measured") return WaveSpeedSource::measured;
  if (text == "cache") return WaveSpeedSource::cache;
  return WaveSpeedSource::configured;
}

void put(nlohmann::json& json, const MethodQuantity& q) {
  if (q.integer)
    json[q.name] = static_cast<std::int64_t>(q.value);
  else
    json[q.name] = q.value;
}

/// Throughput figures are named "<items>_per_s".
bool is_throughput_key(const std::string& key) {
  return key.size() > 6 && key.compare(key.size() - 6, 6, "_per_s") == 0;
}

/// The keys to_json writes itself; anything else at the top level of a summary is a detail.
bool is_common_key(const std::string& key) {
  static const char* keys[] = {"method",
                               "n_cells",
                               "n_links",
                               "n_links_broken",
                               "n_beams",
                               "n_beams_broken",
                               "strain_rate",
                               "strain_rate_normalized",
                               "load_profile",
                               "wave_speed",
                               "wave_speed_source",
                               "dt",
                               "omega_max",
                               "n_steps",
                               "t_end",
                               "t_end_normalized",
                               "end_reason",
                               "last_break_time",
                               "late_break_fraction",
                               "energy",
                               "fragments",
                               "mass_fraction",
                               "shattering_degree",
                               "wall_time_s",
                               "threads",
                               "ranks"};
  for (const char* k : keys)
    if (key == k) return true;
  return is_throughput_key(key);
}

}  // namespace

void RunSummary::set_network(std::string method_name, std::size_t cells, std::size_t links,
                             std::size_t links_broken) {
  method = std::move(method_name);
  n_cells = cells;
  n_links = links;
  n_links_broken = links_broken;
}

BreakTiming break_timing(const std::vector<double>& break_time, double time_unit) {
  BreakTiming timing;
  std::size_t n_broken = 0, n_late = 0;
  double last = -1;
  for (const double t : break_time) {
    if (t < 0) continue;
    ++n_broken;
    last = std::max(last, t);
    if (t > BreakTiming::late_break_after * time_unit) ++n_late;
  }
  if (n_broken == 0) return timing;
  timing.last_break_time = last / time_unit;
  timing.late_break_fraction = static_cast<double>(n_late) / static_cast<double>(n_broken);
  return timing;
}

RunEnergies final_energies(const RunTimeSeries& series, double initial) {
  RunEnergies e;
  e.initial = initial;
  double total = 0;
  for (const EnergySeries& s : series.energies) {
    const double last = s.values.back();
    if (s.in_balance) total += last;
    if (s.name == "kinetic")
      e.kinetic = last;
    else if (s.name == "elastic")
      e.elastic = last;
    else if (s.name == "contact")
      e.contact = last;
    else if (s.name == "dissipated")
      e.dissipated = last;
    else if (s.name == "cohesive")
      e.cohesive = last;
    else
      throw std::logic_error("unknown energy in a time series: " + s.name);
  }
  e.balance_error = std::abs(total - initial) / initial;
  return e;
}

nlohmann::json to_json(const RunSummary& s, bool with_performance) {
  nlohmann::json energy = {
      {"initial", s.energy.initial},       {"kinetic", s.energy.kinetic},
      {"elastic", s.energy.elastic},       {"contact", s.energy.contact},
      {"dissipated", s.energy.dissipated}, {"balance_error", s.energy.balance_error}};
  if (s.energy.cohesive) energy["cohesive"] = *s.energy.cohesive;
  if (s.energy.dissipated_breaking) energy["dissipated_breaking"] = *s.energy.dissipated_breaking;
  if (s.energy.dissipated_damping) energy["dissipated_damping"] = *s.energy.dissipated_damping;
  nlohmann::json json = {
      {"method", s.method},
      {"n_cells", s.n_cells},
      {"n_links", s.n_links},
      {"n_links_broken", s.n_links_broken},
      {"strain_rate", s.strain_rate},
      {"strain_rate_normalized", s.strain_rate_normalized},
      {"load_profile", s.load_profile},
      {"wave_speed", s.wave_speed},
      {"wave_speed_source", to_string(s.wave_speed_source)},
      {"dt", s.dt},
      {"omega_max", s.omega_max},
      {"n_steps", s.n_steps},
      {"t_end", s.t_end},
      {"t_end_normalized", s.t_end_normalized},
      {"end_reason", s.end_reason},
      {"energy", energy},
  };
  if (s.breaks) {
    json["last_break_time"] = s.breaks->last_break_time;
    json["late_break_fraction"] = s.breaks->late_break_fraction;
  }
  const nlohmann::json fragments = to_json(s.fragments);
  for (const auto& [key, value] : fragments.items()) json[key] = value;
  for (const MethodQuantity& q : s.details) put(json, q);
  if (!with_performance) return json;
  json["wall_time_s"] = s.performance.wall_time_s;
  if (s.performance.threads > 0) json["threads"] = s.performance.threads;
  if (s.performance.ranks > 0) json["ranks"] = s.performance.ranks;
  for (const MethodQuantity& q : s.performance.throughput) put(json, q);
  return json;
}

RunSummary run_summary_from_json(const nlohmann::json& j) {
  RunSummary s;
  s.method = j.at("method").get<std::string>();
  s.n_cells = j.at("n_cells").get<std::size_t>();
  // Stores written before both methods said "links" hold the DEM's beam names.
  s.n_links = j.contains("n_links") ? j.at("n_links").get<std::size_t>()
                                    : j.at("n_beams").get<std::size_t>();
  s.n_links_broken = j.contains("n_links_broken") ? j.at("n_links_broken").get<std::size_t>()
                                                  : j.at("n_beams_broken").get<std::size_t>();
  s.strain_rate = j.at("strain_rate").get<double>();
  s.strain_rate_normalized = j.at("strain_rate_normalized").get<double>();
  s.load_profile = j.at("load_profile").get<std::string>();
  s.wave_speed = j.at("wave_speed").get<double>();
  s.wave_speed_source =
      wave_speed_source_from(j.value("wave_speed_source", std::string("configured")));
  s.dt = j.at("dt").get<double>();
  s.omega_max = j.at("omega_max").get<double>();
  s.n_steps = j.at("n_steps").get<std::uint64_t>();
  s.t_end = j.at("t_end").get<double>();
  s.t_end_normalized = j.at("t_end_normalized").get<double>();
  s.end_reason = j.at("end_reason").get<std::string>();
  const nlohmann::json& e = j.at("energy");
  s.energy.initial = e.at("initial").get<double>();
  s.energy.kinetic = e.at("kinetic").get<double>();
  s.energy.elastic = e.at("elastic").get<double>();
  s.energy.contact = e.at("contact").get<double>();
  s.energy.dissipated = e.at("dissipated").get<double>();
  s.energy.balance_error = e.at("balance_error").get<double>();
  if (e.contains("cohesive")) s.energy.cohesive = e.at("cohesive").get<double>();
  if (e.contains("dissipated_breaking"))
    s.energy.dissipated_breaking = e.at("dissipated_breaking").get<double>();
  if (e.contains("dissipated_damping"))
    s.energy.dissipated_damping = e.at("dissipated_damping").get<double>();
  if (j.contains("last_break_time") && j.contains("late_break_fraction")) {
    s.breaks = BreakTiming{j.at("last_break_time").get<double>(),
                           j.at("late_break_fraction").get<double>()};
  }
  // A summary without the fragment fields (none that to_json writes) keeps an empty one.
  if (j.contains("fragments")) s.fragments = fragment_summary_from_json(j);
  for (const auto& [key, value] : j.items()) {
    if (is_common_key(key) || !value.is_number()) continue;
    s.details.push_back({key, value.get<double>(), value.is_number_integer()});
  }
  s.performance.wall_time_s = j.value("wall_time_s", 0.0);
  s.performance.threads = j.value("threads", 0);
  s.performance.ranks = j.value("ranks", 0);
  for (const auto& [key, value] : j.items())
    if (is_throughput_key(key) && value.is_number())
      s.performance.throughput.push_back({key, value.get<double>(), false});
  return s;
}

void print_timing_table(const RunResult& result, double output_seconds) {
  const RunTiming& t = result.timing;
  const double loop = t.loop_s > 0 ? t.loop_s : 1e-300;
  std::printf("\n  section          time [s]      %%   (%s)\n", t.scope.c_str());
  std::printf("  %-15s %9.3f\n", "setup", t.setup_s);
  for (std::size_t k = 0; k < t.sections.size(); ++k)
    std::printf("  %-15s %9.3f  %5.1f\n", t.sections.name(k).c_str(), t.sections.seconds(k),
                100 * t.sections.seconds(k) / loop);
  const double other = std::max(0.0, t.loop_s - t.sections.total());
  std::printf("  %-15s %9.3f  %5.1f\n", "observe/other", other, 100 * other / loop);
  std::printf("  %-15s %9.3f\n", "output", output_seconds);
  std::string throughput;
  for (const MethodQuantity& q : result.summary.performance.throughput) {
    std::string unit =
        q.name.substr(0, q.name.size() - 6) + "/s";  // "polygon_steps_per_s" -> "polygon_steps/s"
    for (char& c : unit)
      if (c == '_') c = '-';
    char number[32];
    std::snprintf(number, sizeof number, "%.3g", q.value);
    throughput += (throughput.empty() ? "" : ", ") + std::string(number) + " " + unit;
  }
  std::printf("  %s on %s\n\n", throughput.c_str(), t.scope.c_str());
}

}  // namespace ringfrag
