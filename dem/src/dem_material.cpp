// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/dem/dem_material.hpp"

#include <Eigen/Dense>

namespace ringfrag::dem {

namespace {

ModelParameters unbreakable(const ModelParameters& material) {
  ModelParameters m = material;
  m.beam.eps_th = 1e30;
  m.beam.theta_th = 1e30;
  m.beam.threshold_spread = 0.0;
  return m;
}

class DemElasticSample : public ElasticSample {
 public:
  DemElasticSample(const RingMesh& strip, const ModelParameters& material)
      : strip_(strip),
        beams_(build_beam_set(strip, unbreakable(material).beam)),
        density_(material.density) {}

  LinearSystem stiffness() const override {
    const std::size_t n = strip_.n_cells();
    LinearSystem s;
    s.n_dofs = 3 * n;
    s.block_size = 3;
    s.replicated_entries = true;  // the DEM is not shared out over ranks; the solve is
    s.prescribed.assign(s.n_dofs, std::nan(""));
    s.entries.reserve(36 * beams_.size());
    // Each Euler–Bernoulli beam in its own frame (u along the beam, v across, θ), rotated to
    // the global frame: the Hessian of U = ½EA·L0·ε² + (2EI/L0)(Θi² + ΘiΘj + Θj²) at rest.
    for (std::size_t b = 0; b < beams_.size(); ++b) {
      const double L = beams_.rest_length[b];
      const double ka = beams_.axial_stiffness[b] / L;
      const double c = beams_.bending_stiffness[b] / (L * L);  // EI/L³ (bending_stiffness = EI/L0)
      Eigen::Matrix<double, 6, 6> k = Eigen::Matrix<double, 6, 6>::Zero();
      k(0, 0) = k(3, 3) = ka;
      k(0, 3) = k(3, 0) = -ka;
      const int v[4] = {1, 2, 4, 5};
      const double kb[4][4] = {{12, 6 * L, -12, 6 * L},
                               {6 * L, 4 * L * L, -6 * L, 2 * L * L},
                               {-12, -6 * L, 12, -6 * L},
                               {6 * L, 2 * L * L, -6 * L, 4 * L * L}};
      for (int r = 0; r < 4; ++r)
        for (int q = 0; q < 4; ++q) k(v[r], v[q]) = c * kb[r][q];
      const double ex = beams_.dir0_x[b], ey = beams_.dir0_y[b];
      Eigen::Matrix<double, 6, 6> t = Eigen::Matrix<double, 6, 6>::Zero();
      for (int e = 0; e < 2; ++e) {
        t(3 * e, 3 * e) = ex;
        t(3 * e, 3 * e + 1) = ey;
        t(3 * e + 1, 3 * e) = -ey;
        t(3 * e + 1, 3 * e + 1) = ex;
        t(3 * e + 2, 3 * e + 2) = 1;
      }
      const Eigen::Matrix<double, 6, 6> kg = t.transpose() * k * t;
      const std::size_t body[2] = {static_cast<std::size_t>(beams_.body_i[b]),
                                   static_cast<std::size_t>(beams_.body_j[b])};
      const auto dof = [&](int local) {
        return 3 * body[local / 3] + static_cast<std::size_t>(local % 3);
      };
      for (int r = 0; r < 6; ++r)
        for (int q = 0; q < 6; ++q) s.entries.push_back({dof(r), dof(q), kg(r, q)});
    }
    s.rigid_body_modes.assign(3, std::vector<double>(s.n_dofs, 0.0));
    for (std::size_t c = 0; c < n; ++c) {
      s.rigid_body_modes[0][3 * c] = 1.0;
      s.rigid_body_modes[1][3 * c + 1] = 1.0;
      s.rigid_body_modes[2][3 * c] = -strip_.centroid[c].y;
      s.rigid_body_modes[2][3 * c + 1] = strip_.centroid[c].x;
      s.rigid_body_modes[2][3 * c + 2] = 1.0;
    }
    return s;
  }

  void cell_dofs(std::size_t cell, int component, std::vector<std::size_t>& dofs,
                 std::vector<double>& weights) const override {
    dofs.assign(1, 3 * cell + static_cast<std::size_t>(component));
    weights.assign(1, 1.0);
  }

  double total_mass() const override {
    double a = 0;
    for (const double x : strip_.area) a += x;
    return density_ * a;
  }

 private:
  const RingMesh& strip_;
  BeamSet beams_;
  double density_;
};

/// The strip pulled apart by DemModel. The ends' force is the beams' pull on the driven cells
/// (the x component; the ends touch nothing else until the strip has failed), averaged over
/// the two ends and over the steps since the last call.
class DemPullSample : public PullSample {
 public:
  DemPullSample(const RingMesh& strip, const ModelParameters& material, const StripBoundary& ends,
                double rate)
      : model_(strip, material) {
    const double length = ends.length;
    const std::vector<std::uint8_t>& left = ends.left;
    const std::vector<std::uint8_t>& right = ends.right;
    const std::size_t n = strip.n_cells();
    std::vector<double> vx(n), zero(n, 0.0);
    std::vector<int> driven;
    std::vector<double> speeds;
    for (std::size_t c = 0; c < n; ++c) {
      vx[c] = rate * (strip.centroid[c].x - 0.5 * length);
      if (left[c] || right[c]) {
        driven.push_back(static_cast<int>(c));
        speeds.push_back(vx[c]);  // moving with the field they start in: no jump at t = 0
      }
    }
    model_.set_velocity(vx, zero, zero);
    model_.prescribe_x_velocity(driven, speeds);
    // The beams that touch an end, with the sign that makes their pull on it tensile: the
    // strip pulls the right end towards −x and the left end towards +x; ½ averages the ends.
    const BeamSet& beams = model_.beams();
    for (std::size_t b = 0; b < beams.size(); ++b) {
      const auto i = static_cast<std::size_t>(beams.body_i[b]);
      const auto j = static_cast<std::size_t>(beams.body_j[b]);
      // force_x_j acts on j, −force_x_j on i.
      const double on_j = right[j] ? -1.0 : left[j] ? 1.0 : 0.0;
      const double on_i = right[i] ? 1.0 : left[i] ? -1.0 : 0.0;
      if (on_i + on_j != 0.0) end_beams_.push_back({b, 0.5 * (on_i + on_j)});
    }
  }

  void step() override {
    model_.step();
    const BeamSet& beams = model_.beams();
    double f = 0;
    for (const auto& [b, sign] : end_beams_)
      if (beams.intact[b]) f += sign * beams.force_x_j[b];
    force_sum_ += f;
    ++force_steps_;
  }
  double time() const override { return model_.time(); }
  double mean_end_force() override {
    const double f = force_steps_ > 0 ? force_sum_ / static_cast<double>(force_steps_) : 0.0;
    force_sum_ = 0, force_steps_ = 0;
    return f;
  }
  double dissipated_energy() override { return model_.dissipated_energy(); }
  std::vector<std::uint8_t> link_intact() override { return model_.link_intact(); }
  std::vector<double> cell_mass() override { return model_.mass(); }

 private:
  DemModel model_;
  std::vector<std::pair<std::size_t, double>> end_beams_;
  double force_sum_ = 0;
  std::size_t force_steps_ = 0;
};

}  // namespace

MaterialModel dem_material_model(const ModelParameters& explosion_material) {
  // The probes measure the elastic-brittle material the FEM is calibrated to (moduli, strength,
  // fracture energy = what the broken beams held): the beams' viscous damping (beam.damping)
  // is left out, as for the wave speed. With it, the damped snap-back of the pulled strip would
  // count as fracture energy (+22 % on the square lattice of test_material_probe).
  ModelParameters material = explosion_material;
  material.beam.damping = 0.0;
  MaterialModel m;
  m.elastic = [material](const RingMesh& strip) -> std::unique_ptr<ElasticSample> {
    return std::make_unique<DemElasticSample>(strip, material);
  };
  m.pull = [material](const RingMesh& strip, const StripBoundary& ends,
                      double rate) -> std::unique_ptr<PullSample> {
    return std::make_unique<DemPullSample>(strip, material, ends, rate);
  };
  // The dynamic material is the run's: the damped snap-back and ringing are part of what a
  // breaking ring dissipates.
  m.dynamic_pull = [explosion_material](const RingMesh& strip, const StripBoundary& ends,
                                        double rate) -> std::unique_ptr<PullSample> {
    return std::make_unique<DemPullSample>(strip, explosion_material, ends, rate);
  };
  return m;
}

}  // namespace ringfrag::dem
