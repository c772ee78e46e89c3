// SPDX-License-Identifier: GPL-3.0-or-later
// Regression: a small DEM explosion against its committed summary (tests/regression/expected/),
// and every example input file runs.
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

#include "support/ringfrag_cli.hpp"

namespace {

int run(const std::string& args) { return ringfrag::testing::run_ringfrag(args); }
std::string temp_dir(const std::string& name) { return ringfrag::testing::scratch_dir("regression", name); }

void compare(const nlohmann::json& expected, const nlohmann::json& actual, const std::string& path) {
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

}  // namespace

TEST(Regression, SmallExplosionMatchesTheCommittedSummary) {
  const std::string dir = temp_dir("small");
  ASSERT_EQ(run("dem --set ring.R=20 --set ring.thickness=0.2 --set lattice.seed=4 "
                "--set load.strain_rate=0.02 --set dem.wave_speed=0.925 --set run.snapshots=0 --set run.threads=2 --out " + dir),
            0);
  nlohmann::json actual;
  std::ifstream(dir + "/summary.json") >> actual;
  // Machine-dependent entries are not part of the expectation.
  for (const char* key : {"wall_time_s", "beam_steps_per_s", "polygon_steps_per_s", "threads",
                          "wave_speed_source"})
    actual.erase(key);
  const std::string expected_file = std::string(RINGFRAG_SOURCE_DIR) + "/tests/regression/expected/small_explosion.json";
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

TEST(Regression, EveryExampleRuns) {
  std::size_t n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(RINGFRAG_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".toml") continue;
    ++n;
    const std::string file = entry.path().string();
    const std::string dir = temp_dir(entry.path().stem().string());
    EXPECT_EQ(run("config " + file), 0) << file;
    EXPECT_EQ(run("mesh " + file + " --out " + dir), 0) << file;
    // A short piece of the explosion: the input is valid for the DEM and the run starts.
    EXPECT_EQ(run("dem " + file + " --set run.t_max=0.02 --set run.t_min=0 --set run.snapshots=0 --out " + dir), 0)
        << file;
    std::filesystem::remove_all(dir);
  }
  EXPECT_GE(n, 3u);
}
