// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/compare/sweep_plan.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag::compare {

SweepParameters SweepParameters::defaults(const std::vector<std::string>& method_names) {
  SweepParameters p;
  p.method_choices = method_names;
  const bool has_dem =
      std::find(method_names.begin(), method_names.end(), "dem") != method_names.end();
  if (!has_dem && !method_names.empty()) p.method = method_names.front();
  return p;
}

void declare_sweep_parameters(ParameterRegistry& registry,
                              const std::vector<std::string>& method_names) {
  declare_parameters(registry, SweepParameters::defaults(method_names));
}

namespace {

void check_ascending(const std::vector<double>& v, const char* key) {
  for (std::size_t k = 1; k < v.size(); ++k)
    if (!(v[k] > v[k - 1])) throw ConfigError(key, "values must be strictly ascending");
}

}  // namespace

void check_sweep_geometry(const Config& campaign) {
  MeshParameters mesh = MeshParameters::from_config(campaign);
  for (const double thickness : read_parameters<SweepParameters>(campaign).thicknesses) {
    mesh.thickness = thickness;
    try {
      check_mesh_geometry(mesh);
    } catch (const ConfigError& e) {
      throw ConfigError("sweep.thicknesses", fmt::format("at {} (ring.R = {}): {}", thickness,
                                                         mesh.outer_radius, e.reason()));
    }
  }
}

SweepPlan SweepPlan::from_config(const Config& config) {
  return from_parameters(read_parameters<SweepParameters>(config));
}

SweepPlan SweepPlan::from_parameters(const SweepParameters& parameters) {
  SweepPlan plan;
  plan.method = parameters.method;
  plan.thicknesses = parameters.thicknesses;
  plan.rates = parameters.strain_rates;
  check_ascending(plan.thicknesses, "sweep.thicknesses");
  check_ascending(plan.rates, "sweep.strain_rates");
  plan.realizations = static_cast<std::size_t>(parameters.realizations);
  plan.base_seed = static_cast<std::uint64_t>(parameters.seed);
  for (std::size_t t = 0; t < plan.thicknesses.size(); ++t)
    for (std::size_t r = 0; r < plan.rates.size(); ++r)
      for (std::size_t z = 0; z < plan.realizations; ++z) {
        SweepPoint p;
        p.run_id = plan.points.size();
        p.thickness_index = t;
        p.rate_index = r;
        p.realization = z;
        p.thickness = plan.thicknesses[t];
        p.rate = plan.rates[r];
        p.seed = plan.base_seed + z;
        plan.points.push_back(p);
      }
  for (const double kept : parameters.keep_states) {
    // The rates are read from the same kind of text, so a rate of the grid is found exactly;
    // the relative tolerance only forgives a rate written with other digits (0.50 for 0.5).
    const auto on_grid = std::find_if(plan.rates.begin(), plan.rates.end(), [kept](double rate) {
      return std::abs(rate - kept) <= 1e-9 * rate;
    });
    if (on_grid == plan.rates.end())
      throw ConfigError("sweep.keep_states",
                        fmt::format("rate {} is not one of sweep.strain_rates [{}]", kept,
                                    fmt::join(plan.rates, ", ")));
    const auto index = static_cast<std::size_t>(on_grid - plan.rates.begin());
    if (std::find(plan.kept_rate_indices.begin(), plan.kept_rate_indices.end(), index) ==
        plan.kept_rate_indices.end())
      plan.kept_rate_indices.push_back(index);
  }
  std::sort(plan.kept_rate_indices.begin(), plan.kept_rate_indices.end());
  plan.refine = parameters.refine;
  plan.rate_resolution = parameters.rate_resolution;
  plan.refine_max_rounds = static_cast<std::size_t>(parameters.refine_max_rounds);
  plan.added.assign(plan.thicknesses.size(), {});
  return plan;
}

const std::vector<AddedRate>& SweepPlan::added_at(std::size_t t) const {
  static const std::vector<AddedRate> none;
  return t < added.size() ? added[t] : none;
}

double SweepPlan::rate(std::size_t t, std::size_t q) const {
  return q < rates.size() ? rates[q] : added_at(t).at(q - rates.size()).rate;
}

std::size_t SweepPlan::round(std::size_t t, std::size_t q) const {
  return q < rates.size() ? 0 : added_at(t).at(q - rates.size()).round;
}

std::size_t SweepPlan::run_id(std::size_t t, std::size_t q, std::size_t z) const {
  if (q < rates.size()) return (t * rates.size() + q) * realizations + z;
  return added_at(t).at(q - rates.size()).first_run_id + z;
}

std::vector<std::size_t> SweepPlan::rate_order(std::size_t t) const {
  std::vector<std::size_t> order(n_rates(t));
  for (std::size_t q = 0; q < order.size(); ++q) order[q] = q;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return rate(t, a) < rate(t, b); });
  return order;
}

void SweepPlan::add_rates(const std::vector<std::vector<double>>& new_rates) {
  ++rounds;
  added.resize(std::max(added.size(), thicknesses.size()));
  for (std::size_t t = 0; t < thicknesses.size() && t < new_rates.size(); ++t)
    for (const double r : new_rates[t]) {
      added[t].push_back({r, rounds, points.size()});
      for (std::size_t z = 0; z < realizations; ++z) {
        SweepPoint p;
        p.run_id = points.size();
        p.thickness_index = t;
        p.rate_index = n_rates(t) - 1;
        p.realization = z;
        p.thickness = thicknesses[t];
        p.rate = r;
        p.seed = base_seed + z;
        points.push_back(p);
      }
    }
}

bool SweepPlan::keeps_state(const SweepPoint& point) const {
  return point.realization == 0 && point.rate_index < rates.size() &&
         std::binary_search(kept_rate_indices.begin(), kept_rate_indices.end(), point.rate_index);
}

Config SweepPlan::run_config(const Config& campaign, const SweepPoint& p) const {
  Config c = campaign;
  c.set("ring.thickness", p.thickness);
  c.set("load.strain_rate", p.rate);
  c.set("lattice.seed", static_cast<std::int64_t>(p.seed));
  c.set("beam.threshold_seed", static_cast<std::int64_t>(p.seed));
  c.set("run.threads", std::int64_t{1});
  c.set("run.snapshots", std::int64_t{0});
  return c;
}

}  // namespace ringfrag::compare
