// SPDX-License-Identifier: GPL-3.0-or-later
// The cohesive law alone (fem/cohesive_law.hpp): envelope, work of separation, irreversibility,
// mixed mode, contact, and the one-line errors for impossible parameters.
#include <gtest/gtest.h>

#include <cmath>

#include "ringfrag/common/config.hpp"
#include "ringfrag/fem/cohesive_law.hpp"

using namespace ringfrag;
using namespace ringfrag::fem;

namespace {

/// Work ∫ t dδ along a monotonic path from 0 to `end` in the direction (dn, dt) (unit effective
/// opening per unit of the path parameter), by the midpoint rule with n steps.
double work_along(const CohesiveLaw& law, double dn, double dt, double end, int n) {
  double delta_max = 0, work = 0;
  const double h = end / n;
  for (int k = 0; k < n; ++k) {
    const double s = (k + 0.5) * h;
    double tn, tt;
    law.traction(s * dn, s * dt, delta_max, tn, tt);
    work += (tn * dn + tt * dt) * h;
  }
  return work;
}

}  // namespace

TEST(CohesiveLaw, EnvelopePeakAndSeparation) {
  const CohesiveParameters p;
  const CohesiveLaw law(p);
  EXPECT_DOUBLE_EQ(law.delta_0(), p.sigma_c / p.stiffness);
  EXPECT_DOUBLE_EQ(law.delta_c(), 2 * p.G_c / p.sigma_c);
  double dm = 0, tn, tt;
  law.traction(law.delta_0(), 0, dm, tn, tt);
  EXPECT_NEAR(tn, p.sigma_c, 1e-15);  // the peak traction is reached at δ0
  dm = 0;
  law.traction(0.5 * (law.delta_0() + law.delta_c()), 0, dm, tn, tt);
  EXPECT_NEAR(tn, 0.5 * p.sigma_c, 1e-15);  // halfway down the linear softening
  dm = 0;
  law.traction(1.01 * law.delta_c(), 0, dm, tn, tt);
  EXPECT_EQ(tn, 0.0);
  EXPECT_TRUE(law.fully_damaged(dm));
}

// The area under the envelope is G_c in mode I: numerically (midpoint rule, 10⁵ steps: error
// ~1e-9 from the kink at δ0) and in the law's own bookkeeping.
TEST(CohesiveLaw, WorkOfSeparationIsGc) {
  const CohesiveParameters p;
  const CohesiveLaw law(p);
  const double work = work_along(law, 1.0, 0.0, law.delta_c() * 1.2, 100000);
  EXPECT_NEAR(work / p.G_c, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(law.dissipated_energy(law.delta_c()), p.G_c);
  // Along the way, work = recoverable + dissipated at every δmax.
  for (double f : {0.5, 1.0, 2.0, 10.0, 40.0}) {
    const double d = f * law.delta_0();
    const double w = work_along(law, 1.0, 0.0, d, 100000);
    EXPECT_NEAR(w, law.reversible_energy(d, 0, d) + law.dissipated_energy(d), 1e-6 * p.G_c) << f;
  }
}

// Mixed mode: the effective opening sqrt(δn² + β²δt²) sets the damage; the tractions derive
// from one potential of it, so pure shear also spends exactly G_c (reached at δt = δc/β).
TEST(CohesiveLaw, MixedModeUsesTheEffectiveOpening) {
  CohesiveParameters p;
  p.beta = 0.5;
  const CohesiveLaw law(p);
  const double work = work_along(law, 0.0, 1.0, 1.2 * law.delta_c() / p.beta, 100000);
  EXPECT_NEAR(work / p.G_c, 1.0, 1e-6);
  double dm = 0, tn, tt;
  law.traction(0.6 * law.delta_c(), 0.8 * law.delta_c() / p.beta, dm, tn, tt);
  EXPECT_NEAR(dm, law.delta_c(), 1e-18);
}

TEST(CohesiveLaw, IrreversibleUnloadingAndContact) {
  const CohesiveParameters p;
  const CohesiveLaw law(p);
  const double d = 0.5 * (law.delta_0() + law.delta_c());
  double dm = 0, tn, tt;
  law.traction(d, 0, dm, tn, tt);
  const double t_peak = tn;
  // Unloading to half the opening follows the secant towards the origin; δmax is kept.
  law.traction(0.5 * d, 0, dm, tn, tt);
  EXPECT_DOUBLE_EQ(dm, d);
  EXPECT_NEAR(tn, 0.5 * t_peak, 1e-15);
  EXPECT_DOUBLE_EQ(law.dissipated_energy(dm), law.dissipated_energy(d));
  // Compression: the penalty pushes back and nothing is damaged by it.
  double fresh = 0;
  law.traction(-1e-3, 0, fresh, tn, tt);
  EXPECT_DOUBLE_EQ(tn, -p.contact_stiffness * 1e-3);
  EXPECT_EQ(fresh, 0.0);
  EXPECT_DOUBLE_EQ(law.contact_energy(-1e-3), 0.5 * p.contact_stiffness * 1e-6);
}

TEST(CohesiveLaw, ImpossibleParametersNameTheKey) {
  CohesiveParameters p;
  p.G_c = 1e-9;  // 2 G_c / σ_c below σ_c / K: no room for softening
  try {
    const CohesiveLaw law(p);
    FAIL() << "accepted an impossible G_c";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "cohesive.G_c");
  }
  p = CohesiveParameters{};
  p.sigma_c = -1;
  EXPECT_THROW(CohesiveLaw{p}, ConfigError);
}
