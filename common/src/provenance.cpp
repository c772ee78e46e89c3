// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/provenance.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <array>
#include <ctime>

#include "ringfrag/common/hdf5_file.hpp"

namespace ringfrag {

namespace detail {
extern const char* const kBuildCommit;  // build_commit.cpp, generated at build time
}

namespace {

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> text{};
  std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text.data();
}

std::string host_name() {
  std::array<char, 256> name{};
  if (gethostname(name.data(), name.size() - 1) != 0) return "unknown";
  return name.data();
}

std::string build_type() {
  const std::string type = RINGFRAG_BUILD_TYPE;
  return type.empty() ? "unspecified" : type;
}

}  // namespace

Provenance current_provenance() {
  return {RINGFRAG_VERSION, detail::kBuildCommit, build_type(), utc_now(), host_name()};
}

std::string version_text() {
  return fmt::format("ringfrag {} (commit {}, {} build)", RINGFRAG_VERSION, detail::kBuildCommit,
                     build_type());
}

nlohmann::json provenance_json(const Provenance& p) {
  return {{"version", p.version},
          {"commit", p.commit},
          {"build_type", p.build_type},
          {"date", p.date},
          {"host", p.host}};
}

void write_provenance(Hdf5File& file, const Provenance& p) {
  file.set_attribute("/", "provenance_version", p.version);
  file.set_attribute("/", "provenance_commit", p.commit);
  file.set_attribute("/", "provenance_build_type", p.build_type);
  file.set_attribute("/", "provenance_date", p.date);
  file.set_attribute("/", "provenance_host", p.host);
}

std::string provenance_toml_header(const Provenance& p) {
  return fmt::format("# written by ringfrag {} (commit {}, {} build) on {} at {}\n", p.version,
                     p.commit, p.build_type, p.host, p.date);
}

}  // namespace ringfrag
