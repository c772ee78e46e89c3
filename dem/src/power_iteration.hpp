// SPDX-License-Identifier: GPL-3.0-or-later
// The power iteration of the time-step estimates (docs/dem.md, "Time step"), shared by the
// beams' (dem_model.cpp) and the contacts' (contact_set.cpp). Internal to dem/src.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ringfrag::dem::detail {

/// Largest eigenvalue of M^{-1/2} K M^{-1/2} by power iteration (a Rayleigh quotient, so it
/// approaches λ_max from below), returned as its square root. `apply` computes f = K u.
/// Deterministic start vector.
template <class ApplyK>
double power_iteration(std::size_t n_dofs, const std::vector<double>& inv_sqrt_mass, ApplyK apply) {
  std::vector<double> v(n_dofs), u(n_dofs), f(n_dofs);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (double& x : v) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    x = static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5;
  }
  double lambda = 0;
  for (int iteration = 0; iteration < 150; ++iteration) {
    double norm2 = 0;
    for (double x : v) norm2 += x * x;
    if (!(norm2 > 0)) return 0.0;  // K v = 0: no stiffness in the start vector's span
    const double scale = 1.0 / std::sqrt(norm2);
    for (std::size_t k = 0; k < n_dofs; ++k) u[k] = v[k] * scale * inv_sqrt_mass[k];
    apply(u, f);
    double rayleigh = 0;
    for (std::size_t k = 0; k < n_dofs; ++k) {
      v[k] = f[k] * inv_sqrt_mass[k];
      rayleigh += v[k] * (u[k] / inv_sqrt_mass[k]);
    }
    lambda = rayleigh;  // v_normalised · A v_normalised
  }
  return std::sqrt(std::max(lambda, 0.0));
}

}  // namespace ringfrag::dem::detail
