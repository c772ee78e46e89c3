// SPDX-License-Identifier: GPL-3.0-or-later
// The interface laws' set-up and their answers to the model (cohesive_law.hpp): parameter
// checks and derived constants, the stiffness bound for the stable step, the cache key. The
// per-point kernels stay inline in the header. Compiled, like the kernels, without FMA
// contraction, so that the derived constants have the same bits on every machine.
#include "ringfrag/fem/cohesive_law.hpp"

#include <fmt/format.h>

namespace ringfrag::fem {

void CohesiveParameters::check() const {
  if (!(sigma_c > 0)) throw ConfigError("cohesive.sigma_c", "must be positive");
  if (!(G_c > 0)) throw ConfigError("cohesive.G_c", "must be positive");
  if (!(stiffness > 0)) throw ConfigError("cohesive.stiffness", "must be positive");
  if (!(beta > 0)) throw ConfigError("cohesive.beta", "must be positive");
  if (!(contact_stiffness >= 0))
    throw ConfigError("cohesive.contact_stiffness", "must not be negative");
  if (!(2.0 * G_c / sigma_c > sigma_c / stiffness))
    throw ConfigError("cohesive.G_c",
                      fmt::format("= {} is too small: the softening needs 2 G_c / sigma_c > "
                                  "sigma_c / stiffness, i.e. G_c > {:.4g}",
                                  G_c, 0.5 * sigma_c * sigma_c / stiffness));
}

CohesiveLaw::CohesiveLaw(const CohesiveParameters& p) : p_(p) {
  p.check();
  delta_0_ = p.sigma_c / p.stiffness;
  delta_c_ = 2.0 * p.G_c / p.sigma_c;
  beta2_ = p.beta * p.beta;
  softening_ = p.sigma_c / (delta_c_ - delta_0_);
}

InterfaceStiffness CohesiveLaw::stiffness_bound() const {
  // Opening: the secant S(δmax) ≤ K; compression: K_p. Tangential: S β² ≤ K β².
  return {std::max(p_.stiffness, p_.contact_stiffness), p_.stiffness * p_.beta * p_.beta};
}

std::string CohesiveLaw::cache_key() const {
  return fmt::format("cohesive sigma_c={} G_c={} K={} beta={} K_p={}", p_.sigma_c, p_.G_c,
                     p_.stiffness, p_.beta, p_.contact_stiffness);
}

WeldedLaw::WeldedLaw(const CohesiveParameters& p) : p_(p) {
  p.check();  // ConfigError naming the cohesive.* key
  tangential_ = p.stiffness * p.beta * p.beta;
  beta2_ = p.beta * p.beta;
}

InterfaceStiffness WeldedLaw::stiffness_bound() const {
  return {std::max(p_.stiffness, p_.contact_stiffness), tangential_};
}

std::string WeldedLaw::cache_key() const {
  return fmt::format("K={} beta={}", p_.stiffness, p_.beta);
}

}  // namespace ringfrag::fem
