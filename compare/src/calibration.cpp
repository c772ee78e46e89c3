// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/compare/calibration.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag::compare {

void declare_calibration_parameters(ParameterRegistry& registry) {
  declare_parameters<CalibrationParameters>(registry);
}

CalibrationParameters CalibrationParameters::from_config(const Config& config) {
  return read_parameters<CalibrationParameters>(config);
}

MaterialProbe material_probe_from_config(const Config& config) {
  return CalibrationParameters::from_config(config).probe;
}

namespace {

/// The keys of a method's own parameters (those its declare_parameters adds).
std::vector<std::string> method_keys(const Method& m) {
  ParameterRegistry r;
  if (m.declare_parameters) m.declare_parameters(r);
  std::vector<std::string> keys;
  for (const auto& spec : r.specs()) keys.push_back(spec.name);
  return keys;
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

/// The measured wave speed of `method` for `config` (its probe, or the configured value).
double wave_speed_of(const Method& method, const Config& config) {
  const std::string& key = method.material_keys.wave_speed;
  if (key.empty()) return 0.0;
  if (config.real(key) > 0) return config.real(key);
  if (!method.prepare_campaign) return 0.0;
  return method.prepare_campaign(config).real(key);
}

void set_real(Config& c, const std::string& key, double v) {
  c.set(key, ParameterValue{v});
}

double relative(double value, double reference) {
  return value / reference - 1.0;
}

/// The least-squares gain through the origin of a response proportional to its parameter, over
/// every step so far: next() takes this step's parameter and response and returns the parameter
/// that would give `reference` — which averages the measurements' scatter out instead of
/// chasing it, as a plain ratio update does.
struct LeastSquaresGain {
  double parameters = 0, responses = 0;
  double next(double parameter, double response, double reference) {
    parameters += parameter;
    responses += response;
    return reference * parameters / responses;
  }
};

}  // namespace

std::string calibration_cache_key(const Config& config, const Method& reference,
                                  const Method& target) {
  const MaterialKeys& k = target.material_keys;
  std::vector<std::string> set_by_calibration = k.calibrated();
  set_by_calibration.push_back(k.wave_speed);
  set_by_calibration.push_back(k.calibration);
  std::vector<std::string> keys = {"lattice.type", "lattice.disorder", "mesh.min_area"};
  for (const auto& spec : config.registry().specs())
    if (starts_with(spec.name, "material.") ||
        (starts_with(spec.name, "calibration.") && spec.name != "calibration.material"))
      keys.push_back(spec.name);  // calibration.material chooses from what is measured
  for (const Method* m : {&reference, &target})
    for (const std::string& key : method_keys(*m)) {
      if (std::find(set_by_calibration.begin(), set_by_calibration.end(), key) !=
          set_by_calibration.end())
        continue;
      if (key == "run.threads") continue;  // changes no result
      keys.push_back(key);
    }
  // The shared integration keys the DEM's pull uses.
  for (const char* shared : {"run.integrator", "run.dt_safety"})
    if (config.registry().find(shared)) keys.push_back(shared);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  // v2: the pulls' end cells move with the homogeneous field (v1: driven at ∓ε̇L/2).
  std::string out = fmt::format("v2 {} -> {}", reference.name, target.name);
  for (const std::string& key : keys)
    if (config.registry().find(key)) out += fmt::format(" {}={}", key, config.value_text(key));
  // The strips of the probes follow the sliver rule; the drop rule's key is the one used before
  // the rule existed, so that calibrations cached then stay valid.
  if (config.registry().find("mesh.sliver_rule") &&
      MeshParameters::from_config(config).sliver_rule != SliverRule::drop)
    out += fmt::format(" mesh.sliver_rule={}", config.value_text("mesh.sliver_rule"));
  return out;
}

namespace {

/// What every step of one calibration shares.
struct CalibrationContext {
  const Method& reference;
  const Method& target;
  const MaterialKeys& keys;
  const MaterialProbe& probe;
  const MeshParameters& lattice;
  Communicator communicator;
  const CalibrationLog& log;
  void say(const std::string& line) const {
    if (log) log(line);
  }
};

/// Refuses a pair of methods that cannot be calibrated (ConfigError naming the target's
/// calibration key).
void check_calibratable(const Method& reference, const Method& target) {
  const MaterialKeys& keys = target.material_keys;
  if (!reference.material)
    throw ConfigError(keys.calibration.empty() ? "calibration" : keys.calibration,
                      fmt::format("method {} cannot be measured as a material", reference.name));
  if (!target.material || keys.young_modulus.empty() || keys.poisson_ratio.empty() ||
      keys.strength.empty() || keys.fracture_energy.empty())
    throw ConfigError(
        keys.calibration.empty() ? "calibration" : keys.calibration,
        fmt::format("method {} has no material parameters a calibration can set", target.name));
}

/// The reference material: its static moduli, wave speed, strength and fracture energy.
MaterialReport measure_reference(const CalibrationContext& x, const Config& config) {
  const MaterialProbe& probe = x.probe;
  MaterialReport ref;
  ref.method = x.reference.name;
  const MaterialModel model = x.reference.material(config, x.communicator);
  x.say(fmt::format("{}: static tests on {} strips of widths {} and {} l0", x.reference.name,
                    probe.samples, fmt::join(probe.convergence_widths, ", "), probe.width));
  ref.elastic = measure_elastic(probe, x.lattice, model.elastic, x.communicator, true);
  ref.wave_speed = wave_speed_of(x.reference, config);
  x.say(fmt::format("{}: E = {:.5g} ± {:.2g}, nu = {:.4f} ± {:.4f}, v_e = {:.5g}", x.reference.name,
                    ref.elastic.young.mean, ref.elastic.young.error, ref.elastic.poisson.mean,
                    ref.elastic.poisson.error, ref.wave_speed));
  x.say(fmt::format("{}: pulling {} strips of width {} l0 to failure", x.reference.name,
                    probe.pull_samples, probe.pull_width));
  ref.strength = measure_strength(probe, x.lattice, model.pull, ref.wave_speed, x.reference.name);
  x.say(fmt::format("{}: strength {:.5g} ± {:.2g}, fracture energy {:.5g} ± {:.2g}",
                    x.reference.name, ref.strength.strength.mean, ref.strength.strength.error,
                    ref.strength.fracture_energy.mean, ref.strength.fracture_energy.error));
  return ref;
}

/// Elastic: E and ν of the target's bulk in `c` until its sample matches the reference's (from
/// `elastic`, the target as configured); returns the last sample.
ElasticMeasurement calibrate_elastic(const CalibrationContext& x, Config& c,
                                     const MaterialReport& ref, ElasticMeasurement elastic,
                                     double tolerance, int& iterations) {
  const MaterialKeys& keys = x.keys;
  for (int it = 1;; ++it) {
    const double e_error = relative(elastic.young.mean, ref.elastic.young.mean);
    const double nu_error = elastic.poisson.mean - ref.elastic.poisson.mean;
    iterations = it - 1;
    if (std::abs(e_error) < tolerance && std::abs(nu_error) < tolerance) return elastic;
    if (it > 12)
      throw std::runtime_error(fmt::format(
          "calibration: the elastic iteration did not converge (E off by {:.2g}, nu by {:.2g})",
          e_error, nu_error));
    set_real(c, keys.young_modulus, c.real(keys.young_modulus) / (1.0 + e_error));
    set_real(c, keys.poisson_ratio, std::clamp(c.real(keys.poisson_ratio) - nu_error, -0.9, 0.49));
    elastic = measure_elastic(x.probe, x.lattice, x.target.material(c, x.communicator).elastic,
                              x.communicator, false);
    x.say(fmt::format(
        "{} elastic iteration {}: {} = {:.6g}, {} = {:.5f} -> E = {:.5g}, nu = {:.4f}",
        x.target.name, it, keys.young_modulus, c.real(keys.young_modulus), keys.poisson_ratio,
        c.real(keys.poisson_ratio), elastic.young.mean, elastic.poisson.mean));
  }
}

/// Strength and fracture energy of the pulled strips. Both are proportional to the parameters at
/// fixed elasticity (the cohesive law scales with σc at fixed shape), but measured with a
/// resolution of ~1 % (the peak of a windowed force, discrete breaks): each step sets the
/// parameter to reference / (Σ measured / Σ parameter) over all steps so far — the
/// least-squares gain through the origin — which averages that scatter out instead of chasing
/// it. Returns the last measurement.
StrengthMeasurement calibrate_strength(const CalibrationContext& x, Config& c,
                                       const MaterialReport& ref, double pull_wave_speed,
                                       double strength_tolerance, int& iterations) {
  const MaterialKeys& keys = x.keys;
  LeastSquaresGain strength_gain, energy_gain;
  for (int it = 1;; ++it) {
    StrengthMeasurement strength =
        measure_strength(x.probe, x.lattice, x.target.material(c, x.communicator).pull,
                         pull_wave_speed, x.target.name);
    const double s_error = relative(strength.strength.mean, ref.strength.strength.mean);
    const double g_error =
        relative(strength.fracture_energy.mean, ref.strength.fracture_energy.mean);
    x.say(
        fmt::format("{} strength iteration {}: {} = {:.6g}, {} = {:.6g} -> strength {:.5g} "
                    "({:+.2f} %), fracture energy {:.5g} ({:+.2f} %)",
                    x.target.name, it, keys.strength, c.real(keys.strength), keys.fracture_energy,
                    c.real(keys.fracture_energy), strength.strength.mean, 100 * s_error,
                    strength.fracture_energy.mean, 100 * g_error));
    iterations = it - 1;
    if (std::abs(s_error) < strength_tolerance && std::abs(g_error) < strength_tolerance)
      return strength;
    if (it > 8)
      throw std::runtime_error(fmt::format(
          "calibration: the strength iteration did not converge to calibration.strength_tolerance "
          "= {:g} (strength off by {:.2g}, fracture energy by {:.2g})",
          strength_tolerance, s_error, g_error));
    set_real(c, keys.strength,
             strength_gain.next(c.real(keys.strength), strength.strength.mean,
                                ref.strength.strength.mean));
    set_real(c, keys.fracture_energy,
             energy_gain.next(c.real(keys.fracture_energy), strength.fracture_energy.mean,
                              ref.strength.fracture_energy.mean));
  }
}

/// The dynamic material: both methods pulled at every rate of calibration.dynamic_rates, the
/// target from its static calibration `c`; then its strength and fracture energy set by the same
/// least-squares gain, now on the mean over the rates of ln(target / reference), so that no one
/// rate decides.
DynamicCalibration calibrate_dynamic(const CalibrationContext& x, const Config& config,
                                     const Config& c, double pull_wave_speed,
                                     double strength_tolerance) {
  const MaterialKeys& keys = x.keys;
  DynamicCalibration d;
  d.pull_rates = x.probe.dynamic_rates;
  const auto pulls = [&](const Method& method, const Config& config_of) {
    std::vector<StrengthMeasurement> curve;
    const MaterialModel model = method.material(config_of, x.communicator);
    const MakePullSample& pull = model.dynamic_pull ? model.dynamic_pull : model.pull;
    for (double rate : d.pull_rates) {
      MaterialProbe at = x.probe;
      at.pull_rate = rate;
      curve.push_back(measure_strength(at, x.lattice, pull, pull_wave_speed, method.name));
    }
    return curve;
  };
  // mean over the rates of ln(target / reference), of the strength or the fracture energy
  const auto mean_log_ratio = [&](const std::vector<StrengthMeasurement>& curve, bool energy) {
    double sum = 0;
    for (std::size_t k = 0; k < curve.size(); ++k) {
      const Measured& a = energy ? curve[k].fracture_energy : curve[k].strength;
      const Measured& b = energy ? d.reference[k].fracture_energy : d.reference[k].strength;
      sum += std::log(a.mean / b.mean);
    }
    return sum / static_cast<double>(curve.size());
  };
  x.say(fmt::format("{}: pulling {} strips at eps_rate L/v_e = {}", x.reference.name,
                    x.probe.pull_samples, fmt::join(d.pull_rates, ", ")));
  d.reference = pulls(x.reference, config);
  d.target_static = pulls(x.target, c);
  Config dyn = c;
  std::vector<StrengthMeasurement> curve = d.target_static;
  LeastSquaresGain dynamic_strength_gain, dynamic_energy_gain;
  for (int it = 1;; ++it) {
    const double s_error = mean_log_ratio(curve, false);
    const double g_error = mean_log_ratio(curve, true);
    x.say(
        fmt::format("{} dynamic iteration {}: {} = {:.6g}, {} = {:.6g} -> mean ln(strength "
                    "ratio) {:+.4f}, mean ln(fracture energy ratio) {:+.4f}",
                    x.target.name, it, keys.strength, dyn.real(keys.strength), keys.fracture_energy,
                    dyn.real(keys.fracture_energy), s_error, g_error));
    d.iterations = it - 1;
    if (std::abs(s_error) < strength_tolerance && std::abs(g_error) < strength_tolerance) break;
    if (it > 8)
      throw std::runtime_error(fmt::format(
          "calibration: the dynamic iteration did not converge to "
          "calibration.strength_tolerance = {:g} (mean ln ratio of the strength {:.2g}, of "
          "the fracture energy {:.2g})",
          strength_tolerance, s_error, g_error));
    // As in the static iteration, with the response in units of the reference's:
    // exp(mean ln ratio), the reference 1.
    set_real(dyn, keys.strength,
             dynamic_strength_gain.next(dyn.real(keys.strength), std::exp(s_error), 1.0));
    set_real(dyn, keys.fracture_energy,
             dynamic_energy_gain.next(dyn.real(keys.fracture_energy), std::exp(g_error), 1.0));
    curve = pulls(x.target, dyn);
  }
  d.target_dynamic = curve;
  for (const std::string& key : keys.calibrated())
    d.parameters.push_back({key, dyn.real(key), c.real(key)});
  return d;
}

}  // namespace

Calibration calibrate(const Config& config, const Method& reference, const Method& target,
                      Communicator communicator, const CalibrationLog& log) {
  const auto start = std::chrono::steady_clock::now();
  check_calibratable(reference, target);
  const MaterialKeys& keys = target.material_keys;
  const CalibrationParameters parameters = CalibrationParameters::from_config(config);
  const MeshParameters lattice = MeshParameters::from_config(config);
  const CalibrationContext x{reference, target, keys, parameters.probe, lattice, communicator, log};

  Calibration out;
  out.reference = reference.name;
  out.target = target.name;
  out.cache_key = calibration_cache_key(config, reference, target);
  out.tolerance = parameters.tolerance;
  out.reference_material = measure_reference(x, config);
  const MaterialReport& ref = out.reference_material;
  // The pulls of both methods run at the same ε̇, the reference's.
  const double pull_wave_speed = ref.wave_speed;

  // The target as configured.
  Config c = config;
  out.target_before.method = target.name;
  out.target_before.elastic = measure_elastic(
      x.probe, lattice, target.material(c, communicator).elastic, communicator, false);
  out.target_before.wave_speed = wave_speed_of(target, c);
  x.say(fmt::format("{} as configured: E = {:.5g}, nu = {:.4f}, v_e = {:.5g}", target.name,
                    out.target_before.elastic.young.mean, out.target_before.elastic.poisson.mean,
                    out.target_before.wave_speed));
  const ElasticMeasurement elastic = calibrate_elastic(
      x, c, ref, out.target_before.elastic, parameters.tolerance, out.elastic_iterations);
  const StrengthMeasurement strength = calibrate_strength(
      x, c, ref, pull_wave_speed, parameters.strength_tolerance, out.strength_iterations);
  if (!x.probe.dynamic_rates.empty())
    out.dynamic = calibrate_dynamic(x, config, c, pull_wave_speed, parameters.strength_tolerance);

  // The calibrated target: its elastic sample (the last iteration), strength, own wave speed.
  Config measured_target = c;
  if (!keys.wave_speed.empty()) set_real(measured_target, keys.wave_speed, 0.0);
  out.target_after.method = target.name;
  out.target_after.elastic = elastic;
  out.target_after.strength = strength;
  out.target_after.wave_speed = wave_speed_of(target, measured_target);
  x.say(fmt::format("{} calibrated: v_e = {:.5g} ({:+.2f} % against {})", target.name,
                    out.target_after.wave_speed,
                    100 * relative(out.target_after.wave_speed, ref.wave_speed), reference.name));
  for (const std::string& key : keys.calibrated())
    out.parameters.push_back({key, c.real(key), config.real(key)});
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

namespace {

nlohmann::json to_json(const Measured& m) {
  return {{"mean", m.mean}, {"spread", m.spread}, {"error", m.error}, {"n", m.n}};
}

nlohmann::json to_json(const ElasticMeasurement& e) {
  nlohmann::json convergence = nlohmann::json::array();
  for (const ElasticWidth& w : e.convergence)
    convergence.push_back({{"width", w.width},
                           {"young_modulus", to_json(w.young)},
                           {"poisson_ratio", to_json(w.poisson)},
                           {"strain_modulus", to_json(w.strain_modulus)}});
  nlohmann::json samples = nlohmann::json::array();
  for (const ElasticSampleResult& s : e.samples)
    samples.push_back({{"width", s.width},
                       {"length", s.length},
                       {"seed", s.seed},
                       {"cells", s.cells},
                       {"dofs", s.dofs},
                       {"young_modulus", s.young},
                       {"poisson_ratio", s.poisson},
                       {"strain_modulus", s.strain_modulus},
                       {"density", s.density},
                       {"iterations", s.iterations},
                       {"seconds", s.seconds},
                       {"solver", s.solver}});
  return {{"young_modulus", to_json(e.young)},
          {"poisson_ratio", to_json(e.poisson)},
          {"strain_modulus", to_json(e.strain_modulus)},
          {"density", to_json(e.density)},
          {"bar_wave_speed", e.bar_wave_speed()},
          {"convergence", convergence},
          {"samples", samples}};
}

nlohmann::json to_json(const StrengthMeasurement& s) {
  nlohmann::json samples = nlohmann::json::array();
  for (const StrengthSampleResult& r : s.samples)
    samples.push_back({{"seed", r.seed},
                       {"cells", r.cells},
                       {"strength", r.strength},
                       {"peak_strain", r.peak_strain},
                       {"dissipated", r.dissipated},
                       {"crack_length", r.crack_length},
                       {"fracture_energy", r.fracture_energy},
                       {"links_broken", r.links_broken},
                       {"seconds", r.seconds}});
  return {{"strength", to_json(s.strength)},
          {"fracture_energy", to_json(s.fracture_energy)},
          {"peak_strain", to_json(s.peak_strain)},
          {"strain_rate", s.rate},
          {"samples", samples}};
}

nlohmann::json to_json(const DynamicCalibration& d) {
  nlohmann::json parameters = nlohmann::json::object(), static_ones = nlohmann::json::object(),
                 rates = nlohmann::json::array();
  for (const CalibratedParameter& p : d.parameters) {
    parameters[p.key] = p.value;
    static_ones[p.key] = p.before;
  }
  for (std::size_t k = 0; k < d.pull_rates.size(); ++k) {
    const StrengthMeasurement &r = d.reference[k], &s = d.target_static[k],
                              &t = d.target_dynamic[k];
    rates.push_back(
        {{"pull_rate", d.pull_rates[k]},
         {"strain_rate", r.rate},
         {"reference", to_json(r)},
         {"target_static", to_json(s)},
         {"target_dynamic", to_json(t)},
         {"agreement_static",
          {{"strength", relative(s.strength.mean, r.strength.mean)},
           {"fracture_energy", relative(s.fracture_energy.mean, r.fracture_energy.mean)}}},
         {"agreement_dynamic",
          {{"strength", relative(t.strength.mean, r.strength.mean)},
           {"fracture_energy", relative(t.fracture_energy.mean, r.fracture_energy.mean)}}}});
  }
  return {{"parameters", parameters},
          {"parameters_static", static_ones},
          {"iterations", d.iterations},
          {"rates", rates}};
}

nlohmann::json to_json(const MaterialReport& m, bool with_strength) {
  nlohmann::json j = {
      {"method", m.method}, {"elastic", to_json(m.elastic)}, {"wave_speed", m.wave_speed}};
  if (with_strength) j["strength"] = to_json(m.strength);
  return j;
}

}  // namespace

nlohmann::json to_json(const Calibration& c) {
  nlohmann::json parameters = nlohmann::json::object(), before = nlohmann::json::object();
  for (const CalibratedParameter& p : c.parameters) {
    parameters[p.key] = p.value;
    before[p.key] = p.before;
  }
  const auto& ref = c.reference_material;
  const auto& after = c.target_after;
  return {{"reference", c.reference},
          {"target", c.target},
          {"material", c.cache_key},
          {"parameters", parameters},
          {"parameters_before", before},
          {"agreement",
           {{"young_modulus", relative(after.elastic.young.mean, ref.elastic.young.mean)},
            {"poisson_ratio", after.elastic.poisson.mean - ref.elastic.poisson.mean},
            {"wave_speed", relative(after.wave_speed, ref.wave_speed)},
            {"strength", relative(after.strength.strength.mean, ref.strength.strength.mean)},
            {"fracture_energy",
             relative(after.strength.fracture_energy.mean, ref.strength.fracture_energy.mean)}}},
          {"reference_material", to_json(ref, true)},
          {"target_before", to_json(c.target_before, false)},
          {"target_after", to_json(after, true)},
          {"dynamic", c.dynamic.measured() ? to_json(c.dynamic) : nlohmann::json(nullptr)},
          {"elastic_iterations", c.elastic_iterations},
          {"strength_iterations", c.strength_iterations},
          {"tolerance", c.tolerance},
          {"seconds", c.seconds}};
}

namespace {

/// Why a calibration document cannot be used (empty: it can): a missing or non-numeric
/// calibrated key, or a value outside its parameter's range, in the static or dynamic material.
std::string invalid_calibration_entry(const nlohmann::json& document, const Method& target,
                                      const ParameterRegistry& registry) {
  if (!document.is_object()) return "not a JSON object";
  const auto check = [&](const nlohmann::json& parameters, const std::string& where) {
    if (!parameters.is_object()) return where + " is not an object";
    for (const std::string& key : target.material_keys.calibrated()) {
      if (!parameters.contains(key)) return where + " has no " + key;
      const nlohmann::json& v = parameters.at(key);
      if (!v.is_number()) return where + "." + key + " is not a number";
      const ParameterSpec* spec = registry.find(key);
      if (spec && !spec->range.contains(v.get<double>()))
        return fmt::format("{}.{} = {} is outside {}", where, key, v.dump(),
                           spec->range.describe());
    }
    return std::string();
  };
  if (!document.contains("parameters")) return "no parameters";
  std::string why = check(document.at("parameters"), "parameters");
  if (why.empty() && document.contains("dynamic") && !document.at("dynamic").is_null()) {
    const nlohmann::json& d = document.at("dynamic");
    why = d.is_object() && d.contains("parameters")
              ? check(d.at("parameters"), "dynamic.parameters")
              : "dynamic has no parameters";
  }
  return why;
}

}  // namespace

Config apply_calibration(const Config& config, const MethodRegistry& methods, const Method& target,
                         Communicator communicator, const CalibrationLog& log, bool* from_cache) {
  if (from_cache) *from_cache = false;
  const std::string& key = target.material_keys.calibration;
  if (key.empty() || !config.registry().find(key)) return config;
  const std::string& name = config.string(key);
  if (name == "none") return config;
  if (name == target.name)
    throw ConfigError(key, fmt::format("method {} cannot be calibrated to itself", name));
  const Method& reference = methods.find(name, key);
  const std::string cache_key = calibration_cache_key(config, reference, target);
  const auto measure = [&] {
    return to_json(calibrate(config, reference, target, communicator, log));
  };
  nlohmann::json document = cached_document("calibration.json", cache_key, measure, from_cache);
  // A cached entry is used only when it holds every calibrated key of both materials, each a
  // number in its parameter's range; else it is measured again (one line says why) and
  // replaced, never used.
  const std::string invalid = invalid_calibration_entry(document, target, config.registry());
  if (!invalid.empty()) {
    if (log) log(fmt::format("the cached calibration is not valid ({}): measuring again", invalid));
    document = measure();
    store_cached_document("calibration.json", cache_key, document);
    if (from_cache) *from_cache = false;
  }
  // The static material is "parameters"; the dynamic one "dynamic"/"parameters".
  const bool dynamic =
      CalibrationParameters::from_config(config).material == CalibratedMaterial::dynamic;
  if (dynamic && (!document.contains("dynamic") || document.at("dynamic").is_null()))
    throw ConfigError(
        "calibration.material",
        "dynamic: this calibration has no dynamic material (calibration.dynamic_rates "
        "gave no rates)");
  const nlohmann::json& parameters =
      dynamic ? document.at("dynamic").at("parameters") : document.at("parameters");
  Config out = config;
  for (const auto& [k, v] : parameters.items()) set_real(out, k, v.get<double>());
  return out;
}

}  // namespace ringfrag::compare
