// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/material_probe.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/interruption.hpp"

namespace ringfrag {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Least-squares fit v = a + b x + c y over the points; returns (b, c).
std::pair<double, double> plane_slopes(const std::vector<Vec2>& at, const std::vector<double>& v) {
  Eigen::MatrixXd A(static_cast<Eigen::Index>(at.size()), 3);
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(at.size()));
  for (std::size_t i = 0; i < at.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    A(r, 0) = 1.0, A(r, 1) = at[i].x, A(r, 2) = at[i].y;
    rhs(r) = v[i];
  }
  const Eigen::Vector3d p = A.colPivHouseholderQr().solve(rhs);
  return {p(1), p(2)};
}

/// One static test: the ends held in x (the right one stretched), one left-end cell held in
/// y, and with `hold_sides` the side cells too. Returns σ, ε_xx, ε_yy and the solution's
/// iterations and solver.
struct StaticTest {
  double stress = 0, strain_xx = 0, strain_yy = 0;
  int iterations = 0;
  std::string solver;
};

StaticTest static_test(const RingMesh& strip, const StripBoundary& boundary,
                       const ElasticSample& sample, LinearSystem system, double strain,
                       bool hold_sides, Communicator communicator) {
  const std::size_t n = strip.n_cells();
  std::vector<std::size_t> dofs;
  std::vector<double> weights;
  const auto hold = [&](std::size_t cell, int component, double value) {
    sample.cell_dofs(cell, component, dofs, weights);
    for (const std::size_t d : dofs) system.prescribed[d] = value;
  };
  std::size_t anchor = n;
  for (std::size_t c = 0; c < n; ++c) {
    if (boundary.left[c]) {
      hold(c, 0, 0.0);
      if (anchor == n || std::abs(strip.centroid[c].y) < std::abs(strip.centroid[anchor].y))
        anchor = c;
    }
    if (boundary.right[c]) hold(c, 0, strain * boundary.length);
    if (hold_sides && boundary.sides[c]) hold(c, 1, 0.0);
  }
  if (anchor == n) throw std::runtime_error("material probe: the strip has no left end");
  hold(anchor, 1, 0.0);

  const LinearSolution solution = solve_linear_system(system, communicator);
  StaticTest out;
  out.iterations = solution.iterations;
  out.solver = solution.solver;
  double force = 0;
  std::vector<Vec2> at;
  std::vector<double> ux, uy;
  for (std::size_t c = 0; c < n; ++c) {
    sample.cell_dofs(c, 0, dofs, weights);
    if (boundary.right[c])
      for (const std::size_t d : dofs) force += solution.reaction[d];
    const double x = strip.centroid[c].x;
    if (x < 0.25 * boundary.length || x > 0.75 * boundary.length) continue;
    double mx = 0, my = 0;
    for (std::size_t k = 0; k < dofs.size(); ++k) mx += weights[k] * solution.displacement[dofs[k]];
    sample.cell_dofs(c, 1, dofs, weights);
    for (std::size_t k = 0; k < dofs.size(); ++k) my += weights[k] * solution.displacement[dofs[k]];
    at.push_back(strip.centroid[c]);
    ux.push_back(mx);
    uy.push_back(my);
  }
  if (at.size() < 3)
    throw std::runtime_error("material probe: too few cells in the strip's middle");
  out.stress = force / boundary.width;
  out.strain_xx = plane_slopes(at, ux).first;
  out.strain_yy = plane_slopes(at, uy).second;
  return out;
}

}  // namespace

Measured measured(const std::vector<double>& values) {
  Measured m;
  m.n = static_cast<int>(values.size());
  if (values.empty()) return m;
  for (const double v : values) m.mean += v;
  m.mean /= static_cast<double>(values.size());
  if (values.size() > 1) {
    double s = 0;
    for (const double v : values) s += (v - m.mean) * (v - m.mean);
    m.spread = std::sqrt(s / static_cast<double>(values.size() - 1));
    m.error = m.spread / std::sqrt(static_cast<double>(values.size()));
  }
  return m;
}

StripBoundary strip_boundary(const RingMesh& strip) {
  StripBoundary b;
  for (const Vec2& v : strip.vertices) {
    b.length = std::max(b.length, v.x);
    b.width = std::max(b.width, 2.0 * std::abs(v.y));
  }
  const std::size_t n = strip.n_cells();
  b.left.assign(n, 0), b.right.assign(n, 0), b.sides.assign(n, 0);
  const double tolerance = 1e-9 * std::max(1.0, b.length);
  for (std::size_t c = 0; c < n; ++c) {
    // By the vertices, not by the cut's edge tags: a Voronoi edge that lies exactly on the
    // strip's outline (a regular lattice) is not cut, and its cell would go untagged.
    for (std::size_t k = strip.vertex_offset[c]; k < strip.vertex_offset[c + 1]; ++k) {
      const Vec2 v = strip.vertices[k];
      if (v.x < tolerance) b.left[c] = 1;
      if (v.x > b.length - tolerance) b.right[c] = 1;
      if (std::abs(std::abs(v.y) - 0.5 * b.width) < tolerance) b.sides[c] = 1;
    }
  }
  return b;
}

double ElasticMeasurement::bar_wave_speed() const {
  return density.mean > 0 ? std::sqrt(young.mean / density.mean) : 0.0;
}

ElasticMeasurement measure_elastic(const MaterialProbe& probe, const MeshParameters& lattice,
                                   const MakeElasticSample& make, Communicator communicator,
                                   bool convergence) {
  if (probe.samples < 1) throw std::invalid_argument("material probe: samples must be ≥ 1");
  std::vector<double> widths;
  if (convergence) widths = probe.convergence_widths;
  widths.push_back(probe.width);
  ElasticMeasurement out;
  for (const double width : widths) {
    std::vector<double> young, poisson, strain_modulus, density;
    for (int s = 0; s < probe.samples; ++s) {
      const auto start = std::chrono::steady_clock::now();
      MeshParameters p = lattice;
      p.seed = probe.first_seed + static_cast<std::uint64_t>(s);
      const double length = probe.aspect * width;
      const RingMesh strip = build_strip_mesh(p, length, width);
      const auto sample = make(strip);
      const LinearSystem system = sample->stiffness();
      const StripBoundary boundary = strip_boundary(strip);
      const StaticTest stress =
          static_test(strip, boundary, *sample, system, probe.strain, false, communicator);
      const StaticTest strain =
          static_test(strip, boundary, *sample, system, probe.strain, true, communicator);
      ElasticSampleResult r;
      r.width = width, r.length = length, r.seed = p.seed;
      r.cells = strip.n_cells(), r.dofs = system.n_dofs;
      r.young = stress.stress / stress.strain_xx;
      r.poisson = -stress.strain_yy / stress.strain_xx;
      r.strain_modulus = strain.stress / strain.strain_xx;
      r.density = sample->total_mass() / (length * width);
      r.iterations = stress.iterations;
      r.solver = stress.solver;
      r.seconds = seconds_since(start);
      if (!std::isfinite(r.young) || !(r.young > 0))
        throw std::runtime_error(
            fmt::format("material probe: the strip of width {} (seed {}) has no stiffness (E = {})",
                        width, p.seed, r.young));
      young.push_back(r.young), poisson.push_back(r.poisson);
      strain_modulus.push_back(r.strain_modulus), density.push_back(r.density);
      out.samples.push_back(r);
    }
    ElasticWidth w;
    w.width = width;
    w.young = measured(young), w.poisson = measured(poisson);
    w.strain_modulus = measured(strain_modulus);
    out.convergence.push_back(w);
    if (width == widths.back()) {
      out.young = w.young, out.poisson = w.poisson, out.strain_modulus = w.strain_modulus;
      out.density = measured(density);
    }
  }
  return out;
}

StrengthMeasurement measure_strength(const MaterialProbe& probe, const MeshParameters& lattice,
                                     const MakePullSample& make, double wave_speed,
                                     const std::string& method) {
  if (!(wave_speed > 0))
    throw std::invalid_argument("material probe: the strength test needs the wave speed");
  if (probe.pull_samples < 1)
    throw std::invalid_argument("material probe: pull_samples must be ≥ 1");
  const double length = probe.pull_aspect * probe.pull_width;
  StrengthMeasurement out;
  out.rate = probe.pull_rate * wave_speed / length;
  // Windows of 0.05 L/v_e, or of a strain increment of 2.5e-5 when that is shorter (a fast
  // pull: the peak comes within a few L/v_e, and the window must resolve it; a quasi-static
  // pull's windows are 0.05 L/v_e).
  const double window = 0.05 * length / wave_speed * std::min(1.0, 5e-4 / probe.pull_rate);
  std::vector<double> strength, energy, peak_strain;
  for (int s = 0; s < probe.pull_samples; ++s) {
    const auto start = std::chrono::steady_clock::now();
    MeshParameters p = lattice;
    p.seed = probe.first_seed + static_cast<std::uint64_t>(s);
    const RingMesh strip = build_strip_mesh(p, length, probe.pull_width);
    const StripBoundary ends = strip_boundary(strip);
    const auto sample = make(strip, ends, out.rate);
    const double width = ends.width;

    StrengthSampleResult r;
    r.seed = p.seed, r.cells = strip.n_cells();
    double peak = 0, t_peak = 0, next = window;
    const double t_limit = 0.2 / out.rate;
    for (;;) {
      check_interruption("the material probe's pull test");
      sample->step();
      const double t = sample->time();
      if (t < next) continue;
      next += window;
      const double stress = sample->mean_end_force() / width;
      if (!std::isfinite(stress))
        throw std::runtime_error(fmt::format(
            "{}: the pulled strip (seed {}) went unstable at t = {:.4g}", method, p.seed, t));
      if (std::getenv("RINGFRAG_PROBE_TRACE"))
        fmt::print(stderr, "t {:.5g} strain {:.5g} stress {:.5g}\n", t, out.rate * t, stress);
      if (stress > peak) peak = stress, t_peak = t;
      const bool past_peak = peak > 0 && t > 1.5 * t_peak && stress < 0.05 * peak;
      if (past_peak) {
        const auto intact = sample->link_intact();
        const FragmentAnalysis f = identify_fragments(strip, sample->cell_mass(), intact);
        bool connected = false;
        std::vector<std::uint8_t> left_fragment(f.fragments.size(), 0);
        for (std::size_t c = 0; c < strip.n_cells(); ++c)
          if (ends.left[c]) left_fragment[static_cast<std::size_t>(f.fragment_of_cell[c])] = 1;
        for (std::size_t c = 0; c < strip.n_cells(); ++c)
          if (ends.right[c] && left_fragment[static_cast<std::size_t>(f.fragment_of_cell[c])])
            connected = true;
        if (!connected) {
          r.separated = true;
          for (std::size_t l = 0; l < intact.size(); ++l)
            if (!intact[l]) r.crack_length += strip.links[l].length, ++r.links_broken;
          break;
        }
      }
      if (t > t_limit || (peak > 0 && t > 20.0 * t_peak && t > 20.0 * window)) break;
    }
    if (!r.separated)
      throw std::runtime_error(fmt::format(
          "{}: the pulled strip (seed {}) did not come apart by a strain of {:.3g} (peak stress "
          "{:.3g} at strain {:.3g})",
          method, p.seed, out.rate * sample->time(), peak, out.rate * t_peak));
    r.strength = peak;
    r.peak_strain = out.rate * t_peak;
    r.dissipated = sample->dissipated_energy();
    r.fracture_energy = r.crack_length > 0 ? r.dissipated / r.crack_length : 0.0;
    r.seconds = seconds_since(start);
    strength.push_back(r.strength), energy.push_back(r.fracture_energy);
    peak_strain.push_back(r.peak_strain);
    out.samples.push_back(r);
  }
  out.strength = measured(strength);
  out.fracture_energy = measured(energy);
  out.peak_strain = measured(peak_strain);
  return out;
}

}  // namespace ringfrag
