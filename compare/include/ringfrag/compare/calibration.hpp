// SPDX-License-Identifier: GPL-3.0-or-later
// The calibration of one method's material to another's (docs/calibration.md): both are measured
// with the same material probe (common/material_probe.hpp) on the same strips of the same lattice —
// modulus, Poisson's ratio, strength and fracture energy — plus each method's own wave speed,
// and the target's parameters named by its MaterialKeys are set so that its *sample*
// (interfaces included) is the reference's material:
//
//   elastic   E_t ← E_t·E_ref/E, ν_t ← ν_t + (ν_ref − ν), repeated until both agree to
//             calibration.tolerance (the sample's response is nearly linear in both);
//   strength  σ_t and G_t set from the least-squares gain of all pulls so far
//             (σ_t ← σ_ref·Σσ_t,i/Σσ_i), repeated until both agree to
//             calibration.strength_tolerance (2 %: a pull resolves its peak to about 1 %);
//   check     the calibrated target measured once more, and its wave speed by its own probe.
//
// That is the *static* material: the quasi-static pull (calibration.pull_rate ≪ 1). The ring
// breaks up dynamically, so the calibration also measures both methods at the pull rates of
// calibration.dynamic_rates (ε̇L/v_e up to the order of one, the ring's range), with their
// default dissipation on, and derives the target's *dynamic* material: the elastic parameters
// as before, strength and fracture energy set by the same least-squares gain so that the mean
// over the rates of ln(target / reference) vanishes for both the peak stress and the energy
// dissipated per unit length of broken links. What is left at each rate — the rate dependence
// one method has and the other lacks — is reported, not fitted. calibration.material says which
// of the two materials fem.calibration = dem applies.
//
// The result is a typed Calibration (written as calibration.json by `ringfrag calibrate`), and
// the derived parameters are cached per reference material, target configuration and probe
// (cache file calibration.json), so that `fem.calibration = dem` costs a lookup after the first
// run. compare/ knows the methods only through Method (material, material_keys).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/material_probe.hpp"
#include "ringfrag/common/method.hpp"

namespace ringfrag::compare {

/// Which calibrated material fem.calibration applies (calibration.material).
enum class CalibratedMaterial { static_pull, dynamic };

/// The calibration.* keys: the probe's sizes and samples, the pull rates, which material is
/// applied, the tolerances; each bound once (common/parameter_binding.hpp).
struct CalibrationParameters {
  MaterialProbe probe;  ///< its sizes, samples and rates; the rest keeps MaterialProbe's values
  CalibratedMaterial material = CalibratedMaterial::dynamic;
  double tolerance = 1e-3, strength_tolerance = 0.02;

  template <class Binder>
  void bind(Binder& b) {
    b.real("calibration.width", probe.width, "l0",
           "width W of the strips whose static moduli are the calibration's (length 2W)",
           Range{4.0, 1000.0, false, false});
    b.real_list("calibration.convergence_widths", probe.convergence_widths, "l0",
                "smaller strip widths measured too, for the convergence table",
                Range{4.0, 1000.0, false, false});
    b.integer("calibration.samples", probe.samples, "",
              "lattices (seeds) per strip width of the static tests", Range{1.0, 1000.0});
    b.real("calibration.pull_width", probe.pull_width, "l0",
           "width of the strips pulled to failure (length 2W)", Range{4.0, 200.0, false, false});
    b.integer("calibration.pull_samples", probe.pull_samples, "",
              "lattices (seeds) pulled to failure", Range{1.0, 1000.0});
    b.real("calibration.pull_rate", probe.pull_rate, "1",
           "pull speed of the strength test: the ends part at this fraction of v_e "
           "(quasi-static: << 1)",
           Range{0.0, 0.1, true, false});
    b.real_list("calibration.dynamic_rates", probe.dynamic_rates, "1",
                "pull speeds of the dynamic material, each as the fraction of v_e at which "
                "the ends part (eps_rate L / v_e; a ring of radius R at the normalised rate "
                "r is pulled at r L/R, L = 2 pull_width)",
                Range{0.0, 2.0, true, false});
    b.choice(
        "calibration.material", material,
        "which calibrated material fem.calibration applies: static (the quasi-static "
        "pull) or dynamic (the pulls at calibration.dynamic_rates)",
        {{CalibratedMaterial::static_pull, "static"}, {CalibratedMaterial::dynamic, "dynamic"}});
    b.real("calibration.tolerance", tolerance, "1",
           "agreement of E (relative) and nu (absolute) that ends the elastic iteration",
           Range{1e-6, 0.1, false, false});
    b.real("calibration.strength_tolerance", strength_tolerance, "1",
           "relative agreement of strength and fracture energy that ends their iteration "
           "(the pulls resolve them to about 1 %)",
           Range{1e-4, 0.5, false, false});
  }
  static CalibrationParameters from_config(const Config& config);
};

/// Declares the calibration.* keys (CalibrationParameters).
void declare_calibration_parameters(ParameterRegistry& registry);
/// The probe of CalibrationParameters::from_config(config).
MaterialProbe material_probe_from_config(const Config& config);

/// One method's material as measured.
struct MaterialReport {
  std::string method;
  ElasticMeasurement elastic;
  double wave_speed = 0;  ///< by the method's own wave probe [l0/t]
  StrengthMeasurement strength;
};

struct CalibratedParameter {
  std::string key;
  double value = 0;
  double before = 0;  ///< the configured value it replaces
};

/// The dynamic material: both methods at every rate of calibration.dynamic_rates.
struct DynamicCalibration {
  std::vector<double> pull_rates;                   ///< ε̇L/v_e
  std::vector<StrengthMeasurement> reference;       ///< the reference at each rate
  std::vector<StrengthMeasurement> target_static;   ///< the statically calibrated target
  std::vector<StrengthMeasurement> target_dynamic;  ///< the dynamically calibrated target
  std::vector<CalibratedParameter> parameters;      ///< every calibrated key; `before`: the static
  int iterations = 0;
  bool measured() const { return !pull_rates.empty(); }
};

struct Calibration {
  std::string reference, target;
  std::string cache_key;  ///< what the result depends on
  MaterialReport reference_material;
  MaterialReport target_before;  ///< the target as configured (elastic and wave speed only)
  MaterialReport target_after;   ///< the calibrated target
  std::vector<CalibratedParameter> parameters;  ///< the static material
  DynamicCalibration dynamic;                   ///< none when calibration.dynamic_rates is empty
  int elastic_iterations = 0, strength_iterations = 0;
  double tolerance = 0;
  double seconds = 0;
};

using CalibrationLog = std::function<void(const std::string&)>;

/// Measures `reference` and calibrates `target` to it, both from `config` (which holds every
/// key of both). Collective over `communicator`. Throws ConfigError naming the target's
/// calibration key when the target has no adjustable material, std::runtime_error when a
/// measurement fails.
Calibration calibrate(const Config& config, const Method& reference, const Method& target,
                      Communicator communicator, const CalibrationLog& log = {});

nlohmann::json to_json(const Calibration& calibration);

/// What the calibration depends on: the reference method's keys, the lattice, the target's keys
/// except those the calibration sets, and the probe.
std::string calibration_cache_key(const Config& config, const Method& reference,
                                  const Method& target);

/// `config` with the target's calibrated parameters set, when the target's calibration key
/// names a method (else `config` as it is): the material calibration.material names, static or
/// dynamic (ConfigError naming it when the dynamic one was not measured: calibration.dynamic_rates
/// empty). The parameters come from the cache, or from a calibration run now (and cached).
/// *from_cache tells which.
Config apply_calibration(const Config& config, const MethodRegistry& methods, const Method& target,
                         Communicator communicator, const CalibrationLog& log = {},
                         bool* from_cache = nullptr);

}  // namespace ringfrag::compare
