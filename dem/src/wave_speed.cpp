// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/dem/wave_speed.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ringfrag/common/output_dir.hpp"

namespace ringfrag::dem {

namespace {

ModelParameters probe_material(const ModelParameters& material) {
  ModelParameters m = material;
  m.contact_enabled = false;
  m.beam.eps_th = 1e30;  // unbreakable
  m.beam.theta_th = 1e30;
  m.beam.threshold_spread = 0.0;
  return m;
}

/// The DEM on a probe strip: the piston moves the cells of the strip's left end.
class DemProbeStrip : public ProbeStrip {
 public:
  DemProbeStrip(const RingMesh& strip, const ModelParameters& material, double piston_speed)
      : model_(strip, material) {
    std::vector<int> piston;
    for (std::size_t c = 0; c < strip.n_cells(); ++c)
      if (strip.on_inner_surface[c]) piston.push_back(static_cast<int>(c));
    model_.prescribe_x_velocity(piston, piston_speed);
  }
  void step() override { model_.step(); }
  double time() const override { return model_.time(); }
  void cell_mass_and_x_velocity(std::vector<double>& mass, std::vector<double>& vx) override {
    mass = model_.mass();
    vx.resize(model_.n_bodies());
    for (std::size_t b = 0; b < model_.n_bodies(); ++b) vx[b] = model_.vx(b);
  }

 private:
  DemModel model_;
};

}  // namespace

double measure_wave_speed(const ModelParameters& material, const MeshParameters& lattice,
                          const WaveProbe& probe) {
  const ModelParameters m = probe_material(material);
  return ringfrag::measure_wave_speed(
      probe, lattice,
      [&m](const RingMesh& strip, double piston_speed) {
        return std::make_unique<DemProbeStrip>(strip, m, piston_speed);
      },
      "dem");
}

double measure_static_modulus(const ModelParameters& material, const MeshParameters& lattice,
                              std::uint64_t seed, double length, double width,
                              double* density_effective) {
  MeshParameters p = lattice;
  p.seed = seed;
  const RingMesh strip = build_strip_mesh(p, length, width);
  const BeamSet beams = build_beam_set(strip, probe_material(material).beam);
  const std::size_t n = strip.n_cells(), n_dofs = 3 * n;

  // Linear stiffness of each Euler–Bernoulli beam in its own frame (u along the beam, v across,
  // θ), rotated to the global frame: the Hessian of U at the reference state.
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(36 * beams.size() + n_dofs);
  for (std::size_t b = 0; b < beams.size(); ++b) {
    const double L = beams.rest_length[b];
    const double ka = beams.axial_stiffness[b] / L;
    const double c = beams.bending_stiffness[b] / (L * L);  // EI/L³ (bending_stiffness = EI/L0)
    Eigen::Matrix<double, 6, 6> k = Eigen::Matrix<double, 6, 6>::Zero();
    k(0, 0) = k(3, 3) = ka;
    k(0, 3) = k(3, 0) = -ka;
    const int v[4] = {1, 2, 4, 5};
    const double kb[4][4] = {{12, 6 * L, -12, 6 * L},
                             {6 * L, 4 * L * L, -6 * L, 2 * L * L},
                             {-12, -6 * L, 12, -6 * L},
                             {6 * L, 2 * L * L, -6 * L, 4 * L * L}};
    for (int r = 0; r < 4; ++r)
      for (int s = 0; s < 4; ++s) k(v[r], v[s]) = c * kb[r][s];
    const double ex = beams.dir0_x[b], ey = beams.dir0_y[b];
    Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Zero();
    for (int e = 0; e < 2; ++e) {
      t(3 * e, 3 * e) = ex;
      t(3 * e, 3 * e + 1) = ey;
      t(3 * e + 1, 3 * e) = -ey;
      t(3 * e + 1, 3 * e + 1) = ex;
      t(3 * e + 2, 3 * e + 2) = 1;
    }
    const Eigen::Matrix<double, 6, 6> kg = t.transpose() * k * t;
    const std::size_t body[2] = {static_cast<std::size_t>(beams.body_i[b]),
                                 static_cast<std::size_t>(beams.body_j[b])};
    // Global dof of (body, component): x → body, y → n + body, θ → 2n + body.
    auto dof = [&](int local) {
      return static_cast<int>(body[local / 3] + n * static_cast<std::size_t>(local % 3));
    };
    for (int r = 0; r < 6; ++r)
      for (int s = 0; s < 6; ++s) triplets.emplace_back(dof(r), dof(s), kg(r, s));
  }
  Eigen::SparseMatrix<double> K(static_cast<int>(n_dofs), static_cast<int>(n_dofs));
  K.setFromTriplets(triplets.begin(), triplets.end());

  // Prescribed dofs: x of both end layers, y of the left end cell nearest y = 0.
  const double stretch = 1e-3 * length;
  std::vector<double> prescribed(n_dofs, std::nan(""));
  std::size_t anchor = n;
  for (std::size_t c = 0; c < n; ++c) {
    if (strip.on_inner_surface[c]) {
      prescribed[c] = 0.0;
      if (anchor == n || std::abs(strip.centroid[c].y) < std::abs(strip.centroid[anchor].y))
        anchor = c;
    }
    if (strip.on_outer_surface[c]) prescribed[c] = stretch;
  }
  prescribed[n + anchor] = 0.0;
  std::vector<int> free_index(n_dofs, -1);
  int n_free = 0;
  for (std::size_t d = 0; d < n_dofs; ++d)
    if (std::isnan(prescribed[d])) free_index[d] = n_free++;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n_free);
  std::vector<Eigen::Triplet<double>> free_triplets;
  const double regularisation = 1e-12 * K.diagonal().cwiseAbs().maxCoeff();  // isolated cells
  for (int col = 0; col < K.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, col); it; ++it) {
      const int r = free_index[static_cast<std::size_t>(it.row())];
      if (r < 0) continue;
      const int cfree = free_index[static_cast<std::size_t>(col)];
      if (cfree >= 0)
        free_triplets.emplace_back(r, cfree, it.value());
      else
        rhs[r] -= it.value() * prescribed[static_cast<std::size_t>(col)];
    }
  }
  for (int d = 0; d < n_free; ++d) free_triplets.emplace_back(d, d, regularisation);
  Eigen::SparseMatrix<double> K_ff(n_free, n_free);
  K_ff.setFromTriplets(free_triplets.begin(), free_triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(K_ff);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("static modulus: factorisation failed");
  const Eigen::VectorXd u_free = solver.solve(rhs);
  Eigen::VectorXd u(static_cast<int>(n_dofs));
  for (std::size_t d = 0; d < n_dofs; ++d)
    u[static_cast<int>(d)] = free_index[d] >= 0 ? u_free[free_index[d]] : prescribed[d];
  const Eigen::VectorXd f = K * u;

  double reaction = 0, u_quarter = 0, x_quarter = 0, u_three = 0, x_three = 0;
  int n_quarter = 0, n_three = 0;
  double total_mass_area = 0;
  for (std::size_t c = 0; c < n; ++c) {
    total_mass_area += strip.area[c];
    if (strip.on_outer_surface[c]) reaction += f[static_cast<int>(c)];
    const double x = strip.centroid[c].x;
    if (std::abs(x - 0.25 * length) < 1.0) {
      u_quarter += u[static_cast<int>(c)];
      x_quarter += x;
      ++n_quarter;
    }
    if (std::abs(x - 0.75 * length) < 1.0) {
      u_three += u[static_cast<int>(c)];
      x_three += x;
      ++n_three;
    }
  }
  const double strain =
      (u_three / n_three - u_quarter / n_quarter) / (x_three / n_three - x_quarter / n_quarter);
  if (density_effective) *density_effective = material.density * total_mass_area / (length * width);
  return reaction / width / strain;
}

double cached_wave_speed(const ModelParameters& material, const MeshParameters& lattice,
                         bool* from_cache) {
  // Everything the probe depends on, printed exactly (shortest round-trip form). The leading
  // version is bumped whenever the model's numerics change, so that no stale value is reused.
  // The integrator changes the probe's front in the last digits (its dispersion at its own
  // dt), so Verlet runs get their own entry; the gear6 key is the one used before.
  std::string key =
      fmt::format("v2 rho={} E={} lattice={} disorder={} min_area={}", material.density,
                  material.beam.young_modulus,
                  lattice.lattice == LatticeType::poisson ? "poisson" : "vectorizable",
                  lattice.disorder, lattice.min_area);
  if (material.integrator == TimeIntegrator::verlet) key += " integrator=verlet";
  return cached_value(
      key, [&] { return measure_wave_speed(material, lattice); }, from_cache);
}

}  // namespace ringfrag::dem
