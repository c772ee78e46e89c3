// SPDX-License-Identifier: GPL-3.0-or-later
// Euler–Bernoulli beam law: the builder, the dispatch to the breaking rule's (cloned) kernel,
// the gather, breaking and the time-step bound; see beam_law.hpp for the model and
// beam_kernel.hpp for the kernel.
#include "ringfrag/dem/beam_law.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/dem/beam_kernel.hpp"
#include "ringfrag/dem/breaking_rule_registry.hpp"

namespace ringfrag::dem {

namespace {

#ifdef _OPENMP
// Below this many bodies a parallel gather costs more than it saves (results do not depend on it).
constexpr std::ptrdiff_t parallel_threshold_bodies = 1024;
#endif

[[noreturn]] void throw_parameter(const char* name, double value, const char* requirement) {
  std::ostringstream message;
  message.precision(17);
  message << "= " << value << " is invalid: it must be " << requirement;
  throw ConfigError(std::string("beam.") + name, message.str());
}

/// beam.damping: the one check, for the parameters and for set_beam_damping alike (the range
/// that BeamParameters::bind declares).
void check_damping_ratio(double ratio) {
  if (!(ratio >= 0.0 && ratio <= 2.0)) throw_parameter("damping", ratio, "in [0, 2]");
}

/// Draws the per-beam strain thresholds (see ThresholdDistribution).
void draw_thresholds(const BeamParameters& p, std::vector<double>& eps_th) {
  if (p.threshold_spread == 0.0) {
    std::fill(eps_th.begin(), eps_th.end(), p.eps_th);
    return;
  }
  // std::mt19937_64 and std::seed_seq are fully specified by the standard, so the stream is the
  // same with every library. The extra word keeps this stream apart from other generators that
  // may be seeded with the same user seed (e.g. the lattice).
  const auto seed_low = static_cast<std::uint32_t>(p.threshold_seed & 0xffffffffu);
  const auto seed_high = static_cast<std::uint32_t>(p.threshold_seed >> 32);
  std::seed_seq sequence{seed_low, seed_high, std::uint32_t{0x6265616du} /* "beam" */};
  std::mt19937_64 engine(sequence);
  const double s = p.threshold_spread;
  const double weibull_mean_normalisation = 1.0 / std::tgamma(1.0 + s);
  for (double& threshold : eps_th) {
    // u in (0, 1): 53 random bits, offset by half a unit so that neither end is reached.
    const double u = (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53;
    double factor = 1.0;
    switch (p.threshold_distribution) {
      case ThresholdDistribution::weibull:
        factor = std::pow(-std::log1p(-u), s) * weibull_mean_normalisation;
        break;
      case ThresholdDistribution::uniform:
        factor = 1.0 + s * (2.0 * u - 1.0);
        break;
    }
    threshold = p.eps_th * factor;
  }
}

}  // namespace

void BeamParameters::validate() const {
  if (!(young_modulus > 0.0) || !std::isfinite(young_modulus)) {
    throw_parameter("young_modulus", young_modulus, "finite and > 0");
  }
  if (!(eps_th > 0.0) || !std::isfinite(eps_th)) {
    throw_parameter("eps_th", eps_th, "finite and > 0");
  }
  if (!(theta_th > 0.0) || !std::isfinite(theta_th)) {
    throw_parameter("theta_th", theta_th, "finite and > 0 [rad]");
  }
  check_damping_ratio(damping);
  find_breaking_rule(breaking_rule);  // throws naming beam.breaking_rule when unknown
  switch (threshold_distribution) {
    case ThresholdDistribution::weibull:
      if (!(threshold_spread >= 0.0 && threshold_spread <= 5.0)) {
        throw_parameter("threshold_spread", threshold_spread,
                        "in [0, 5] for the Weibull law (it is 1/modulus)");
      }
      break;
    case ThresholdDistribution::uniform:
      if (!(threshold_spread >= 0.0 && threshold_spread < 1.0)) {
        throw_parameter("threshold_spread", threshold_spread,
                        "in [0, 1) for the uniform law (relative half-width)");
      }
      break;
    default:
      throw ConfigError("beam.threshold_distribution", "is not a known law");
  }
}

BeamSet build_beam_set(std::size_t n_bodies, std::size_t n_beams, const int* body_i,
                       const int* body_j, const double* width, const double* x0, const double* y0,
                       const double* phi0, const BeamParameters& parameters) {
  parameters.validate();
  if (n_beams > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 2) ||
      n_bodies > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::invalid_argument("build_beam_set: " + std::to_string(n_beams) + " beams / " +
                                std::to_string(n_bodies) +
                                " bodies exceed the 32-bit indices of the beam arrays");
  }
  BeamSet beams;
  beams.n_bodies = n_bodies;
  const double young = parameters.young_modulus;

  beams.body_i.assign(body_i, body_i + n_beams);
  beams.body_j.assign(body_j, body_j + n_beams);
  beams.rest_length.resize(n_beams);
  beams.inv_rest_length.resize(n_beams);
  beams.area.resize(n_beams);
  beams.second_moment.resize(n_beams);
  beams.axial_stiffness.resize(n_beams);
  beams.bending_stiffness.resize(n_beams);
  beams.half_axial_energy.resize(n_beams);
  beams.dir0_x.resize(n_beams);
  beams.dir0_y.resize(n_beams);
  beams.phi0_i.resize(n_beams);
  beams.phi0_j.resize(n_beams);
  beams.eps_th.resize(n_beams);
  beams.inv_eps_th.resize(n_beams);

  for (std::size_t b = 0; b < n_beams; ++b) {
    const int i = body_i[b];
    const int j = body_j[b];
    if (i < 0 || j < 0 || static_cast<std::size_t>(i) >= n_bodies ||
        static_cast<std::size_t>(j) >= n_bodies || i == j) {
      throw std::invalid_argument("beam " + std::to_string(b) + " joins bodies " +
                                  std::to_string(i) + " and " + std::to_string(j) +
                                  ": they must be two distinct bodies in [0, " +
                                  std::to_string(n_bodies) + ")");
    }
    const double w = width[b];
    if (!(w > 0.0) || !std::isfinite(w)) {
      throw std::invalid_argument("beam " + std::to_string(b) + " has width " + std::to_string(w) +
                                  ": it must be finite and > 0");
    }
    const double dx = x0[j] - x0[i];
    const double dy = y0[j] - y0[i];
    const double length = std::hypot(dx, dy);
    if (!(length > 0.0) || !std::isfinite(length)) {
      throw std::invalid_argument("beam " + std::to_string(b) + " joins bodies " +
                                  std::to_string(i) + " and " + std::to_string(j) +
                                  " whose reference positions coincide (rest length 0)");
    }
    const double area = w;  // out-of-plane thickness 1
    const double second_moment = w * w * w / 12.0;
    beams.rest_length[b] = length;
    beams.inv_rest_length[b] = 1.0 / length;
    beams.area[b] = area;
    beams.second_moment[b] = second_moment;
    beams.axial_stiffness[b] = young * area;
    beams.bending_stiffness[b] = young * second_moment / length;
    beams.half_axial_energy[b] = 0.5 * young * area * length;
    beams.dir0_x[b] = dx / length;
    beams.dir0_y[b] = dy / length;
    beams.phi0_i[b] = phi0[i];
    beams.phi0_j[b] = phi0[j];
  }

  draw_thresholds(parameters, beams.eps_th);
  for (std::size_t b = 0; b < n_beams; ++b) beams.inv_eps_th[b] = 1.0 / beams.eps_th[b];
  beams.theta_th = parameters.theta_th;
  beams.inv_theta_th = 1.0 / parameters.theta_th;
  beams.tension_only = parameters.tension_only;
  beams.forces = find_breaking_rule(parameters.breaking_rule).forces;

  beams.intact.assign(n_beams, std::uint8_t{1});
  beams.intact_mask.assign(n_beams, ~std::uint64_t{0});
  beams.n_intact = n_beams;
  beams.force_x_j.assign(n_beams, 0.0);
  beams.force_y_j.assign(n_beams, 0.0);
  beams.torque_i.assign(n_beams, 0.0);
  beams.torque_j.assign(n_beams, 0.0);
  beams.energy.assign(n_beams, 0.0);
  beams.breaking_measure.assign(n_beams, 0.0);
  beams.n_over_threshold = 0;
  beams.damping_time.assign(n_beams, 0.0);
  beams.dissipation_rate.assign(n_beams, 0.0);

  // CSR adjacency; filling in ascending b keeps every body's list in ascending beam index.
  beams.adjacency_offset.assign(n_bodies + 1, 0);
  for (std::size_t b = 0; b < n_beams; ++b) {
    ++beams.adjacency_offset[static_cast<std::size_t>(body_i[b]) + 1];
    ++beams.adjacency_offset[static_cast<std::size_t>(body_j[b]) + 1];
  }
  for (std::size_t k = 0; k < n_bodies; ++k) {
    beams.adjacency_offset[k + 1] += beams.adjacency_offset[k];
  }
  beams.adjacency_entry.resize(2 * n_beams);
  std::vector<std::size_t> fill(beams.adjacency_offset.begin(), beams.adjacency_offset.end() - 1);
  for (std::size_t b = 0; b < n_beams; ++b) {
    const auto entry = static_cast<std::int32_t>(2 * b);
    beams.adjacency_entry[fill[static_cast<std::size_t>(body_i[b])]++] = entry;      // end i
    beams.adjacency_entry[fill[static_cast<std::size_t>(body_j[b])]++] = entry + 1;  // end j
  }
  beams.live_blocks.reserve((n_beams + kBeamBlock - 1) / kBeamBlock);
  beams.live_adjacency_offset.assign(n_bodies + 1, 0);
  beams.live_adjacency_entry.reserve(2 * n_beams);
  beams.live_current = false;
  return beams;
}

void refresh_live_beams(BeamSet& beams) {
  // Due when stale, or when a tenth of the beams intact at the last refresh have broken since
  // (each visit of a broken beam costs as much as an intact one's).
  if (beams.live_current && 10 * beams.n_intact >= 9 * beams.n_intact_at_refresh) return;
  const std::size_t n_beams = beams.size();
  beams.live_blocks.clear();
  for (std::size_t first = 0; first < n_beams; first += kBeamBlock) {
    const std::size_t last = std::min(n_beams, first + kBeamBlock);
    for (std::size_t b = first; b < last; ++b) {
      if (beams.intact[b] != 0) {
        beams.live_blocks.push_back(static_cast<std::uint32_t>(first / kBeamBlock));
        break;
      }
    }
  }
  // The adjacency less the broken beams, in the same order: the gather adds the same terms in
  // the same order, less exact zeros.
  beams.live_adjacency_entry.clear();
  beams.live_adjacency_offset[0] = 0;
  for (std::size_t k = 0; k < beams.n_bodies; ++k) {
    for (std::size_t e = beams.adjacency_offset[k]; e < beams.adjacency_offset[k + 1]; ++e) {
      const std::int32_t entry = beams.adjacency_entry[e];
      if (beams.intact[static_cast<std::size_t>(entry >> 1)] != 0)
        beams.live_adjacency_entry.push_back(entry);
    }
    beams.live_adjacency_offset[k + 1] = beams.live_adjacency_entry.size();
  }
  beams.n_intact_at_refresh = beams.n_intact;
  beams.live_current = true;
}

BeamSet build_beam_set(const RingMesh& mesh, const BeamParameters& parameters) {
  const std::size_t n_cells = mesh.n_cells();
  const std::size_t n_links = mesh.n_links();
  std::vector<double> x0(n_cells), y0(n_cells), phi0(n_cells, 0.0);
  for (std::size_t c = 0; c < n_cells; ++c) {
    x0[c] = mesh.centroid[c].x;
    y0[c] = mesh.centroid[c].y;
  }
  std::vector<int> cell_a(n_links), cell_b(n_links);
  std::vector<double> width(n_links);
  for (std::size_t l = 0; l < n_links; ++l) {
    cell_a[l] = mesh.links[l].cell_a;
    cell_b[l] = mesh.links[l].cell_b;
    width[l] = mesh.links[l].length;
  }
  return build_beam_set(n_cells, n_links, cell_a.data(), cell_b.data(), width.data(), x0.data(),
                        y0.data(), phi0.data(), parameters);
}

void compute_beam_forces(BeamSet& beams, const double* x, const double* y, const double* phi) {
  beams.forces(beams, x, y, phi, nullptr);
}

void compute_beam_forces(BeamSet& beams, const double* x, const double* y, const double* phi,
                         const BeamVelocities& v) {
  beams.forces(beams, x, y, phi, &v);
}

void set_beam_damping(BeamSet& beams, double ratio, const double* mass) {
  check_damping_ratio(ratio);
  beams.damping_time.assign(beams.size(), 0.0);
  beams.dissipation_rate.assign(beams.size(), 0.0);
  beams.damped = ratio > 0.0;
  if (!beams.damped) return;
  for (std::size_t b = 0; b < beams.size(); ++b) {
    const auto i = static_cast<std::size_t>(beams.body_i[b]);
    const auto j = static_cast<std::size_t>(beams.body_j[b]);
    if (!(mass[i] > 0.0) || !(mass[j] > 0.0)) {
      throw std::invalid_argument("set_beam_damping: body of beam " + std::to_string(b) +
                                  " has a non-positive mass");
    }
    const double omega_axial = std::sqrt(beams.axial_stiffness[b] * beams.inv_rest_length[b] *
                                         (1.0 / mass[i] + 1.0 / mass[j]));
    beams.damping_time[b] = 2.0 * ratio / omega_axial;
  }
}

namespace {

/// The sum of values[b] over the beams in ascending order, less the blocks of broken beams the
/// kernel skips (BeamSet::live_blocks, while current): broken beams hold exactly +0, and a sum
/// that starts at +0 is the same without them, bit for bit.
double sum_over_live_beams(const BeamSet& beams, const std::vector<double>& values) {
  double sum = 0.0;
  if (!beams.live_current) {
    for (const double v : values) sum += v;
    return sum;
  }
  const std::size_t n = values.size();
  for (const std::uint32_t block : beams.live_blocks) {
    const std::size_t first = kBeamBlock * block, last = std::min(n, first + kBeamBlock);
    for (std::size_t b = first; b < last; ++b) sum += values[b];
  }
  return sum;
}

}  // namespace

double total_beam_dissipation_rate(const BeamSet& beams) {
  if (!beams.damped) return 0.0;
  return sum_over_live_beams(beams, beams.dissipation_rate);
}

double max_beam_damping_time(const BeamSet& beams) {
  double tau = 0.0;
  for (const double t : beams.damping_time) tau = std::max(tau, t);
  return tau;
}

void gather_beam_forces(const BeamSet& beams, double* force_x, double* force_y, double* torque,
                        bool accumulate) {
  const auto n_bodies = static_cast<std::ptrdiff_t>(beams.n_bodies);
  // The live adjacency holds every intact beam while it is current (broken ones add exact zeros).
  const std::size_t* offset =
      beams.live_current ? beams.live_adjacency_offset.data() : beams.adjacency_offset.data();
  const std::int32_t* entry =
      beams.live_current ? beams.live_adjacency_entry.data() : beams.adjacency_entry.data();
  const double* force_x_j = beams.force_x_j.data();
  const double* force_y_j = beams.force_y_j.data();
  const double* torque_of_end[2] = {beams.torque_i.data(), beams.torque_j.data()};
  constexpr double sign_of_end[2] = {-1.0, 1.0};
#pragma omp parallel for schedule(static) if (n_bodies >= parallel_threshold_bodies)
  for (std::ptrdiff_t k = 0; k < n_bodies; ++k) {
    double fx = accumulate ? force_x[k] : 0.0;
    double fy = accumulate ? force_y[k] : 0.0;
    double t = accumulate ? torque[k] : 0.0;
    for (std::size_t e = offset[k]; e < offset[k + 1]; ++e) {
      const std::int32_t b = entry[e] >> 1;
      const std::int32_t end = entry[e] & 1;
      const double s = sign_of_end[end];  // ±1: the product is exact, the sum order fixed
      fx += s * force_x_j[b];
      fy += s * force_y_j[b];
      t += torque_of_end[end][b];
    }
    force_x[k] = fx;
    force_y[k] = fy;
    torque[k] = t;
  }
}

namespace {

void zero_beam_results(BeamSet& beams, std::size_t b) {
  beams.force_x_j[b] = 0.0;
  beams.force_y_j[b] = 0.0;
  beams.torque_i[b] = 0.0;
  beams.torque_j[b] = 0.0;
  beams.energy[b] = 0.0;
  beams.breaking_measure[b] = 0.0;
  beams.dissipation_rate[b] = 0.0;
}

}  // namespace

void set_beam_intact(BeamSet& beams, std::size_t b, bool intact) {
  if (b >= beams.size()) {
    throw std::out_of_range("set_beam_intact: beam " + std::to_string(b) + " of " +
                            std::to_string(beams.size()));
  }
  const bool was_intact = beams.intact[b] != 0;
  if (was_intact == intact) return;
  beams.intact[b] = intact ? 1 : 0;
  beams.intact_mask[b] = intact ? ~std::uint64_t{0} : std::uint64_t{0};
  if (intact) {
    ++beams.n_intact;
    beams.live_current = false;  // the beam may sit in a block or adjacency that is skipped
  } else {
    --beams.n_intact;
    zero_beam_results(beams, b);
  }
}

void beam_state_restored(BeamSet& beams) {
  std::size_t n_intact = 0;
  for (std::size_t b = 0; b < beams.size(); ++b) {
    const bool intact = beams.intact[b] != 0;
    beams.intact_mask[b] = intact ? ~std::uint64_t{0} : std::uint64_t{0};
    if (intact)
      ++n_intact;
    else
      zero_beam_results(beams, b);
  }
  beams.n_intact = n_intact;
  beams.live_current = false;
}

std::size_t apply_breaking(BeamSet& beams, double& dissipated_energy,
                           std::vector<int>* newly_broken) {
  if (beams.n_over_threshold == 0) return 0;
  std::size_t n_broken = 0;
  const std::size_t n = beams.size();
  for (std::size_t b = 0; b < n; ++b) {
    if (beams.intact[b] == 0) continue;
    if (beams.breaking_measure[b] > 1.0) {
      dissipated_energy += beams.energy[b];
      if (newly_broken != nullptr) newly_broken->push_back(static_cast<int>(b));
      beams.intact[b] = 0;
      beams.intact_mask[b] = 0;
      zero_beam_results(beams, b);
      ++n_broken;
    }
  }
  beams.n_intact -= n_broken;
  beams.n_over_threshold = 0;
  return n_broken;
}

double total_beam_energy(const BeamSet& beams) {
  return sum_over_live_beams(beams, beams.energy);
}

double total_beam_energy(const BeamSet& beams, const double* x, const double* y,
                         const double* phi) {
  // The kernel's arithmetic (the helpers of beam_kernel.hpp) in a sequential loop; broken beams
  // add the +0 the kernel would have stored for them.
  double sum = 0.0;
  for (std::size_t b = 0; b < beams.size(); ++b) {
    const auto i = static_cast<std::size_t>(beams.body_i[b]);
    const auto j = static_cast<std::size_t>(beams.body_j[b]);
    const double dx = x[j] - x[i];
    const double dy = y[j] - y[i];
    const double length = std::sqrt(dx * dx + dy * dy);
    const double beta = detail::centroid_line_rotation(beams.dir0_x[b], beams.dir0_y[b], dx, dy);
    const double theta_i = detail::end_rotation(phi[i] - beams.phi0_i[b], beta);
    const double theta_j = detail::end_rotation(phi[j] - beams.phi0_j[b], beta);
    const double strain =
        detail::axial_strain(length, beams.rest_length[b], beams.inv_rest_length[b]);
    const double k = beams.bending_stiffness[b];
    const double u = detail::beam_energy(beams.half_axial_energy[b], strain,
                                         detail::end_moment(k, theta_i, theta_j),
                                         detail::end_moment(k, theta_j, theta_i), theta_i, theta_j);
    sum += detail::keep_if(u, beams.intact_mask[b]);
  }
  return sum;
}

double beam_omega_max(const BeamSet& beams, const double* mass, const double* inertia) {
  const std::size_t n_bodies = beams.n_bodies;
  for (std::size_t k = 0; k < n_bodies; ++k) {
    if (!(mass[k] > 0.0) || !(inertia[k] > 0.0)) {
      throw std::invalid_argument("body " + std::to_string(k) +
                                  " has a non-positive mass or moment of inertia");
    }
  }
  // Gershgorin row sums of M^{-1/2} K M^{-1/2}, three rows (x, y, φ) per body.
  std::vector<double> row_x(n_bodies, 0.0), row_y(n_bodies, 0.0), row_phi(n_bodies, 0.0);
  for (std::size_t b = 0; b < beams.size(); ++b) {
    if (beams.intact[b] == 0) continue;
    const auto i = static_cast<std::size_t>(beams.body_i[b]);
    const auto j = static_cast<std::size_t>(beams.body_j[b]);
    const double inv_l = beams.inv_rest_length[b];
    const double k = beams.bending_stiffness[b];              // EI/L0
    const double k_axial = beams.axial_stiffness[b] * inv_l;  // EA/L0
    const double k_transverse = 12.0 * k * inv_l * inv_l;     // 12EI/L0³
    const double k_coupling = 6.0 * k * inv_l;                // 6EI/L0²
    const double ex = beams.dir0_x[b];
    const double ey = beams.dir0_y[b];
    // Translational block T = k_a e eᵀ + k_t n nᵀ (K_ii = K_jj = T, K_ij = −T).
    const double t_xx = std::abs(k_axial * ex * ex + k_transverse * ey * ey);
    const double t_yy = std::abs(k_axial * ey * ey + k_transverse * ex * ex);
    const double t_xy = std::abs((k_axial - k_transverse) * ex * ey);
    // Translation–rotation coupling 6EI/L0² · n (n = (−e_y, e_x)), for every pair of ends.
    const double c_x = k_coupling * std::abs(ey);
    const double c_y = k_coupling * std::abs(ex);
    const double inv_sqrt_mm = 1.0 / std::sqrt(mass[i] * mass[j]);
    const double inv_sqrt_jj = 1.0 / std::sqrt(inertia[i] * inertia[j]);
    for (int end = 0; end < 2; ++end) {
      const std::size_t p = end == 0 ? i : j;  // this row's body
      const std::size_t q = end == 0 ? j : i;  // the other body
      const double inv_m = 1.0 / mass[p];
      const double rot_to =
          1.0 / std::sqrt(mass[p] * inertia[p]) + 1.0 / std::sqrt(mass[p] * inertia[q]);
      row_x[p] += (t_xx + t_xy) * (inv_m + inv_sqrt_mm) + c_x * rot_to;
      row_y[p] += (t_yy + t_xy) * (inv_m + inv_sqrt_mm) + c_y * rot_to;
      const double trans_to =
          1.0 / std::sqrt(inertia[p] * mass[p]) + 1.0 / std::sqrt(inertia[p] * mass[q]);
      row_phi[p] += 4.0 * k / inertia[p] + 2.0 * k * inv_sqrt_jj + (c_x + c_y) * trans_to;
    }
  }
  double lambda_max = 0.0;
  for (std::size_t k = 0; k < n_bodies; ++k) {
    lambda_max = std::max({lambda_max, row_x[k], row_y[k], row_phi[k]});
  }
  return std::sqrt(lambda_max);
}

std::vector<double> beam_body_frequency(const BeamSet& beams, const double* mass,
                                        const double* inertia) {
  // The body's block of K, in its own frame of each beam: e from it to the other body,
  // n = (−e_y, e_x); translation k_a e eᵀ + k_t n nᵀ, translation–rotation (6EI/L0²) n, rotation
  // 4EI/L0 (the Euler–Bernoulli element's diagonal blocks, the same at both ends in this frame).
  std::vector<Eigen::Matrix3d> block(beams.n_bodies, Eigen::Matrix3d::Zero());
  for (std::size_t b = 0; b < beams.size(); ++b) {
    if (beams.intact[b] == 0) continue;
    const double inv_l = beams.inv_rest_length[b];
    const double k = beams.bending_stiffness[b];  // EI/L0
    const double k_axial = beams.axial_stiffness[b] * inv_l;
    const double k_transverse = 12.0 * k * inv_l * inv_l;
    const double k_coupling = 6.0 * k * inv_l;
    for (int end = 0; end < 2; ++end) {
      const auto p = static_cast<std::size_t>(end == 0 ? beams.body_i[b] : beams.body_j[b]);
      const double sign = end == 0 ? 1.0 : -1.0;
      const Eigen::Vector2d e(sign * beams.dir0_x[b], sign * beams.dir0_y[b]);
      const Eigen::Vector2d n(-e.y(), e.x());
      Eigen::Matrix3d& a = block[p];
      a.topLeftCorner<2, 2>() += k_axial * e * e.transpose() + k_transverse * n * n.transpose();
      a.block<2, 1>(0, 2) += k_coupling * n;
      a.block<1, 2>(2, 0) += k_coupling * n.transpose();
      a(2, 2) += 4.0 * k;
    }
  }
  std::vector<double> omega(beams.n_bodies, 0.0);
  for (std::size_t p = 0; p < beams.n_bodies; ++p) {
    const Eigen::Vector3d d(1.0 / std::sqrt(mass[p]), 1.0 / std::sqrt(mass[p]),
                            1.0 / std::sqrt(inertia[p]));
    const Eigen::Matrix3d scaled = d.asDiagonal() * block[p] * d.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    solver.computeDirect(scaled, Eigen::EigenvaluesOnly);
    omega[p] = std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
  }
  return omega;
}

}  // namespace ringfrag::dem
