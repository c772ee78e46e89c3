// SPDX-License-Identifier: GPL-3.0-or-later
// Velocity Verlet (kick–drift–kick) for second-order ODEs q'' = a(q, q'), structure of arrays
// over N degrees of freedom; the alternative to the Gear scheme (gear_integrator.hpp), chosen
// with run.integrator = verlet. Like the Gear scheme it only integrates: the driver computes the
// accelerations between predict() and correct(), the two phases of the step pipeline.
//
//   predict():   v ← v + (dt/2) a(t);   q ← q + dt v;          (kick, drift: q at t + dt)
//                v* ← v + (dt/2) a(t)                          (velocity the forces see)
//   correct(a):  a(t + dt) ← a;   v ← v + (dt/2) a(t + dt)    (kick: v at t + dt)
// One force evaluation per step. For a rigid polygon in 2D the rotation is the scalar φ, so x, y
// and φ are all integrated the same way and the scheme is exactly symplectic and time-reversible
// for position-dependent forces.
//
// Velocity-dependent forces (contact damping and friction) need a velocity at the force time
// t + dt, where Verlet knows only the half-step v(t + dt/2). They get v* = v(t + dt/2) +
// (dt/2)·a(t) = v(t) + dt·a(t), an explicit first-order (Euler) prediction, off by O(dt²): the
// half kick turns that into a local error O(dt³), so the scheme stays explicit (no iteration per
// step) and second order (measured 2.0 on a damped oscillator); a damped system is of course
// neither symplectic nor reversible. (The half-step velocity alone, off by O(dt), would cost an
// order.)
//
// Accuracy and stability (measured in tests/unit/test_verlet.cpp on q'' = −ω²q; h = ω·dt): the
// global error falls as dt²; the energy ½(q'² + ω²q²) at full steps oscillates with a relative
// amplitude ≈ h²/4 and does not drift; the amplitude stays bounded for h < 2 and grows without
// bound above (verlet_max_stable_omega_dt = 2).
// Recommended: dt = verlet_time_step(ω_max) = (1/3)·2/ω_max, i.e. ω_max·dt ≈ 0.67: the same
// relative margin to the stability limit as the Gear scheme's default (gear6_time_step).
#pragma once

#include <cstddef>
#include <vector>

#include "ringfrag/common/checkpoint.hpp"

namespace ringfrag::dem {

/// Largest ω·dt at which velocity Verlet keeps a harmonic oscillator bounded.
constexpr double verlet_max_stable_omega_dt = 2.0;
/// Recommended fraction of that limit for production runs (ω_max·dt ≈ 0.67).
constexpr double verlet_recommended_safety = 1.0 / 3.0;

/// Time step [t] for the stiffest angular frequency omega_max [1/t]:
/// safety · verlet_max_stable_omega_dt / omega_max.
double verlet_time_step(double omega_max, double safety = verlet_recommended_safety);

class VelocityVerlet {
 public:
  VelocityVerlet() = default;
  /// n_dofs degrees of freedom, all values zero, time step dt > 0 [t].
  VelocityVerlet(std::size_t n_dofs, double dt);

  std::size_t size() const { return n_dofs_; }
  double time_step() const { return dt_; }

  /// Sets q, q' and a (arrays of size(); a = 0 when not given). The first predict() kicks with a,
  /// so pass the accelerations of this state for a consistent start. v* = q'.
  void initialize(const double* position, const double* velocity,
                  const double* acceleration = nullptr);

  /// Kick by dt/2 and drift by dt: q at t + dt, v* for the forces. OpenMP over dofs.
  void predict();

  /// Kick by dt/2 with the accelerations a (size()) evaluated at the new positions and v*.
  void correct(const double* acceleration);

  /// Puts one dof on the path of constant velocity: q, q' = velocity, a = 0 (a driven dof).
  void set_uniform_motion(std::size_t dof, double position, double velocity);

  /// q, q', a and the force velocity v*, saved or restored (a checkpoint).
  void archive(StateArchive archive);

  const double* position() const { return position_.data(); }
  double position(std::size_t dof) const { return position_[dof]; }
  /// q' at the full step (after correct); the half-step velocity between predict and correct.
  double velocity(std::size_t dof) const { return velocity_[dof]; }
  /// The velocity the forces see: v* between predict and correct (and q' after initialize).
  const double* force_velocity() const { return force_velocity_.data(); }

 private:
  std::size_t n_dofs_ = 0;
  double dt_ = 0.0;
  std::vector<double> position_, velocity_, acceleration_, force_velocity_;
};

}  // namespace ringfrag::dem
