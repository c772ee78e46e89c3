// SPDX-License-Identifier: GPL-3.0-or-later
// A simulation method as the layers above the solvers see it (docs/architecture.md): a name, its
// parameters, what a campaign does once before its runs, and the run itself, which returns a typed
// RunResult. Each solver describes itself in one Method (dem/dem_method.cpp, fem/fem_method.cpp);
// the program registers each with one line (app/methods.cpp). A variant of a method (the DEM with
// another contact law, say) is one more Method built from the base one, in one new file, plus one
// line. The campaign and the CLI know methods only through this interface, never by name.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/material_probe.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/common/run_result.hpp"

namespace ringfrag {

/// The keys through which a calibration (compare/calibration.hpp) reads and sets a method's
/// material. An empty key: the method has no such parameter (it cannot be calibrated in it).
struct MaterialKeys {
  std::string young_modulus;    ///< the bulk or beam modulus (multiplied to match E)
  std::string poisson_ratio;    ///< shifted to match ν
  std::string strength;         ///< e.g. the cohesive peak traction (multiplied to match σ_f)
  std::string fracture_energy;  ///< e.g. the cohesive G_c (multiplied to match G_f)
  std::string wave_speed;       ///< the measured wave speed (0 = measure it)
  std::string calibration;      ///< names the method whose material this one takes ("none")
  /// The four keys a calibration sets, in this order (empty ones included).
  std::vector<std::string> calibrated() const {
    return {young_modulus, poisson_ratio, strength, fracture_energy};
  }
};

struct Method {
  std::string name;         ///< the value of sweep.method and the CLI sub-command, e.g. "dem"
  std::string description;  ///< one line for --help
  /// Declares the method's own parameters (the shared mesh, load and run keys are declared once
  /// by common/). Empty for a variant that adds none to its base method's.
  std::function<void(ParameterRegistry&)> declare_parameters;
  /// Once per campaign, before any run: returns the campaign configuration with whatever every
  /// run would otherwise redo (e.g. the measured wave speed) filled in. Empty: nothing to do.
  std::function<Config(const Config&)> prepare_campaign;
  /// One run from a resolved configuration. Collective over control.communicator for an MPI
  /// method. Throws ConfigError, InstabilityError, RunInterrupted. A campaign records an
  /// InstabilityError or any other std::exception as a failed run and goes on; a ConfigError or
  /// RunInterrupted stops it.
  std::function<RunResult(const Config&, const RunControl&)> run;
  /// One run is shared out over the ranks of an MPI launch (an MPI method: `run` is collective
  /// over control.communicator). A method without it runs one run on one process: its command
  /// under `mpirun -np N` (N > 1) is refused, as every rank would do the whole run and write the
  /// same checkpoint; a campaign spreads its runs over the ranks instead.
  bool spreads_over_ranks = false;
  /// Keys of the method that cannot change a result (e.g. run.threads): a campaign may be
  /// resumed with other values of these.
  std::vector<std::string> keys_without_effect;
  /// The run configuration with the method's time-step safety factor multiplied by `factor`
  /// (in (0, 1]): what a campaign with sweep.retry_halved_step retries a failed run with. Empty:
  /// the method has no such factor.
  std::function<Config(const Config&, double factor)> scale_time_step;
  /// The method's model solid for the material probe (common/material_probe.hpp), from a
  /// resolved configuration; collective over `communicator` for an MPI method. Empty: the
  /// method cannot be measured (nor calibrated).
  std::function<MaterialModel(const Config&, Communicator)> material;
  /// The keys of its material (see MaterialKeys).
  MaterialKeys material_keys;
  /// The files its MethodOutput writes into a run's directory besides the shared ones
  /// (run_files.hpp), e.g. run.xdmf and links.xdmf.
  std::vector<std::string> output_files;
};

/// A campaign preparation for a value that every run would otherwise measure: when `key` is 0
/// (its "measure it" value), `measure(config)` is called once and the campaign runs with the
/// result set; a configured value is kept.
std::function<Config(const Config&)> measure_once(const std::string& key,
                                                  std::function<double(const Config&)> measure);

/// A Method::scale_time_step for a method whose time-step safety factor is the real parameter
/// `key` (e.g. run.dt_safety): the configuration with `key` multiplied by the factor.
std::function<Config(const Config&, double)> scale_parameter(const std::string& key);

/// The methods a program offers, in registration order.
class MethodRegistry {
 public:
  /// Adds a method; throws std::logic_error if its name is taken.
  void add(Method method);
  /// The method called `name`; throws ConfigError(key, …) naming the known ones otherwise.
  const Method& find(const std::string& name, const std::string& key = "sweep.method") const;
  bool contains(const std::string& name) const;
  std::vector<std::string> names() const;
  /// Every method's output_files, each name once, in registration order.
  std::vector<std::string> output_files() const;
  const std::vector<Method>& all() const { return methods_; }

 private:
  std::vector<Method> methods_;
};

}  // namespace ringfrag
