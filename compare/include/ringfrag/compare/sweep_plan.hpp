// SPDX-License-Identifier: GPL-3.0-or-later
// The plan of a campaign (docs/campaigns.md): its parameters (the sweep.* keys, declared once by
// SweepParameters::bind) and the grid thickness × normalised rate × realisation they make, with
// the rates the refinement adds (refinement.hpp). What the sweep runs, what the journals and the
// store are checked against, and what the analysis reads: it depends on none of them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/compare/campaign_store.hpp"

namespace ringfrag::compare {

/// The sweep.* keys of a campaign, each bound once with its default, unit, doc and range
/// (common/parameter_binding.hpp).
struct SweepParameters {
  /// The methods of this program: the choices of sweep.method (not a key; the default is "dem"
  /// where there is one, else the first).
  std::vector<std::string> method_choices;
  std::string method = "dem";
  std::vector<double> thicknesses = {0.1, 0.3};
  std::vector<double> strain_rates = {0.002, 0.005, 0.02, 0.1, 0.5, 2.0};
  std::int64_t realizations = 4;
  std::int64_t seed = 1;
  std::int64_t workers = 0;
  double store_interval = 60.0;
  bool retry_halved_step = false;
  std::vector<double> keep_states;
  bool refine = false;
  double rate_resolution = 1.15;
  std::int64_t refine_max_rounds = 8;

  /// The defaults of a program with these methods.
  static SweepParameters defaults(const std::vector<std::string>& method_names);

  template <class Binder>
  void bind(Binder& b) {
    b.string("sweep.method", method, "solver of every run of the campaign", method_choices);
    b.real_list("sweep.thicknesses", thicknesses, "1", "relative thicknesses dR/R of the grid",
                Range{0.0, 1.0, true, false});
    b.real_list("sweep.strain_rates", strain_rates, "1",
                "normalised strain rates eps_dot R / v_e of the grid", normalised_rate_range());
    b.integer("sweep.realizations", realizations, "", "random lattices per grid point",
              Range{1.0, 1e6, false, false});
    b.integer("sweep.seed", seed, "", "seed of realisation 0 (realisation k uses seed + k)",
              Range{0.0, 9.007199254740992e15, false, false});
    b.integer("sweep.workers", workers, "",
              "runs in parallel on this process without MPI (0 = all cores)",
              Range{0.0, 1024.0, false, false});
    b.real("sweep.store_interval", store_interval, "s",
           "how often store.h5 is rewritten during the sweep", Range{0.0, {}, true, false});
    b.boolean("sweep.retry_halved_step", retry_halved_step,
              "retry a failed run once at half the method's time-step safety factor");
    b.real_list("sweep.keep_states", keep_states, "1",
                "normalised rates (of sweep.strain_rates) at which realisation 0 of every "
                "thickness keeps its final state in DIR/states",
                normalised_rate_range());
    b.boolean("sweep.refine", refine,
              "after the grid, bisect in ln rate around each characteristic rate of each "
              "thickness until its bracket is narrower than sweep.rate_resolution");
    b.real("sweep.rate_resolution", rate_resolution, "1",
           "sweep.refine: the ratio upper/lower of a bracket that needs no more bisection",
           Range{1.0, {}, true, false});
    b.integer("sweep.refine_max_rounds", refine_max_rounds, "",
              "sweep.refine: at most this many rounds of bisection after the grid",
              Range{0.0, 64.0, false, false});
  }
};

/// Declares the sweep.* keys (SweepParameters) of a program with these methods.
void declare_sweep_parameters(ParameterRegistry& registry,
                              const std::vector<std::string>& method_names);

/// A rate added to one thickness by the refinement (sweep.refine, refinement.hpp).
struct AddedRate {
  double rate = 0;               ///< normalised, between two rates run before at that thickness
  std::size_t round = 0;         ///< 1 for the first round after the grid
  std::size_t first_run_id = 0;  ///< its realisation z is run first_run_id + z
};

struct SweepPlan {
  std::string method;
  std::vector<double> thicknesses, rates;  ///< both ascending; `rates` is the grid's
  std::size_t realizations = 0;
  std::uint64_t base_seed = 1;
  /// The grid's runs first: run_id = (thickness_index · n_rates + rate_index) · n_real +
  /// realization; then the refinement's, round by round (add_rates).
  std::vector<SweepPoint> points;
  /// sweep.refine, sweep.rate_resolution, sweep.refine_max_rounds.
  bool refine = false;
  double rate_resolution = 1.15;
  std::size_t refine_max_rounds = 0;
  /// Refinement rounds in the plan, and the rates they added: [thickness index], in the order
  /// added. Derived from finished runs (refinement.hpp: extend_refinement), never configured.
  std::size_t rounds = 0;
  std::vector<std::vector<AddedRate>> added;
  /// sweep.keep_states as indices into `rates`, ascending: realisation 0 at these rates keeps its
  /// final state (at every thickness).
  std::vector<std::size_t> kept_rate_indices;
  /// The campaign's identity as a hash (campaign_id; empty when unknown: a campaign recorded
  /// before campaigns had one). Journal lines and stores of another campaign are not read into
  /// this plan's campaign (read_journals, read_store's callers).
  std::string campaign_id;

  /// Throws ConfigError naming the key for grids that are not ascending and for a
  /// sweep.keep_states rate that is not one of sweep.strain_rates.
  static SweepPlan from_config(const Config& config);
  /// The grid of these parameters (the same checks).
  static SweepPlan from_parameters(const SweepParameters& parameters);
  /// The run keeps its final state in DIR/states (kept_state_path); never a refinement's run.
  bool keeps_state(const SweepPoint& point) const;
  /// Runs of the grid (the first points).
  std::size_t grid_runs() const { return thicknesses.size() * rates.size() * realizations; }
  /// Rates of thickness t, grid and added: rate index q < rates.size() is the grid's rates[q],
  /// q = rates.size() + k the k-th added one.
  std::size_t n_rates(std::size_t t) const { return rates.size() + added_at(t).size(); }
  /// added[t], or none when `added` is shorter (a plan made by hand, without refinement).
  const std::vector<AddedRate>& added_at(std::size_t t) const;
  double rate(std::size_t t, std::size_t q) const;
  /// The refinement round that added rate index q of thickness t (0: the grid).
  std::size_t round(std::size_t t, std::size_t q) const;
  /// The run of realisation z at rate index q of thickness t.
  std::size_t run_id(std::size_t t, std::size_t q, std::size_t z) const;
  /// The rate indices of thickness t in ascending order of their rates.
  std::vector<std::size_t> rate_order(std::size_t t) const;
  /// Appends round `rounds + 1`: new_rates[t] (ascending, none already a rate of t) at
  /// thickness t, every realisation of the grid (the same seeds), thickness-major.
  void add_rates(const std::vector<std::vector<double>>& new_rates);
  /// The configuration of one run: the campaign's with ring.thickness, load.strain_rate,
  /// lattice.seed = beam.threshold_seed = base seed + realization (the same lattices at every
  /// grid point: common random numbers), one thread, no snapshots.
  Config run_config(const Config& campaign, const SweepPoint& point) const;
};

/// Refuses a campaign with a ring that cannot be meshed at one of its thicknesses (too thin a
/// ring or hole, a mesh that cannot fit in memory; check_mesh_geometry) with a ConfigError
/// naming sweep.thicknesses and the thickness: what a sweep or a comparison checks before a
/// calibration or a probe is spent on it.
void check_sweep_geometry(const Config& campaign);

}  // namespace ringfrag::compare
