// SPDX-License-Identifier: GPL-3.0-or-later
// The cohesive law alone (fem/cohesive_law.hpp): envelope, work of separation, irreversibility,
// mixed mode, contact, and the one-line errors for impossible parameters; the welded law; the
// stiffness bound each law gives the time step.
#include <gtest/gtest.h>

#include <algorithm>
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
  // Compression: an interface that holds pushes back with K (as in tension, no kink at δn = 0),
  // fully separated faces with the contact penalty K_p; nothing is damaged by it.
  double fresh = 0;
  law.traction(-1e-3, 0, fresh, tn, tt);
  EXPECT_DOUBLE_EQ(tn, -p.stiffness * 1e-3);
  EXPECT_EQ(fresh, 0.0);
  EXPECT_DOUBLE_EQ(law.contact_energy(-1e-3, fresh), 0.5 * p.stiffness * 1e-6);
  double damaged = dm;  // softened, not separated: still K in compression
  law.traction(-1e-3, 0, damaged, tn, tt);
  EXPECT_DOUBLE_EQ(tn, -p.stiffness * 1e-3);
  EXPECT_EQ(damaged, dm);
  double separated = 2 * law.delta_c();
  law.traction(-1e-3, 0, separated, tn, tt);
  EXPECT_DOUBLE_EQ(tn, -p.contact_stiffness * 1e-3);
  EXPECT_DOUBLE_EQ(law.contact_energy(-1e-3, separated), 0.5 * p.contact_stiffness * 1e-6);
  EXPECT_NE(p.contact_stiffness, p.stiffness);  // the two cases are told apart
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

// The welded law (cohesive.enabled = false) is the elastic branch alone: exact tractions
// K δn and K β² δt for any opening, however large, in tension and compression; δmax never
// moves and nothing is damaged or dissipated. Exact comparisons: the law is one product each.
TEST(WeldedLaw, NeverDamages) {
  CohesiveParameters p;
  p.beta = 0.7;
  const WeldedLaw law(p);
  const CohesiveLaw cohesive(p);
  for (double f : {-100.0, -1.0, -1e-3, 0.0, 1e-3, 0.5, 1.0, 2.0, 100.0})
    for (double g : {-3.0, 0.0, 0.4, 50.0}) {
      const double dn = f * cohesive.delta_c(), dt = g * cohesive.delta_c();
      double dm = 0, tn, tt;
      law.traction(dn, dt, dm, tn, tt);
      EXPECT_EQ(dm, 0.0);
      EXPECT_DOUBLE_EQ(tn, p.stiffness * dn);
      EXPECT_DOUBLE_EQ(tt, p.stiffness * p.beta * p.beta * dt);
      EXPECT_EQ(law.damage(dm), 0.0);
      EXPECT_EQ(law.damage(1e3 * cohesive.delta_c()), 0.0);
      EXPECT_FALSE(law.fully_damaged(1e3 * cohesive.delta_c()));
      EXPECT_EQ(law.dissipated_energy(1e3 * cohesive.delta_c()), 0.0);
      EXPECT_EQ(law.contact_energy(dn, dm), 0.0);
      EXPECT_DOUBLE_EQ(law.reversible_energy(dn, dt, dm), 0.5 * (tn * dn + tt * dt));
    }
  EXPECT_FALSE(WeldedLaw::can_separate);
  EXPECT_TRUE(CohesiveLaw::can_separate);
}

// The welded law accepts what the cohesive law accepts (cohesive.enabled only switches the law),
// and its cache key is the text the wave-speed cache has always used for the interfaces.
TEST(WeldedLaw, ValidatesLikeTheCohesiveLawAndKeepsTheCacheKey) {
  CohesiveParameters p;
  EXPECT_EQ(WeldedLaw(p).cache_key(), "K=50 beta=1");
  p.G_c = 1e-9;
  EXPECT_THROW(WeldedLaw{p}, ConfigError);
}

namespace {

/// Checks that the law's stiffness bound diag(k_n, k_t) dominates the tangent stiffness
/// J = ∂(t_n, t_t)/∂(δn, δt) — in the PSD sense, diag(k_n, k_t) − sym(J) ⪰ 0, which is what the
/// time step's spring bound needs — at openings in every direction from below the peak to
/// beyond full separation, on loading (δmax = the opening) and unloading (δmax above it)
/// states. J by central differences at a frozen δmax copy, step h = 1e-7·max(|δ|, δ0): on the
/// law's linear pieces the difference is exact up to round-off ~ε|t|/h ≈ 2e-9 K, and across a
/// kink (δ0, δc, δn = 0) it is a mean of the two slopes, both bounded; hence the relative
/// tolerance 1e-6 of the bound.
template <class Law>
void expect_bound_holds_the_tangent(const Law& law, const CohesiveParameters& p) {
  const InterfaceStiffness k = law.stiffness_bound();
  const double tolerance = 1e-6 * std::max(k.normal, k.tangential);
  const CohesiveLaw envelope(p);
  const double d0 = envelope.delta_0(), dc = envelope.delta_c();
  int checked = 0;
  for (double size : {0.3 * d0, d0, 1.5 * d0, 5 * d0, 0.5 * (d0 + dc), 0.9 * dc, 1.2 * dc})
    for (int a = 0; a < 16; ++a)
      for (double preload : {0.0, 0.5 * (d0 + dc), 2.0 * dc}) {
        const double angle = a * M_PI / 8 + 0.1;
        const double dn = size * std::cos(angle), dt = size * std::sin(angle) / p.beta;
        double dm = preload, tn, tt;
        law.traction(dn, dt, dm, tn, tt);  // the state: δmax raised to the opening if larger
        const double h = 1e-7 * std::max(size, d0);
        double J[2][2];
        for (int j = 0; j < 2; ++j) {
          double plus[2], minus[2], m1 = dm, m2 = dm;
          law.traction(dn + (j == 0 ? h : 0), dt + (j == 1 ? h : 0), m1, plus[0], plus[1]);
          law.traction(dn - (j == 0 ? h : 0), dt - (j == 1 ? h : 0), m2, minus[0], minus[1]);
          for (int i = 0; i < 2; ++i) J[i][j] = (plus[i] - minus[i]) / (2 * h);
        }
        EXPECT_LE(J[0][0], k.normal + tolerance) << size << " " << angle << " " << preload;
        EXPECT_LE(J[1][1], k.tangential + tolerance) << size << " " << angle << " " << preload;
        // Smallest eigenvalue of the symmetric 2×2 matrix diag(k_n, k_t) − sym(J).
        const double a11 = k.normal - J[0][0], a22 = k.tangential - J[1][1];
        const double a12 = -0.5 * (J[0][1] + J[1][0]);
        const double lowest =
            0.5 * (a11 + a22) - std::sqrt(0.25 * (a11 - a22) * (a11 - a22) + a12 * a12);
        EXPECT_GE(lowest, -tolerance) << size << " " << angle << " " << preload;
        ++checked;
      }
  EXPECT_EQ(checked, 7 * 16 * 3);
}

}  // namespace

TEST(InterfaceLaws, StiffnessBoundHoldsTheTangentStiffness) {
  for (double beta : {0.5, 1.0, 2.0})
    for (double contact : {20.0, 50.0, 80.0}) {
      CohesiveParameters p;
      p.beta = beta;
      p.contact_stiffness = contact;
      SCOPED_TRACE(::testing::Message() << "beta " << beta << ", K_p " << contact);
      expect_bound_holds_the_tangent(CohesiveLaw(p), p);
      expect_bound_holds_the_tangent(WeldedLaw(p), p);
      // The bound is the one the step was always computed with: max(K, K_p), K β².
      const InterfaceStiffness k = CohesiveLaw(p).stiffness_bound();
      EXPECT_EQ(k.normal, std::max(p.stiffness, contact));
      EXPECT_EQ(k.tangential, p.stiffness * beta * beta);
      EXPECT_EQ(WeldedLaw(p).stiffness_bound().normal, k.normal);
      EXPECT_EQ(WeldedLaw(p).stiffness_bound().tangential, k.tangential);
    }
}
