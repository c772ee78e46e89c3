// SPDX-License-Identifier: GPL-3.0-or-later
// Fits of fragment data: power law with cutoff, Weibull, power laws by least squares, the
// collapse exponent. The numerical work (quadrature, Brent's minimiser, TOMS 748 root finding)
// is Boost.Math's; what is here is the statistics around it. The rules each function applies
// are documented in fits.hpp; the comments below say why the computation is arranged the way
// it is.
#include "ringfrag/common/statistics/fits.hpp"

#include <algorithm>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "argument_checks.hpp"
#include "portable_random.hpp"
#include "ringfrag/common/statistics/ensemble_statistics.hpp"  // mean_and_error

namespace ringfrag {

using namespace statistics_detail;

namespace {

// --- Power law with cutoff: the integrals -----------------------------------------------------
//
// Everything is written in the dimensionless t = m/m_min ≥ 1, u = ln t ≥ 0 and c = m_min/m0.
// The moments of the model are integrals ∫_0^∞ g(u) exp(a u − c e^u) du with a = 1 − τ
// (normalisation), 2 − τ (first moment of t) or 3 − τ (second). The exponent
// φ(u) = a u − c e^u is concave, so the integrand has one peak, at u* = ln(a/c) when that is
// positive and at 0 otherwise; it is scaled by e^{−φ(u*)} (no overflow whatever τ and c) and
// integrated up to where φ has dropped by kDrop.

constexpr double kDrop = 46.0;                  // e^−46 ≈ 1e−20 relative to the peak
constexpr double kQuadratureTolerance = 1e-13;  // relative, Gauss–Kronrod error estimate
constexpr unsigned kQuadratureMaxDepth = 15;
constexpr double kTauLow = 1e-3, kTauHigh = 4.0 - 1e-3;
constexpr double kM0UpperFactor = 1e6;                      // m0 ≤ kM0UpperFactor · largest mass
constexpr double kPureLikelihoodRatio = 3.841458820694124;  // χ²₁ 95 % point
constexpr int kBrentBits = 26;  // half the digits of a double: Brent's method cannot do better

/// ∫_0^∞ g(u) exp(a u − c e^u) du = value · exp(log_scale).
struct ScaledIntegral {
  double log_scale = 0.0;
  double value = 0.0;
};

template <class G>
ScaledIntegral integrate_moment(double a, double c, G g) {
  auto phi = [a, c](double u) { return a * u - c * std::exp(u); };
  const double u_peak = a > 0.0 ? std::max(0.0, std::log(a / c)) : 0.0;
  const double phi_max = phi(u_peak);
  const double target = phi_max - kDrop;
  // Past the peak φ falls monotonically (concavity): bracket the end by doubling, then bisect
  // to a hundredth (the end need not be sharp, only safely beyond the mass of the integrand).
  double lo = u_peak, step = 1.0, hi = u_peak + step;
  for (int i = 0; i < 64 && phi(hi) > target; ++i) {
    lo = hi;
    step *= 2.0;
    hi = u_peak + step;
  }
  while (hi - lo > 0.01) {
    const double mid = 0.5 * (lo + hi);
    (phi(mid) > target ? lo : hi) = mid;
  }
  auto integrand = [&](double u) { return g(u) * std::exp(phi(u) - phi_max); };
  const double value = boost::math::quadrature::gauss_kronrod<double, 31>::integrate(
      integrand, 0.0, hi, kQuadratureMaxDepth, kQuadratureTolerance);
  return {phi_max, value};
}

double log_normalisation(double tau, double c) {
  const ScaledIntegral z = integrate_moment(1.0 - tau, c, [](double) { return 1.0; });
  return z.log_scale + std::log(z.value);
}

/// E[t] under the model (τ, c).
double mean_t(double tau, double c) {
  const ScaledIntegral z0 = integrate_moment(1.0 - tau, c, [](double) { return 1.0; });
  const ScaledIntegral z1 = integrate_moment(2.0 - tau, c, [](double) { return 1.0; });
  return std::exp(z1.log_scale - z0.log_scale) * z1.value / z0.value;
}

/// The data enter only through n, mean(ln t) and mean(t).
struct CutoffData {
  double m_min = 0.0;
  std::size_t n = 0;
  double mean_u = 0.0;  // mean ln(m/m_min)
  double mean_t = 0.0;  // mean m/m_min
  double max_mass = 0.0;
  double min_mass = 0.0;
};

CutoffData reduce_cutoff_data(const std::vector<double>& masses, double m_min,
                              const char* function) {
  require_positive_finite(function, "m_min", m_min);
  require_positive_finite(function, "masses", masses);
  CutoffData d;
  d.m_min = m_min;
  d.min_mass = kInf;
  double sum_u = 0.0, sum_t = 0.0;
  for (const double m : masses) {
    if (m < m_min) continue;
    ++d.n;
    sum_u += std::log(m / m_min);
    sum_t += m / m_min;
    d.max_mass = std::max(d.max_mass, m);
    d.min_mass = std::min(d.min_mass, m);
  }
  if (d.n > 0) {
    d.mean_u = sum_u / to_double(d.n);
    d.mean_t = sum_t / to_double(d.n);
  }
  return d;
}

/// ℓ/n in the dimensionless parameters (τ, c = m_min/m0).
double mean_log_likelihood(const CutoffData& d, double tau, double c) {
  return -std::log(d.m_min) - tau * d.mean_u - c * d.mean_t - log_normalisation(tau, c);
}

/// The best c for fixed τ: the root of E[t](τ, c) = mean(t), decreasing in c, searched in ln c.
struct InnerOptimum {
  double c = 0.0;
  int bound = 0;  // −1: c at its lower bound (m0 at its upper), +1: c at its upper (m0 = m_min)
};

InnerOptimum best_c(const CutoffData& d, double tau, double c_low, double c_high) {
  auto score = [&](double log_c) { return mean_t(tau, std::exp(log_c)) - d.mean_t; };
  const double s_low = std::log(c_low), s_high = std::log(c_high);
  const double f_low = score(s_low);
  if (f_low <= 0.0) return {c_low, -1};
  const double f_high = score(s_high);
  if (f_high >= 0.0) return {c_high, +1};
  boost::uintmax_t iterations = 100;
  const auto root =
      boost::math::tools::toms748_solve(score, s_low, s_high, f_low, f_high,
                                        boost::math::tools::eps_tolerance<double>(44), iterations);
  return {std::exp(0.5 * (root.first + root.second)), 0};
}

/// Cov[(u, t)] under the model, by centred integrals (no cancellation).
struct ModelCovariance {
  double var_u = 0.0, var_t = 0.0, cov_ut = 0.0;
};

ModelCovariance model_covariance(double tau, double c) {
  const double a = 1.0 - tau;
  const ScaledIntegral z0 = integrate_moment(a, c, [](double) { return 1.0; });
  const ScaledIntegral zu = integrate_moment(a, c, [](double u) { return u; });
  const double eu = zu.value / z0.value;
  const double et = mean_t(tau, c);
  const ScaledIntegral vu = integrate_moment(a, c, [eu](double u) { return (u - eu) * (u - eu); });
  // (t − E t)² = e^{2u} (1 − E t e^{−u})²: integrated with the weight of the second moment.
  const ScaledIntegral vt = integrate_moment(a + 2.0, c, [et](double u) {
    const double r = 1.0 - et * std::exp(-u);
    return r * r;
  });
  const ScaledIntegral cut = integrate_moment(
      a + 1.0, c, [eu, et](double u) { return (u - eu) * (1.0 - et * std::exp(-u)); });
  ModelCovariance cov;
  cov.var_u = vu.value / z0.value;
  cov.var_t = std::exp(vt.log_scale - z0.log_scale) * vt.value / z0.value;
  cov.cov_ut = std::exp(cut.log_scale - z0.log_scale) * cut.value / z0.value;
  return cov;
}

/// Brent maximisation of a function of τ over [kTauLow, kTauHigh].
template <class F>
std::pair<double, double> maximise_over_tau(F mean_ll) {
  boost::uintmax_t iterations = 200;
  const auto best = boost::math::tools::brent_find_minima(
      [&](double tau) { return -mean_ll(tau); }, kTauLow, kTauHigh, kBrentBits, iterations);
  return {best.first, -best.second};
}

bool near_tau_bound(double tau) {
  constexpr double margin = 1e-6;
  return tau < kTauLow + margin || tau > kTauHigh - margin;
}

// --- Collapse ---------------------------------------------------------------------------------

struct PreparedCurves {
  std::vector<double> log_thickness;
  std::vector<std::vector<double>> log_rates;
};

/// Q(ν) for the given values (the curves' own, or a bootstrap replicate).
double quality(const PreparedCurves& p, const std::vector<std::vector<double>>& values, double nu,
               std::size_t* terms_out) {
  const std::size_t n_curves = p.log_rates.size();
  double sum = 0.0;
  std::size_t terms = 0;
  for (std::size_t i = 0; i < n_curves; ++i) {
    for (std::size_t j = 0; j < n_curves; ++j) {
      if (i == j) continue;
      const std::vector<double>& lr_j = p.log_rates[j];
      // Point X = ln ε̇_i + ν ln ΔR_i of curve i sits at ln ε̇ = X − ν ln ΔR_j on curve j.
      const double shift = nu * (p.log_thickness[i] - p.log_thickness[j]);
      for (std::size_t k = 0; k < p.log_rates[i].size(); ++k) {
        const double x = p.log_rates[i][k] + shift;
        if (x < lr_j.front() || x > lr_j.back()) continue;
        std::size_t hi =
            static_cast<std::size_t>(std::upper_bound(lr_j.begin(), lr_j.end(), x) - lr_j.begin());
        if (hi >= lr_j.size()) hi = lr_j.size() - 1;  // x == last node
        const std::size_t lo = hi - 1;
        const double w = (x - lr_j[lo]) / (lr_j[hi] - lr_j[lo]);
        const double interpolated = values[j][lo] + w * (values[j][hi] - values[j][lo]);
        const double r = values[i][k] - interpolated;
        sum += r * r;
        ++terms;
      }
    }
  }
  if (terms_out) *terms_out = terms;
  return terms == 0 ? kInf : sum / to_double(terms);
}

struct NuOptimum {
  bool valid = false;
  double nu = 0.0, q = kInf;
};

NuOptimum minimise_quality(const PreparedCurves& p, const std::vector<std::vector<double>>& values,
                           const CollapseOptions& o) {
  const std::size_t g = o.grid_points;
  const double step = (o.nu_max - o.nu_min) / to_double(g - 1);
  std::size_t best = g;
  double best_q = kInf;
  for (std::size_t i = 0; i < g; ++i) {
    const double q = quality(p, values, o.nu_min + step * to_double(i), nullptr);
    if (q < best_q) {
      best_q = q;
      best = i;
    }
  }
  if (best == g) return {};
  const double lo = o.nu_min + step * to_double(best == 0 ? 0 : best - 1);
  const double hi = o.nu_min + step * to_double(std::min(best + 1, g - 1));
  boost::uintmax_t iterations = 200;
  const auto refined = boost::math::tools::brent_find_minima(
      [&](double nu) { return quality(p, values, nu, nullptr); }, lo, hi, kBrentBits, iterations);
  if (refined.second <= best_q) return {true, refined.first, refined.second};
  return {true, o.nu_min + step * to_double(best), best_q};
}

/// The first ν from `start` in direction `dir` (±1) where Q ≥ target, NaN when the range ends.
double doubling_point(const PreparedCurves& p, const std::vector<std::vector<double>>& values,
                      const CollapseOptions& o, double start, double target, int dir) {
  const double step = (o.nu_max - o.nu_min) / to_double(o.grid_points - 1);
  double inside = start;
  for (;;) {
    double next = inside + dir * step;
    next = std::clamp(next, o.nu_min, o.nu_max);
    if (quality(p, values, next, nullptr) >= target) {
      double a = inside, b = next;  // Q(a) < target ≤ Q(b)
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (a + b);
        (quality(p, values, mid, nullptr) >= target ? b : a) = mid;
      }
      return 0.5 * (a + b);
    }
    if (next == inside || next <= o.nu_min || next >= o.nu_max) return kNaN;
    inside = next;
  }
}

PreparedCurves prepare_curves(const std::vector<CollapseCurve>& curves, bool* have_errors) {
  constexpr const char* fn = "fit_collapse_exponent";
  if (curves.size() < 2) fail(std::string(fn) + ": needs at least 2 curves");
  PreparedCurves p;
  std::size_t with_errors = 0;
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const CollapseCurve& c = curves[k];
    const std::string name = "curves[" + std::to_string(k) + "]";
    require_positive_finite(fn, (name + ".thickness").c_str(), c.thickness);
    if (c.rates.size() < 2) fail(std::string(fn) + ": " + name + " has fewer than 2 points");
    require_ascending_rates(fn, (name + ".rates").c_str(), c.rates);
    require_same_size(fn, (name + ".rates").c_str(), c.rates.size(), (name + ".values").c_str(),
                      c.values.size());
    for (std::size_t i = 0; i < c.values.size(); ++i)
      if (!std::isfinite(c.values[i]))
        fail(index_message(fn, (name + ".values").c_str(), i, "is not finite", c.values[i]));
    if (!c.errors.empty()) {
      require_same_size(fn, (name + ".values").c_str(), c.values.size(), (name + ".errors").c_str(),
                        c.errors.size());
      for (std::size_t i = 0; i < c.errors.size(); ++i)
        if (!(std::isfinite(c.errors[i]) && c.errors[i] >= 0.0))
          fail(index_message(fn, (name + ".errors").c_str(), i, "is not finite and ≥ 0",
                             c.errors[i]));
      ++with_errors;
    }
    p.log_thickness.push_back(std::log(c.thickness));
    std::vector<double> lr(c.rates.size());
    std::transform(c.rates.begin(), c.rates.end(), lr.begin(),
                   [](double r) { return std::log(r); });
    p.log_rates.push_back(std::move(lr));
  }
  if (with_errors != 0 && with_errors != curves.size())
    fail(std::string(fn) + ": errors are given for some curves only (give them for all or none)");
  *have_errors = with_errors != 0;
  return p;
}

std::vector<std::vector<double>> values_of(const std::vector<CollapseCurve>& curves) {
  std::vector<std::vector<double>> values;
  values.reserve(curves.size());
  for (const CollapseCurve& c : curves) values.push_back(c.values);
  return values;
}

}  // namespace

// --- Power law with cutoff --------------------------------------------------------------------

double power_law_cutoff_log_likelihood(const std::vector<double>& masses, double m_min, double tau,
                                       double m0) {
  constexpr const char* fn = "power_law_cutoff_log_likelihood";
  const CutoffData d = reduce_cutoff_data(masses, m_min, fn);
  require_positive_finite(fn, "m0", m0);
  if (!std::isfinite(tau)) fail("power_law_cutoff_log_likelihood: tau is not finite");
  if (d.n == 0) return 0.0;
  return to_double(d.n) * mean_log_likelihood(d, tau, m_min / m0);
}

PowerLawCutoffFit fit_power_law_cutoff(const std::vector<double>& masses, double m_min) {
  const CutoffData d = reduce_cutoff_data(masses, m_min, "fit_power_law_cutoff");
  PowerLawCutoffFit fit;
  fit.m_min = m_min;
  fit.n = d.n;
  if (d.n < 3 || !(d.max_mass > d.min_mass)) {
    fit.tau = fit.tau_error = fit.m0 = fit.m0_error = fit.covariance_tau_m0 = kNaN;
    fit.log_likelihood = fit.tau_pure = fit.tau_pure_error = fit.log_likelihood_pure = kNaN;
    return fit;
  }
  const double n = to_double(d.n);
  // c = m_min/m0 ∈ [m_min / (10⁶ max), 1].
  const double c_low = m_min / (kM0UpperFactor * d.max_mass), c_high = 1.0;

  // Profile likelihood over τ; remember the inner optimum of the last evaluation.
  const auto profile = [&](double tau) {
    const InnerOptimum inner = best_c(d, tau, c_low, c_high);
    return mean_log_likelihood(d, tau, inner.c);
  };
  const auto [tau, mean_ll] = maximise_over_tau(profile);
  const InnerOptimum inner = best_c(d, tau, c_low, c_high);
  fit.valid = true;
  fit.tau = tau;
  fit.m0 = m_min / inner.c;
  fit.log_likelihood = n * mean_ll;
  fit.m0_at_upper_bound = inner.bound < 0;
  fit.m0_at_lower_bound = inner.bound > 0;
  fit.tau_at_bound = near_tau_bound(tau);

  // Observed information, natural parameters (τ, c): n Cov_model[(u, t)].
  const ModelCovariance cov = model_covariance(tau, inner.c);
  if (inner.bound == 0) {
    const double det = cov.var_u * cov.var_t - cov.cov_ut * cov.cov_ut;
    const double var_tau = cov.var_t / (n * det);
    const double var_c = cov.var_u / (n * det);
    const double cov_tau_c = -cov.cov_ut / (n * det);
    const double dm0_dc = -fit.m0 * fit.m0 / m_min;  // m0 = m_min / c
    fit.tau_error = std::sqrt(var_tau);
    fit.m0_error = std::abs(dm0_dc) * std::sqrt(var_c);
    fit.covariance_tau_m0 = dm0_dc * cov_tau_c;
  } else {
    fit.tau_error = 1.0 / std::sqrt(n * cov.var_u);
    fit.m0_error = fit.covariance_tau_m0 = kNaN;
  }

  // The pure power law: m0 held at its upper bound.
  const auto pure = maximise_over_tau([&](double t) { return mean_log_likelihood(d, t, c_low); });
  fit.tau_pure = pure.first;
  fit.log_likelihood_pure = n * pure.second;
  fit.tau_pure_error = 1.0 / std::sqrt(n * model_covariance(pure.first, c_low).var_u);
  const double ratio = 2.0 * (fit.log_likelihood - fit.log_likelihood_pure);
  fit.pure_power_law = fit.m0_at_upper_bound || ratio < kPureLikelihoodRatio;
  return fit;
}

// --- Weibull ----------------------------------------------------------------------------------

WeibullFit fit_weibull(const std::vector<double>& x) {
  require_positive_finite("fit_weibull", "x", x);
  WeibullFit fit;
  fit.n = x.size();
  auto invalid = [&fit]() {
    fit.shape = fit.shape_error = fit.scale = fit.scale_error = kNaN;
    fit.covariance_shape_scale = fit.log_likelihood = kNaN;
    return fit;
  };
  if (x.size() < 2) return invalid();
  const double n = to_double(x.size());
  std::vector<double> d(x.size());  // ln x − ln max x ≤ 0
  const double log_max = std::log(*std::max_element(x.begin(), x.end()));
  double mean_d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    d[i] = std::log(x[i]) - log_max;
    mean_d += d[i];
  }
  mean_d /= n;
  if (!(mean_d < 0.0)) return invalid();  // all equal

  // Profile equation in μ: weighted mean of d (weights x^μ) − 1/μ − mean d = 0.
  auto profile = [&](double mu) {
    double sw = 0.0, swd = 0.0;
    for (const double di : d) {
      const double w = std::exp(mu * di);
      sw += w;
      swd += w * di;
    }
    return swd / sw - 1.0 / mu - mean_d;
  };
  const double mu_low = 1e-3, mu_high = 1e3;
  const double f_low = profile(mu_low), f_high = profile(mu_high);
  if (!(f_low < 0.0 && f_high > 0.0)) return invalid();
  boost::uintmax_t iterations = 200;
  const auto root =
      boost::math::tools::toms748_solve(profile, mu_low, mu_high, f_low, f_high,
                                        boost::math::tools::eps_tolerance<double>(50), iterations);
  const double mu = 0.5 * (root.first + root.second);
  double sw = 0.0;
  for (const double di : d) sw += std::exp(mu * di);
  const double log_lambda = log_max + std::log(sw / n) / mu;
  const double lambda = std::exp(log_lambda);

  // Observed information from the analytic Hessian, with z = (x/λ)^μ and l = ln(x/λ).
  double sum_z = 0.0, sum_zl = 0.0, sum_zll = 0.0, sum_log_x = 0.0;
  for (const double xi : x) {
    const double l = std::log(xi) - log_lambda;
    const double z = std::exp(mu * l);
    sum_z += z;
    sum_zl += z * l;
    sum_zll += z * l * l;
    sum_log_x += std::log(xi);
  }
  const double h_ll = n * mu / (lambda * lambda) - (mu + mu * mu) / (lambda * lambda) * sum_z;
  const double h_lm = (sum_z - n) / lambda + mu / lambda * sum_zl;
  const double h_mm = -n / (mu * mu) - sum_zll;
  const double j_mm = -h_mm, j_ll = -h_ll, j_lm = -h_lm;
  const double det = j_mm * j_ll - j_lm * j_lm;
  fit.valid = true;
  fit.shape = mu;
  fit.scale = lambda;
  fit.shape_error = std::sqrt(j_ll / det);
  fit.scale_error = std::sqrt(j_mm / det);
  fit.covariance_shape_scale = -j_lm / det;
  fit.log_likelihood = n * std::log(mu) - n * mu * log_lambda + (mu - 1.0) * sum_log_x - sum_z;
  return fit;
}

std::vector<double> rescale_for_collapse(const std::vector<double>& x) {
  if (x.size() < 2) fail("rescale_for_collapse: needs at least 2 values");
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      fail(index_message("rescale_for_collapse", "x", i, "is not finite", x[i]));
  const MeanError m = mean_and_error(x);
  const double sd = m.standard_error * std::sqrt(to_double(x.size()));
  if (!(sd > 0.0)) fail("rescale_for_collapse: all values are equal (standard deviation 0)");
  std::vector<double> r(x.size());
  std::transform(x.begin(), x.end(), r.begin(), [&](double v) { return (v - m.mean) / sd; });
  return r;
}

// --- Power laws by least squares --------------------------------------------------------------

PowerFit fit_power(const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>* y_error) {
  constexpr const char* fn = "fit_power";
  require_same_size(fn, "x", x.size(), "y", y.size());
  if (x.size() < 2) fail("fit_power: needs at least 2 points");
  require_positive_finite(fn, "x", x);
  require_positive_finite(fn, "y", y);
  if (y_error) {
    require_same_size(fn, "y", y.size(), "y_error", y_error->size());
    require_positive_finite(fn, "y_error", *y_error);
  }
  const std::size_t n = x.size();
  std::vector<double> lx(n), ly(n), w(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    lx[i] = std::log(x[i]);
    ly[i] = std::log(y[i]);
    if (y_error) {
      const double sigma = (*y_error)[i] / y[i];
      w[i] = 1.0 / (sigma * sigma);
    }
  }
  double sw = 0.0, swx = 0.0, swy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sw += w[i];
    swx += w[i] * lx[i];
    swy += w[i] * ly[i];
  }
  const double mx = swx / sw, my = swy / sw;
  double sxx = 0.0, sxy = 0.0;  // centred sums
  for (std::size_t i = 0; i < n; ++i) {
    sxx += w[i] * (lx[i] - mx) * (lx[i] - mx);
    sxy += w[i] * (lx[i] - mx) * (ly[i] - my);
  }
  if (!(sxx > 0.0)) fail("fit_power: all x are equal");
  PowerFit fit;
  fit.n = n;
  fit.dof = n - 2;
  fit.errors_given = y_error != nullptr;
  fit.exponent = sxy / sxx;
  fit.log_prefactor = my - fit.exponent * mx;
  fit.prefactor = std::exp(fit.log_prefactor);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = ly[i] - fit.log_prefactor - fit.exponent * lx[i];
    fit.chi2 += w[i] * r * r;
  }
  double scale = 1.0;
  if (!y_error) scale = fit.dof > 0 ? fit.chi2 / to_double(fit.dof) : kNaN;
  const double var_a = scale / sxx;
  const double var_b = scale * (1.0 / sw + mx * mx / sxx);
  fit.covariance = -scale * mx / sxx;
  fit.exponent_error = std::sqrt(var_a);
  fit.log_prefactor_error = std::sqrt(var_b);
  fit.prefactor_error = fit.prefactor * fit.log_prefactor_error;
  return fit;
}

// --- Data collapse ----------------------------------------------------------------------------

double collapse_quality(const std::vector<CollapseCurve>& curves, double nu) {
  bool have_errors = false;
  const PreparedCurves p = prepare_curves(curves, &have_errors);
  const std::vector<std::vector<double>> values = values_of(curves);
  return quality(p, values, nu, nullptr);
}

CollapseFit fit_collapse_exponent(const std::vector<CollapseCurve>& curves,
                                  const CollapseOptions& options) {
  constexpr const char* fn = "fit_collapse_exponent";
  if (!(std::isfinite(options.nu_min) && std::isfinite(options.nu_max) &&
        options.nu_max > options.nu_min))
    fail(std::string(fn) + ": needs finite options.nu_min < options.nu_max");
  if (options.grid_points < 3) fail(std::string(fn) + ": options.grid_points must be ≥ 3");
  bool have_errors = false;
  const PreparedCurves p = prepare_curves(curves, &have_errors);
  const std::vector<std::vector<double>> values = values_of(curves);

  CollapseFit fit;
  const NuOptimum best = minimise_quality(p, values, options);
  if (!best.valid) {
    fit.nu = fit.nu_error = fit.quality = fit.nu_low = fit.nu_high = kNaN;
    return fit;
  }
  fit.valid = true;
  fit.nu = best.nu;
  fit.quality = quality(p, values, best.nu, &fit.overlap_terms);
  const double step = (options.nu_max - options.nu_min) / to_double(options.grid_points - 1);
  fit.at_range_edge =
      best.nu < options.nu_min + 1e-3 * step || best.nu > options.nu_max - 1e-3 * step;
  if (fit.quality > 0.0) {
    fit.nu_low = doubling_point(p, values, options, best.nu, 2.0 * fit.quality, -1);
    fit.nu_high = doubling_point(p, values, options, best.nu, 2.0 * fit.quality, +1);
  } else {
    fit.nu_low = fit.nu_high = best.nu;
  }

  if (have_errors && options.bootstrap_samples >= 2) {
    std::mt19937_64 rng(options.seed);
    std::vector<double> nus;
    std::vector<std::vector<double>> replicate = values;
    for (std::size_t b = 0; b < options.bootstrap_samples; ++b) {
      for (std::size_t k = 0; k < curves.size(); ++k)
        for (std::size_t i = 0; i < curves[k].values.size(); ++i)
          replicate[k][i] = curves[k].values[i] + curves[k].errors[i] * standard_normal(rng);
      const NuOptimum r = minimise_quality(p, replicate, options);
      if (r.valid) nus.push_back(r.nu);
    }
    if (nus.size() >= 2) {
      fit.bootstrap = true;
      fit.nu_error = mean_and_error(nus).standard_error * std::sqrt(to_double(nus.size()));
      return fit;
    }
  }
  fit.nu_error = 0.5 * (fit.nu_high - fit.nu_low);
  return fit;
}

}  // namespace ringfrag
