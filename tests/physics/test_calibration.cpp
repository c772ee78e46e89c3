// SPDX-License-Identifier: GPL-3.0-or-later
// The calibration of the FEM to the DEM (compare/calibration.hpp) on small strips: after it the
// FEM sample — interfaces included — has the DEM lattice's modulus and Poisson's ratio to the
// elastic tolerance, its strength and fracture energy to the strength tolerance, and its own
// wave probe then measures the DEM's wave speed within 1 % (nothing in the calibration fits the
// wave speed: it follows from E, ν and ρ if both models are the same elastic solid). The
// dynamic material: after it the mean over the pull rates of ln(FEM / DEM) is within the
// strength tolerance for both the dynamic strength and the dynamic fracture energy. The cached
// result is what fem.calibration = dem applies, the static or the dynamic material as
// calibration.material says.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/compare/calibration.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"
#include "ringfrag/fem/fem_method.hpp"

namespace {

using namespace ringfrag;

MethodRegistry both_methods() {
  MethodRegistry m;
  m.add(dem::dem_method());
  m.add(fem::fem_method());
  return m;
}

/// Small strips: 2 lattices of 24 × 12 l0 (and 16 × 8 l0) for the moduli, 2 of 16 × 8 l0 pulled.
Config small_calibration(const ParameterRegistry& registry) {
  Config c(registry);
  c.set("calibration.width", 12.0);
  c.set("calibration.convergence_widths", std::vector<double>{8.0});
  c.set("calibration.samples", std::int64_t{2});
  c.set("calibration.pull_width", 8.0);
  c.set("calibration.pull_samples", std::int64_t{2});
  c.set("calibration.dynamic_rates", std::vector<double>{0.01, 0.1});
  return c;
}

TEST(Calibration, TheCalibratedFemIsTheDemMaterial) {
  const MethodRegistry methods = both_methods();
  const ParameterRegistry registry = ringfrag::app::program_parameters(methods);
  const Config config = small_calibration(registry);
  const compare::Calibration c =
      compare::calibrate(config, methods.find("dem"), methods.find("fem"), Communicator::self,
                         [](const std::string& line) { std::cout << line << "\n"; });
  const auto& ref = c.reference_material;
  const auto& fem = c.target_after;
  const double tol = config.real("calibration.tolerance");
  const double strength_tol = config.real("calibration.strength_tolerance");
  EXPECT_NEAR(fem.elastic.young.mean, ref.elastic.young.mean, tol * ref.elastic.young.mean);
  EXPECT_NEAR(fem.elastic.poisson.mean, ref.elastic.poisson.mean, tol);
  EXPECT_NEAR(fem.strength.strength.mean, ref.strength.strength.mean,
              strength_tol * ref.strength.strength.mean);
  EXPECT_NEAR(fem.strength.fracture_energy.mean, ref.strength.fracture_energy.mean,
              strength_tol * ref.strength.fracture_energy.mean);
  // Not fitted: the wave speeds of the two methods' own probes.
  EXPECT_NEAR(fem.wave_speed, ref.wave_speed, 0.01 * ref.wave_speed);
  // Before it they differ (so that this test can fail): the FEM's defaults are stiffer.
  EXPECT_GT(std::abs(c.target_before.wave_speed / ref.wave_speed - 1), 0.03);
  ASSERT_EQ(c.parameters.size(), 4u);
  EXPECT_EQ(c.parameters[0].key, "fem.young_modulus");

  // The dynamic material: what the fit sets to zero is the mean over the rates of the log
  // ratios; what is left at each rate is the rate dependence one method has and the other not
  // (reported, not fitted).
  const compare::DynamicCalibration& d = c.dynamic;
  ASSERT_EQ(d.pull_rates.size(), 2u);
  ASSERT_EQ(d.reference.size(), 2u);
  ASSERT_EQ(d.target_dynamic.size(), 2u);
  const auto mean_log_ratio = [&](const std::vector<StrengthMeasurement>& fem_curve, bool energy) {
    double sum = 0;
    for (std::size_t k = 0; k < fem_curve.size(); ++k)
      sum +=
          std::log(energy ? fem_curve[k].fracture_energy.mean / d.reference[k].fracture_energy.mean
                          : fem_curve[k].strength.mean / d.reference[k].strength.mean);
    return sum / static_cast<double>(fem_curve.size());
  };
  EXPECT_LT(std::abs(mean_log_ratio(d.target_dynamic, false)), strength_tol);
  EXPECT_LT(std::abs(mean_log_ratio(d.target_dynamic, true)), strength_tol);
  // The static material does not match it (so that this can fail): the statically calibrated
  // FEM is stronger than the DEM when pulled fast — its cohesive zones take time to open.
  EXPECT_GT(mean_log_ratio(d.target_static, false), 0.1);
  // The elastic parameters are the static ones; strength and fracture energy are refitted.
  ASSERT_EQ(d.parameters.size(), 4u);
  EXPECT_EQ(d.parameters[0].value, c.parameters[0].value);
  EXPECT_NE(d.parameters[2].value, c.parameters[2].value);
}

TEST(Calibration, FemCalibrationDemAppliesTheCachedParameters) {
  const MethodRegistry methods = both_methods();
  const ParameterRegistry registry = ringfrag::app::program_parameters(methods);
  Config config = small_calibration(registry);
  config.set("fem.calibration", std::string("dem"));
  config.set("calibration.material", std::string("static"));
  bool from_cache = false;
  const Config first = compare::apply_calibration(config, methods, methods.find("fem"),
                                                  Communicator::self, {}, &from_cache);
  const Config second = compare::apply_calibration(config, methods, methods.find("fem"),
                                                   Communicator::self, {}, &from_cache);
  EXPECT_TRUE(from_cache);  // the first call measured (or found) it, the second reads it
  for (const char* key :
       {"fem.young_modulus", "fem.poisson_ratio", "cohesive.sigma_c", "cohesive.G_c"}) {
    EXPECT_EQ(first.real(key), second.real(key)) << key;
    EXPECT_NE(first.real(key), config.real(key)) << key;
  }
  // calibration.material = dynamic (the default) applies the dynamic material of the same
  // calibration (the key does not enter the cache key: one measurement gives both).
  Config dynamic = config;
  dynamic.set("calibration.material", std::string("dynamic"));
  const Config third = compare::apply_calibration(dynamic, methods, methods.find("fem"),
                                                  Communicator::self, {}, &from_cache);
  EXPECT_TRUE(from_cache);
  EXPECT_EQ(third.real("fem.young_modulus"), first.real("fem.young_modulus"));
  EXPECT_NE(third.real("cohesive.sigma_c"), first.real("cohesive.sigma_c"));
  // A cached entry without one of the calibrated keys is not used: measured again, one line
  // says why, and the entry is replaced.
  nlohmann::json damaged = nlohmann::json::object();
  damaged["parameters"] = {
      {"fem.young_modulus", 0.9}, {"fem.poisson_ratio", 0.1}, {"cohesive.sigma_c", 0.002}};
  const std::string cache_key =
      compare::calibration_cache_key(config, methods.find("dem"), methods.find("fem"));
  store_cached_document("calibration.json", cache_key, damaged);
  std::string said;
  const Config remeasured = compare::apply_calibration(
      config, methods, methods.find("fem"), Communicator::self,
      [&](const std::string& line) { said += line + "\n"; }, &from_cache);
  EXPECT_FALSE(from_cache);
  EXPECT_NE(said.find("the cached calibration is not valid (parameters has no cohesive.G_c)"),
            std::string::npos)
      << said;
  EXPECT_EQ(remeasured.real("cohesive.G_c"), first.real("cohesive.G_c"));  // deterministic
  compare::apply_calibration(config, methods, methods.find("fem"), Communicator::self, {},
                             &from_cache);
  EXPECT_TRUE(from_cache);  // the entry was replaced
  // "none" changes nothing; the DEM has no calibration key.
  config.set("fem.calibration", std::string("none"));
  EXPECT_EQ(compare::apply_calibration(config, methods, methods.find("fem"), Communicator::self)
                .real("fem.young_modulus"),
            config.real("fem.young_modulus"));
}

}  // namespace
