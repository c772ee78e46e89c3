// SPDX-License-Identifier: GPL-3.0-or-later
// What the two time integrators of the DEM (gear_integrator.cpp, verlet_integrator.cpp) share:
// the time step from a scheme's stability limit, the check of a time step, and the size below
// which their OpenMP loops run serially. Internal to dem/src.
#pragma once

#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ringfrag::dem::detail {

/// Below this many dofs the OpenMP fork costs more than an integrator's loop.
constexpr std::ptrdiff_t integrator_parallel_threshold = 8192;

/// safety · limit / omega_max [t] for a scheme stable up to ω·dt = limit; `function` names the
/// caller in the error (e.g. "gear6_time_step").
inline double scheme_time_step(const char* function, double limit, double omega_max,
                               double safety) {
  if (!(omega_max > 0.0) || !std::isfinite(omega_max))
    throw std::invalid_argument(std::string(function) + ": omega_max must be finite and > 0");
  if (!(safety > 0.0 && safety <= 1.0))
    throw std::invalid_argument(std::string(function) + ": safety must be in (0, 1]");
  return safety * limit / omega_max;
}

/// Throws when dt is not finite and > 0; `scheme` names the integrator (e.g. "Gear").
inline void check_integrator_time_step(const char* scheme, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    std::ostringstream message;
    message.precision(17);
    message << scheme << " integrator time step dt = " << dt
            << " is invalid: it must be finite and > 0";
    throw std::invalid_argument(message.str());
  }
}

}  // namespace ringfrag::dem::detail
