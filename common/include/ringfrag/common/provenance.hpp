// SPDX-License-Identifier: GPL-3.0-or-later
// Where a result comes from: the program's version, commit and build type, and when and on
// which host it was written. Every summary.json carries it as "provenance", every HDF5 result
// (run.h5, mesh.h5, store.h5, …) as root attributes provenance_*, every TOML the program writes
// as its header (docs/output.md).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace ringfrag {

class Hdf5File;

struct Provenance {
  std::string version;     ///< the project's version (CMake project VERSION)
  std::string commit;      ///< of the source tree at build time; "-modified" with local changes
  std::string build_type;  ///< CMAKE_BUILD_TYPE
  std::string date;        ///< when the result was written: UTC, ISO 8601 to the second
  std::string host;        ///< the host name of the machine that wrote it
};

/// The program's facts and the present date and host.
Provenance current_provenance();

/// "ringfrag 0.1.0 (commit 0123abcd4567, Release build)": `ringfrag --version`.
std::string version_text();

/// {"version", "commit", "build_type", "date", "host"}.
nlohmann::json provenance_json(const Provenance& provenance);

/// Root attributes provenance_version, provenance_commit, provenance_build_type,
/// provenance_date, provenance_host.
void write_provenance(Hdf5File& file, const Provenance& provenance);

/// Comment lines for the head of a written TOML: "# written by ringfrag … on HOST at DATE".
std::string provenance_toml_header(const Provenance& provenance);

}  // namespace ringfrag
