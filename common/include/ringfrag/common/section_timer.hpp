// SPDX-License-Identifier: GPL-3.0-or-later
// Wall time by section of a solver's step (the LAMMPS-style breakdown printed at the end of every
// run): one table type and one RAII timer for every solver.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace ringfrag {

/// Seconds spent in each named section, summed over a run, in the order the sections were named.
class SectionTimes {
 public:
  SectionTimes() = default;
  explicit SectionTimes(std::vector<std::string> names)
      : names_(std::move(names)), seconds_(names_.size(), 0.0) {}

  std::size_t size() const { return names_.size(); }
  const std::string& name(std::size_t section) const { return names_[section]; }
  double seconds(std::size_t section) const { return seconds_[section]; }
  void add(std::size_t section, double seconds) { seconds_[section] += seconds; }
  double total() const {
    double sum = 0;
    for (double s : seconds_) sum += s;
    return sum;
  }

 private:
  std::vector<std::string> names_;
  std::vector<double> seconds_;
};

/// Adds the wall time from its construction to its destruction to one section.
class ScopedSectionTimer {
 public:
  ScopedSectionTimer(SectionTimes& times, std::size_t section)
      : times_(times), section_(section), start_(std::chrono::steady_clock::now()) {}
  ~ScopedSectionTimer() {
    times_.add(section_,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  ScopedSectionTimer(const ScopedSectionTimer&) = delete;
  ScopedSectionTimer& operator=(const ScopedSectionTimer&) = delete;

 private:
  SectionTimes& times_;
  std::size_t section_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace ringfrag
