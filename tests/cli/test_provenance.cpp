// SPDX-License-Identifier: GPL-3.0-or-later
// Where a result comes from: `ringfrag --version`; version, commit, build type, date and host in
// every summary.json, as root attributes of every HDF5 result and in the header of every
// written TOML; a `units` attribute on every dataset of every HDF5 result.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "ringfrag/common/hdf5_file.hpp"
#include "support/ringfrag_cli.hpp"

namespace {

using ringfrag::Hdf5File;
using ringfrag::testing::run_ringfrag_captured;

std::string temp_dir(const std::string& name) {
  return ringfrag::testing::scratch_dir("provenance", name);
}

nlohmann::json read_json(const std::string& path) {
  nlohmann::json j;
  std::ifstream(path) >> j;
  return j;
}

std::string first_line(const std::string& path) {
  std::string line;
  std::getline(std::ifstream(path) >> std::ws, line);
  return line;
}

std::string this_host() {
  std::array<char, 256> name{};
  gethostname(name.data(), name.size() - 1);
  return name.data();
}

/// The version line: "ringfrag X.Y.Z (commit C, TYPE build)".
const std::regex kVersionLine(
    R"(ringfrag (\d+\.\d+\.\d+) \(commit ([0-9a-f]{12}(-modified)?|unknown), (\S+) build\))");

/// The provenance of a summary.json: every field, this host, a UTC date, the --version's facts.
void expect_provenance(const nlohmann::json& summary, const std::string& what) {
  ASSERT_TRUE(summary.contains("provenance")) << what;
  const nlohmann::json& p = summary["provenance"];
  for (const char* key : {"version", "commit", "build_type", "date", "host"})
    ASSERT_TRUE(p.contains(key) && p[key].is_string() && !p[key].get<std::string>().empty())
        << what << ": " << key;
  const auto version = run_ringfrag_captured("--version");
  EXPECT_EQ(version.output, "ringfrag " + p["version"].get<std::string>() + " (commit " +
                                p["commit"].get<std::string>() + ", " +
                                p["build_type"].get<std::string>() + " build)\n")
      << what;
  EXPECT_TRUE(std::regex_match(p["date"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")))
      << what << ": " << p["date"];
  EXPECT_EQ(p["host"], this_host()) << what;
}

/// The root attributes of an HDF5 result agree with the summary's provenance.
void expect_h5_provenance(const std::string& path, const nlohmann::json& provenance) {
  const Hdf5File h5(path, Hdf5File::Mode::read);
  for (const char* key : {"version", "commit", "build_type", "date", "host"})
    EXPECT_EQ(h5.read_string_attribute("/", std::string("provenance_") + key),
              provenance[key].get<std::string>())
        << path << ": " << key;
}

/// Every dataset of `path` has a non-empty `units` attribute; returns them by dataset.
std::map<std::string, std::string> expect_units_everywhere(const std::string& path) {
  const Hdf5File h5(path, Hdf5File::Mode::read);
  std::map<std::string, std::string> units;
  const auto names = h5.dataset_names();
  EXPECT_GT(names.size(), 5u) << path;
  for (const std::string& name : names) {
    std::string u;
    try {
      u = h5.read_string_attribute(name, "units");
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": " << name << " has no units attribute";
      continue;
    }
    EXPECT_FALSE(u.empty()) << path << ": " << name;
    units[name] = u;
  }
  return units;
}

}  // namespace

TEST(Provenance, VersionFlagPrintsVersionCommitAndBuildType) {
  const auto r = run_ringfrag_captured("--version");
  ASSERT_EQ(r.status, 0) << r.output;
  std::smatch m;
  const std::string line = r.output.substr(0, r.output.find('\n'));
  ASSERT_TRUE(std::regex_match(line, m, kVersionLine)) << r.output;
  EXPECT_EQ(m[1], RINGFRAG_PROJECT_VERSION);
  EXPECT_EQ(m[4], RINGFRAG_BUILD_TYPE_NAME);
}

TEST(Provenance, AMeshAndARunSayWhereTheyComeFromWithUnitsOnEveryDataset) {
  const std::string mesh = temp_dir("mesh");
  ASSERT_EQ(
      run_ringfrag_captured("mesh --set ring.R=8 --set ring.thickness=0.3 --out " + mesh).status,
      0);
  const nlohmann::json mesh_summary = read_json(mesh + "/summary.json");
  expect_provenance(mesh_summary, "mesh summary.json");
  expect_h5_provenance(mesh + "/mesh.h5", mesh_summary["provenance"]);
  const auto mesh_units = expect_units_everywhere(mesh + "/mesh.h5");
  EXPECT_EQ(mesh_units.at("/mesh/cells/area"), "l0^2");
  EXPECT_EQ(mesh_units.at("/mesh/cells/vertices"), "l0");

  const std::string run = temp_dir("dem");
  const auto r = run_ringfrag_captured(
      "dem --set ring.R=8 --set ring.thickness=0.3 --set load.strain_rate=0.05 --set run.t_max=1 "
      "--set run.t_min=0 "
      "--set run.snapshots=2 --out " +
      run);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json summary = read_json(run + "/summary.json");
  expect_provenance(summary, "dem summary.json");
  expect_h5_provenance(run + "/run.h5", summary["provenance"]);
  const auto units = expect_units_everywhere(run + "/run.h5");
  EXPECT_EQ(units.at("/fragments/mass"), "rho*l0^2");
  EXPECT_EQ(units.at("/final/velocity"), "l0/t");
  EXPECT_EQ(units.at("/time_series/kinetic"), "E*l0^2");
  EXPECT_EQ(units.at("/time_series/time"), "t");
  // The written TOML says who wrote it, and reads back as the input it is.
  const std::string header = first_line(run + "/config.toml");
  EXPECT_EQ(header.rfind(
                "# written by ringfrag " + summary["provenance"]["version"].get<std::string>(), 0),
            0u)
      << header;
  EXPECT_NE(header.find(summary["provenance"]["date"].get<std::string>()), std::string::npos);
  EXPECT_EQ(run_ringfrag_captured("config " + run + "/config.toml").status, 0);
  std::filesystem::remove_all(mesh);
  std::filesystem::remove_all(run);
}

#ifdef RINGFRAG_HAVE_FEM
TEST(Provenance, AFemRunHasUnitsOnEveryDataset) {
  const std::string run = temp_dir("fem");
  const auto r = run_ringfrag_captured(
      "fem --set ring.R=6 --set ring.thickness=0.3 --set load.strain_rate=0.05 --set run.t_max=0.5 "
      "--set run.t_min=0 "
      "--set run.snapshots=1 --out " +
      run);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json summary = read_json(run + "/summary.json");
  expect_provenance(summary, "fem summary.json");
  expect_h5_provenance(run + "/run.h5", summary["provenance"]);
  const auto units = expect_units_everywhere(run + "/run.h5");
  EXPECT_EQ(units.at("/fem/nodes"), "l0");
  EXPECT_EQ(units.at("/final/damage"), "1");
  std::filesystem::remove_all(run);
}
#endif

TEST(Provenance, ACampaignSaysWhereItComesFrom) {
  const std::string dir = temp_dir("sweep");
  const auto r = run_ringfrag_captured(
      "sweep --set ring.R=8 --set run.t_max=1 --set run.t_min=0 --set sweep.thicknesses=[0.3] "
      "--set sweep.strain_rates=[0.05,0.5] --set sweep.realizations=1 --set sweep.workers=1 "
      "--out " +
      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json summary = read_json(dir + "/summary.json");
  expect_provenance(summary, "campaign summary.json");
  EXPECT_EQ(first_line(dir + "/sweep.toml").rfind("# written by ringfrag ", 0), 0u);
  const Hdf5File h5(dir + "/store.h5", Hdf5File::Mode::read);
  EXPECT_EQ(h5.read_string_attribute("/", "provenance_version"),
            summary["provenance"]["version"].get<std::string>());
  const auto units = expect_units_everywhere(dir + "/store.h5");
  EXPECT_EQ(units.at("/fragments/mass"), "rho*l0^2");
  EXPECT_EQ(units.at("/runs/wall_time_s"), "s");
  std::filesystem::remove_all(dir);
}
