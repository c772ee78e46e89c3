// SPDX-License-Identifier: GPL-3.0-or-later
// Regression: a small DEM and a small FEM explosion against their committed summaries
// (tests/regression/expected/), and every example input file runs.
//
// The run is deterministic (any thread count, same compiler and libm), so counts must match
// exactly; energies and rates are compared with a relative tolerance of 1e-6, loose enough for
// a different libm's last-bit differences in sin/cos to stay invisible, tight enough that any
// change of the physics shows. To accept an intended change, rerun with
// RINGFRAG_UPDATE_EXPECTED=1 and commit the new file with the reason. The wave speed is given
// (dem.wave_speed) rather than measured, so that the expectation does not hang on the last bits
// of the probe: fragmentation is chaotic and amplifies a 1e-16 change of the rate to 1e-5.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/ringfrag_cli.hpp"

namespace {

int run(const std::string& args) {
  return ringfrag::testing::run_ringfrag(args);
}
std::string temp_dir(const std::string& name) {
  return ringfrag::testing::scratch_dir("regression", name);
}

void compare(const nlohmann::json& expected, const nlohmann::json& actual,
             const std::string& path) {
  if (expected.is_object()) {
    for (const auto& [key, value] : expected.items()) {
      ASSERT_TRUE(actual.contains(key)) << path + key;
      compare(value, actual[key], path + key + ".");
    }
  } else if (expected.is_number_integer()) {
    EXPECT_EQ(expected.get<std::int64_t>(), actual.get<std::int64_t>()) << path;
  } else if (expected.is_number()) {
    const double e = expected.get<double>(), a = actual.get<double>();
    EXPECT_NEAR(a, e, 1e-6 * std::abs(e) + 1e-15) << path;
  } else {
    EXPECT_EQ(expected, actual) << path;
  }
}

/// Runs `ringfrag ARGS --out DIR` and compares its summary.json, less the machine-dependent
/// `volatile_keys`, with tests/regression/expected/NAME.json.
void expect_summary_matches(const std::string& args, const std::string& name,
                            const std::vector<std::string>& volatile_keys) {
  const std::string dir = temp_dir(name);
  const auto result = ringfrag::testing::run_ringfrag_captured(args + " --out " + dir);
  ASSERT_EQ(result.status, 0) << result.output;
  nlohmann::json actual;
  std::ifstream(dir + "/summary.json") >> actual;
  for (const auto& key : volatile_keys) actual.erase(key);
  actual.erase("provenance");  // who wrote it, when and where: no result
  const std::string expected_file =
      std::string(RINGFRAG_SOURCE_DIR) + "/tests/regression/expected/" + name + ".json";
  if (std::getenv("RINGFRAG_UPDATE_EXPECTED")) {
    std::ofstream(expected_file) << actual.dump(2) << "\n";
    GTEST_SKIP() << "expected output rewritten: " << expected_file;
  }
  nlohmann::json expected;
  std::ifstream in(expected_file);
  ASSERT_TRUE(in.good()) << expected_file;
  in >> expected;
  compare(expected, actual, "");
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST(Regression, SmallExplosionMatchesTheCommittedSummary) {
  expect_summary_matches(
      "dem --set ring.R=20 --set ring.thickness=0.2 --set lattice.seed=4 "
      "--set load.strain_rate=0.02 --set dem.wave_speed=0.925 --set run.snapshots=0 --set "
      "run.threads=2",
      "small_explosion",
      {"wall_time_s", "beam_steps_per_s", "polygon_steps_per_s", "threads", "wave_speed_source"});
}

#ifdef RINGFRAG_HAVE_FEM
// The same ring with the FEM (v_e given, as for the DEM).
TEST(Regression, SmallFemExplosionMatchesTheCommittedSummary) {
  expect_summary_matches(
      "fem --set ring.R=20 --set ring.thickness=0.2 --set lattice.seed=4 "
      "--set load.strain_rate=0.02 --set fem.wave_speed=0.9975 --set run.snapshots=0",
      "small_explosion_fem", {"wall_time_s", "dof_steps_per_s", "ranks", "wave_speed_source"});
}
#endif

TEST(Regression, EveryExampleRuns) {
  std::size_t n = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(RINGFRAG_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".toml") continue;
    ++n;
    const std::string file = entry.path().string();
    const std::string dir = temp_dir(entry.path().stem().string());
    EXPECT_EQ(run("config " + file), 0) << file;
    // A mesh directory is not a run directory (docs/output.md, "Who owns a directory").
    EXPECT_EQ(run("mesh " + file + " --out " + dir + "_mesh"), 0) << file;
    // A short piece of the explosion: the input is valid for the DEM and the run starts.
    EXPECT_EQ(run("dem " + file +
                  " --set run.t_max=0.02 --set run.t_min=0 --set run.snapshots=0 --out " + dir),
              0)
        << file;
#ifdef RINGFRAG_HAVE_FEM
    // The FEM examples (fem_*.toml) start an FEM run as well.
    if (entry.path().stem().string().rfind("fem_", 0) == 0) {
      EXPECT_EQ(run("fem " + file +
                    " --set run.t_max=0.02 --set run.t_min=0 --set run.snapshots=0 --out " + dir),
                0)
          << file;
    }
#endif
    std::filesystem::remove_all(dir);
    std::filesystem::remove_all(dir + "_mesh");
  }
  EXPECT_GE(n, 3u);
}
