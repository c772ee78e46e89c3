// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/memory_limit.hpp"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <fstream>

#include "ringfrag/common/errors.hpp"

namespace ringfrag {

namespace {

void take_smaller(MemoryLimit& limit, std::uint64_t bytes, const char* source) {
  if (bytes == 0) return;
  if (limit.bytes == 0 || bytes < limit.bytes) limit = {bytes, source};
}

std::uint64_t rlimit_bytes(int resource) {
  rlimit r{};
  if (getrlimit(resource, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return 0;
  return static_cast<std::uint64_t>(r.rlim_cur);
}

/// cgroup v2: the limit of this process's group ("max" = none).
std::uint64_t cgroup_bytes() {
  std::ifstream group("/proc/self/cgroup");
  std::string line, path;
  while (std::getline(group, line))
    if (line.rfind("0::", 0) == 0) path = line.substr(3);
  std::ifstream file("/sys/fs/cgroup" + path + "/memory.max");
  std::string value;
  if (!(file >> value) || value == "max") return 0;
  try {
    return std::stoull(value);
  } catch (const std::exception&) {
    return 0;
  }
}

}  // namespace

MemoryLimit usable_memory() {
  MemoryLimit limit;
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0)
    take_smaller(limit, static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page),
                 "physical memory");
  take_smaller(limit, rlimit_bytes(RLIMIT_AS), "the address-space limit (ulimit -v)");
  take_smaller(limit, rlimit_bytes(RLIMIT_DATA), "the data limit (ulimit -d)");
  take_smaller(limit, cgroup_bytes(), "the cgroup's memory.max");
  return limit;
}

void check_fits_in_memory(double needed_bytes, const std::string& what, const std::string& key) {
  const MemoryLimit limit = usable_memory();
  if (limit.bytes == 0 || needed_bytes <= static_cast<double>(limit.bytes)) return;
  constexpr double GiB = 1024.0 * 1024.0 * 1024.0;
  throw ConfigError(
      key, fmt::format("{} needs about {:.3g} GiB, more than the {:.3g} GiB of {}", what,
                       needed_bytes / GiB, static_cast<double>(limit.bytes) / GiB, limit.source));
}

}  // namespace ringfrag
