// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/compare/run_statistics.hpp"

#include <algorithm>
#include <cctype>
#include <mutex>
#include <stdexcept>

namespace ringfrag::compare {

namespace {

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}

std::vector<RunStatistic>& registry() {
  static std::vector<RunStatistic> statistics;
  return statistics;
}

bool valid_column(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

}  // namespace

void register_run_statistic(RunStatistic statistic) {
  if (!valid_column(statistic.column))
    throw std::logic_error("run statistic '" + statistic.column +
                           "': a column name is letters, digits and '_'");
  if (!statistic.of_run)
    throw std::logic_error("run statistic '" + statistic.column + "' has no of_run");
  // A clash with a built-in column is found when the table is written (analysis_output.cpp).
  std::lock_guard<std::mutex> lock(registry_mutex());
  for (const std::string& taken : {statistic.column, statistic.column + "_se"}) {
    const bool registered = std::any_of(
        registry().begin(), registry().end(),
        [&](const RunStatistic& s) { return s.column == taken || s.column + "_se" == taken; });
    if (registered)
      throw std::logic_error("run statistic '" + statistic.column + "': column " + taken +
                             " of tables/points.csv is taken");
  }
  registry().push_back(std::move(statistic));
}

std::vector<RunStatistic> run_statistics() {
  std::lock_guard<std::mutex> lock(registry_mutex());
  return registry();
}

bool unregister_run_statistic(const std::string& column) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  auto& all = registry();
  const auto it = std::find_if(all.begin(), all.end(),
                               [&](const RunStatistic& s) { return s.column == column; });
  if (it == all.end()) return false;
  all.erase(it);
  return true;
}

}  // namespace ringfrag::compare
