// SPDX-License-Identifier: GPL-3.0-or-later
// The cross-method comparison end to end (`ringfrag compare`, docs/compare.md): the DEM
// against the FEM calibrated to it on a small ring agree on the onset of breakup ε̇_c within
// the default factor; the same comparison with the FEM arm ten times stronger (σc and G_c ten
// times the calibrated values, which keeps the cohesive law's shape) makes --check exit 3
// naming ε̇_c. Every verdict of the first comparison is also a regression: it must equal the
// committed tests/regression/expected/compare_dem_fem_small.json (regenerate with
// RINGFRAG_UPDATE_EXPECTED=1 and commit it with the reason). The calibration runs on small
// strips (seconds), cached in the build tree.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/ringfrag_cli.hpp"

namespace {

const std::string kSmallCalibration =
    " --set calibration.width=12 --set 'calibration.convergence_widths=[8]'"
    " --set calibration.samples=2 --set calibration.pull_width=8 --set calibration.pull_samples=2";
// The end rule's floor of these verdicts is 2π R/v_e (the default until 2026-12-25): on a ring
// this small the DEM near its threshold cracks again after a quiet R/v_e, and the floor π moves
// its rate-0.003 point and its α (docs/dem.md, "The floor"), which is not what this test is about.
const std::string kGrid =
    " --set ring.R=10 --set 'sweep.thicknesses=[0.3]'"
    " --set 'sweep.strain_rates=[0.0007,0.001,0.0015,0.002,0.003,0.005,0.01]'"
    " --set sweep.realizations=2 --set run.t_max=8 --set run.t_min=6.283185307179586"
    " --set sweep.workers=2";

std::string fmt_line(const std::string& quantity, const nlohmann::json& thickness,
                     const nlohmann::json& rate, const nlohmann::json& verdict) {
  std::ostringstream line;
  line << quantity << " dR/R=" << thickness.dump();
  if (!rate.is_null()) line << " rate=" << rate.dump();
  line << ": " << verdict.get<std::string>();
  return line.str();
}

nlohmann::json read_json(const std::string& path) {
  nlohmann::json j;
  std::ifstream(path) >> j;
  return j;
}

/// `key = value` of a [table] in a resolved configuration file.
double toml_value(const std::string& path, const std::string& table, const std::string& key) {
  std::ifstream in(path);
  std::string line, current;
  while (std::getline(in, line)) {
    if (line.rfind('[', 0) == 0) current = line.substr(1, line.find(']') - 1);
    if (current == table && line.rfind(key + " = ", 0) == 0)
      return std::stod(line.substr(key.size() + 3));
  }
  return 0.0;
}

/// Every verdict of the first arm against the reference, one line each.
nlohmann::json verdicts(const nlohmann::json& comparison) {
  nlohmann::json out = nlohmann::json::array();
  const nlohmann::json& c = comparison["comparisons"][0];
  for (const auto& r : c["characteristic_rates"])
    out.push_back(
        fmt_line(r["quantity"].get<std::string>(), r["thickness"], nullptr, r["verdict"]));
  for (const auto& f : c["fits"])
    out.push_back(
        fmt_line(f["quantity"].get<std::string>(), f["thickness"], f["strain_rate"], f["verdict"]));
  for (const auto& p : c["points"])
    out.push_back(fmt_line("fragment masses", p["thickness"], p["strain_rate"], p["verdict"]));
  out.push_back("overall " + comparison["overall"].get<std::string>());
  return out;
}

nlohmann::json rate_verdict(const nlohmann::json& comparison, const std::string& quantity) {
  for (const auto& r : comparison["comparisons"][0]["characteristic_rates"])
    if (r["quantity"] == quantity) return r;
  return {};
}

TEST(CompareMethods, CalibratedFemBreaksUpWhereTheDemDoesAndATenTimesStrongerOneDoesNot) {
  const std::string calibrated = ringfrag::testing::scratch_dir("compare_methods", "calibrated");
  const auto r = ringfrag::testing::run_ringfrag_captured("compare" + kSmallCalibration + kGrid +
                                                          " --out " + calibrated);
  ASSERT_EQ(r.status, 0) << r.output;  // without --check the verdicts only inform
  const nlohmann::json c = read_json(calibrated + "/comparison.json");
  const nlohmann::json onset = rate_verdict(c, "rate_c");
  EXPECT_EQ(onset["verdict"], "agree") << onset.dump();
  const std::string expected_path =
      std::string(RINGFRAG_SOURCE_DIR) + "/tests/regression/expected/compare_dem_fem_small.json";
  const nlohmann::json now = verdicts(c);
  if (std::getenv("RINGFRAG_UPDATE_EXPECTED")) {
    std::ofstream(expected_path) << now.dump(2) << "\n";
  } else {
    EXPECT_EQ(now, read_json(expected_path)) << "the verdicts changed:\n" << now.dump(2);
  }
  const double sigma_c = toml_value(calibrated + "/fem/sweep.toml", "cohesive", "sigma_c");
  const double g_c = toml_value(calibrated + "/fem/sweep.toml", "cohesive", "G_c");
  ASSERT_GT(sigma_c, 0.0);
  EXPECT_NE(sigma_c, 0.003);  // the calibrated value, not the default

  const std::string strong = ringfrag::testing::scratch_dir("compare_methods", "strong");
  std::ostringstream set;
  set.precision(17);
  set << " --set compare.arms.fem.set.cohesive.sigma_c=" << 10 * sigma_c
      << " --set compare.arms.fem.set.cohesive.G_c=" << 10 * g_c;
  const auto s = ringfrag::testing::run_ringfrag_captured(
      "compare" + kSmallCalibration + kGrid + set.str() +
      " --set compare.pictures=0.3:0.003 --check --out " + strong);
  EXPECT_EQ(s.status, 3) << s.output;
  EXPECT_NE(s.output.find("disagree: rate_c at dR/R = 0.3"), std::string::npos) << s.output;
  EXPECT_NEAR(toml_value(strong + "/fem/sweep.toml", "cohesive", "sigma_c"), 10 * sigma_c,
              1e-12 * sigma_c);  // the arm's set applies over the calibration
  // ... and so does the picture of that arm (it ran the calibrated values once).
  const std::string picture = strong + "/pictures/fem/t0.3_rate0.003_r0/config.toml";
  EXPECT_NEAR(toml_value(picture, "cohesive", "sigma_c"), 10 * sigma_c, 1e-12 * sigma_c);
  EXPECT_NEAR(toml_value(picture, "cohesive", "G_c"), 10 * g_c, 1e-12 * g_c);
  std::filesystem::remove_all(calibrated);
  std::filesystem::remove_all(strong);
}

}  // namespace
