// SPDX-License-Identifier: GPL-3.0-or-later
// The polygon–beam DEM (docs/dem.md): state of the rigid polygons and the fixed step pipeline
//   predict → beam forces → contact forces → correct → break.
// The model owns no I/O: the driver (dem_run) sets the loading, calls step(), observes and
// writes results. Every per-body sum runs in a fixed order (per-beam and per-pair results
// gathered sequentially or through a CSR), so a run is bit-identical for any thread count.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "ringfrag/common/checkpoint.hpp"
#include "ringfrag/common/config.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/run_output.hpp"
#include "ringfrag/common/section_timer.hpp"
#include "ringfrag/dem/beam_law.hpp"
#include "ringfrag/dem/contact_law.hpp"
#include "ringfrag/dem/contact_set.hpp"
#include "ringfrag/dem/gear_integrator.hpp"
#include "ringfrag/dem/verlet_integrator.hpp"

namespace ringfrag::dem {

/// Time integrator of the rigid polygons (run.integrator; docs/dem.md "Integrators").
enum class TimeIntegrator {
  gear6,  ///< 6-value Gear predictor–corrector (gear_integrator.hpp), stable to ω·dt ≈ 0.31
  verlet  ///< velocity Verlet (verlet_integrator.hpp), symplectic, stable to ω·dt = 2
};

/// The step of the wave-speed probe: 1/3 of the integrator's limit, whatever a run's
/// run.dt_safety, so that v_e is the material's (and every cached v_e, all measured at 1/3, stays
/// valid). The calibration's pulled strips run at the runs' step; its cache key holds it.
inline constexpr double probe_safety = 1.0 / 3.0;

/// Physical and numerical parameters of the model (no loading, no output). The defaults live
/// only in the member initialisers; bind() lists every configuration key (see dem_parameters.hpp).
struct ModelParameters {
  double density = 1.0;  ///< ρ [mass / l0²]
  BeamParameters beam;
  bool contact_enabled = true;
  /// Polygons held by an intact beam also repel when they overlap (the contact law acts on
  /// every touching pair, bonded or not); off: only pairs without an intact beam touch.
  bool bonded_overlap = false;
  ContactParameters contact;
  double contact_skin = 0.3;  ///< Verlet skin of the contact candidate list [l0]
  /// relative by default: the same contacts as absolute (bit-identical runs) with far fewer
  /// rebuilds of an expanding ring (docs/dem.md, "Candidates").
  ContactRebuild contact_rebuild = ContactRebuild::relative;
  /// verlet by default: the same fragment statistics as gear6 at 5–9× less wall time
  /// (docs/dem.md, "Which is the default").
  TimeIntegrator integrator = TimeIntegrator::verlet;
  /// Fraction of the integrator's stability limit at the stiffest mode: dt = dt_safety ·
  /// (0.31 for gear6, 2 for verlet)/ω_max. 0.5 by the fragment statistics (docs/dem.md, "The
  /// step"): on the reference grid they agree with the integrators' recommended 1/3 at every
  /// point, with a third fewer steps. The wave-speed probe keeps 1/3 (probe_safety).
  double dt_safety = 0.5;
  /// Selective mass scaling (docs/dem.md, "Mass scaling"): the step is to grow by this factor;
  /// the cells whose own frequency (beam_body_frequency) lies above ω_max / factor get mass and
  /// moment of inertia × (ω_cell · factor / ω_max)². 1: none.
  double mass_scaling = 1.0;

  /// material.density (declared with the mesh's material.* keys, only read here), beam.*,
  /// contact.*, run.integrator, run.dt_safety, in the order `ringfrag config --defaults` prints
  /// them.
  template <class Binder>
  void bind(Binder& b) {
    b.shared_real("material.density", density);
    beam.bind(b);
    b.boolean("contact.enabled", contact_enabled, "overlap-area contact between unbonded polygons");
    b.boolean("contact.bonded_overlap", bonded_overlap,
              "polygons held by an intact beam also repel when they overlap (docs/dem.md)");
    contact.bind(b);
    b.real("contact.skin", contact_skin, "l0", "Verlet skin of the contact candidate list",
           Range{0.0, 5.0, true, false});
    b.choice("contact.rebuild", contact_rebuild,
             "when the contact candidate list is rebuilt: once a body may have moved by half the "
             "skin relative to the common translation and expansion of all bodies (relative) or "
             "at all (absolute)",
             {{ContactRebuild::relative, "relative"}, {ContactRebuild::absolute, "absolute"}});
    b.choice("run.integrator", integrator,
             "time integrator of the polygons: gear6 (Gear predictor-corrector) or verlet "
             "(symplectic velocity Verlet)",
             {{TimeIntegrator::gear6, "gear6"}, {TimeIntegrator::verlet, "verlet"}});
    b.real("run.dt_safety", dt_safety, "1",
           "time step as a fraction of the integrator's stability limit at the stiffest mode "
           "(omega dt = 0.31 for gear6, 2 for verlet)",
           Range{0.0, 1.0, true, false});
    b.real("run.mass_scaling", mass_scaling, "1",
           "selective mass scaling: the factor the step is to grow by, from added mass on the "
           "few cells whose own frequency sets it (the added mass is reported); 1 = none",
           Range{1.0, 10.0, false, false});
  }
};

/// NaN or blow-up, with the step and the body.
using InstabilityError = ringfrag::InstabilityError;

class DemModel {
 public:
  /// The model's sections of section_times(), in the order of the timing table; the contacts'
  /// (ContactSet::Section) follow them.
  enum Section : std::size_t { integration, beam_forces, breaking };

  DemModel(const RingMesh& mesh, const ModelParameters& parameters);

  // --- loading and constraints (before or between steps) ---
  /// Velocity of every body: outward radial, |v| = v0 (uniform) or v = rate·r (homogeneous).
  void set_radial_velocity_uniform(double speed);
  void set_radial_velocity_homogeneous(double strain_rate);
  /// Sets body velocities directly (arrays of n_bodies), e.g. for tests.
  void set_velocity(const std::vector<double>& vx, const std::vector<double>& vy,
                    const std::vector<double>& omega);
  /// Drives the x coordinate of `bodies` at constant speed from now on (a piston); their y and
  /// rotation stay free.
  void prescribe_x_velocity(const std::vector<int>& bodies, double speed);
  /// The same with a speed per body (a sample pulled from both ends).
  void prescribe_x_velocity(const std::vector<int>& bodies, const std::vector<double>& speeds);

  // --- the step ---
  void step();
  /// Runs n steps.
  void advance(std::size_t n);

  /// The state that the next steps depend on — the integrator's, the beams' (intact or broken),
  /// the contacts' (ContactSet::archive: the candidate list as last built with its reference
  /// state and residual overlaps), time, step count and energy accounts — saved or restored at
  /// a step boundary (a checkpoint). A model restored into one built from the same mesh and
  /// parameters takes the same steps, bit for bit, as the one saved (the list order fixes every
  /// sum's order). Not kept: prescribed motions (tests) and the section timers.
  void archive(StateArchive archive);

  // --- observation (no state change) ---
  std::size_t n_bodies() const { return n_; }
  double time() const { return time_; }
  std::uint64_t n_steps() const { return steps_; }
  double time_step() const { return dt_; }
  double omega_max() const { return omega_max_; }
  double omega_max_beams() const { return omega_max_beams_; }
  double omega_max_contact() const { return omega_max_contact_; }
  TimeIntegrator integrator() const { return parameters_.integrator; }
  double x(std::size_t b) const { return positions()[b]; }
  double y(std::size_t b) const { return positions()[n_ + b]; }
  double phi(std::size_t b) const { return positions()[2 * n_ + b]; }
  double vx(std::size_t b) const { return velocity(b); }
  double vy(std::size_t b) const { return velocity(n_ + b); }
  double omega(std::size_t b) const { return velocity(2 * n_ + b); }
  /// The cells' physical masses (ρ·area) and moments of inertia: what fragments weigh. The
  /// dynamics (and its energies and momenta) uses these with run.mass_scaling's added mass.
  const std::vector<double>& mass() const { return physical_mass_; }
  const std::vector<double>& inertia() const { return physical_inertia_; }
  /// The mass run.mass_scaling added, over the physical mass of all cells [1]; 0 without.
  double added_mass_fraction() const { return added_mass_fraction_; }
  /// The cells that carry added mass.
  std::size_t n_mass_scaled_cells() const { return n_mass_scaled_; }
  const BeamSet& beams() const { return beams_; }
  /// The beams broken so far (links: the one name of DEM beams and FEM cohesive links).
  std::size_t n_links_broken() const { return beams_.size() - beams_.n_intact; }
  /// The contacts: their count, energy and rebuilds (read only).
  const ContactSet& contacts() const { return contacts_; }

  double kinetic_energy() const;
  /// Σ U of the intact beams at the current (corrected) state (the beam set is left as the
  /// latest force evaluation filled it).
  double elastic_energy() const;
  /// Energy removed by broken beams, beam damping and contact damping/friction so far.
  double dissipated_energy() const {
    return dissipated_breaking_ + dissipated_damping_ + dissipated_contact_;
  }
  double dissipated_by_breaking() const { return dissipated_breaking_; }
  /// Energy removed by the beams' damping (beam.damping) so far: Σ over the steps of P·dt.
  double dissipated_by_damping() const { return dissipated_damping_; }
  /// The factor the beams' damping takes off the time step (1 when undamped; docs/dem.md).
  double damping_step_factor() const { return damping_step_factor_; }
  Vec2 linear_momentum() const;
  double angular_momentum() const;  ///< about the origin, bodies' spin included
  /// Time of the latest beam break (−1 if none yet).
  double last_break_time() const { return last_break_time_; }
  /// Per beam (mesh link order): the time it broke [t], −1 while intact.
  const std::vector<double>& break_time() const { return break_time_; }
  /// The world coordinates of body b's polygon.
  void world_polygon(std::size_t b, std::vector<Vec2>& out) const;
  /// Wall time of the steps so far by Section, then the contacts' sections [s].
  ringfrag::SectionTimes section_times() const;
  /// 1 for each intact beam, indexed like the mesh links.
  std::vector<std::uint8_t> link_intact() const { return beams_.intact; }

 private:
  void compute_forces();
  void check_finite() const;
  /// Throws InstabilityError naming the first body with a non-finite position.
  void check_finite_positions() const;
  /// The velocities the forces see (see ForceVelocity).
  ForceVelocity force_velocity() const;
  // The one access to the integrator's state (dofs x[0..n), y[n..2n), φ[2n..3n)).
  const double* positions() const {
    return std::visit([](const auto& integrator) { return integrator.position(); }, integrator_);
  }
  double velocity(std::size_t dof) const {
    return std::visit([dof](const auto& integrator) { return integrator.velocity(dof); },
                      integrator_);
  }
  /// Starts the integrator from q, q' (and a when given): see the integrators' initialize.
  void initialize_integrator(const double* q, const double* v, const double* a = nullptr);
  double estimate_beam_omega_max(const std::vector<double>& x0, const std::vector<double>& y0);
  /// The largest eigenvalue c_max of M^{-1/2} C M^{-1/2}, C the beams' damping matrix [1/t].
  double estimate_beam_damping_max(const std::vector<double>& x0, const std::vector<double>& y0);

  /// Scales mass_ and inertia_ (run.mass_scaling) so that the beams' ω_max falls by the factor,
  /// and returns that ω_max; `omega_physical` is the unscaled network's.
  double scale_masses(const std::vector<double>& x0, const std::vector<double>& y0,
                      double omega_physical);

  ModelParameters parameters_;
  std::size_t n_ = 0;
  std::vector<double> mass_, inv_mass_, inertia_, inv_inertia_;  ///< those of the dynamics
  std::vector<double> physical_mass_, physical_inertia_;
  double added_mass_fraction_ = 0;
  std::size_t n_mass_scaled_ = 0;

  BeamSet beams_;
  // dofs: x[0..n), y[n..2n), φ[2n..3n); one dispatch per phase of the step, none per dof.
  std::variant<GearIntegrator6, VelocityVerlet> integrator_;
  double dt_ = 0.0;
  double omega_max_ = 0.0;
  double omega_max_beams_ = 0.0;
  double omega_max_contact_ = 0.0;
  std::vector<double> force_x_, force_y_, torque_, acceleration_;
  ContactSet contacts_;

  // Prescribed x velocity.
  std::vector<int> driven_;
  std::vector<double> driven_x0_;
  std::vector<double> driven_speed_;
  double driven_since_ = 0.0;

  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  double dissipated_breaking_ = 0.0;
  double dissipated_contact_ = 0.0;
  double dissipated_damping_ = 0.0;
  // Σ P_b of the latest force evaluation [energy/t]; the next step's trapezoid starts from it.
  double beam_dissipation_rate_ = 0.0;
  double damping_step_factor_ = 1.0;
  double last_break_time_ = -1.0;
  std::vector<double> break_time_;  // per beam [t], −1 while intact
  std::vector<int> newly_broken_;
  ringfrag::SectionTimes times_{std::vector<std::string>{"integration", "beam forces", "breaking"}};
};

}  // namespace ringfrag::dem
