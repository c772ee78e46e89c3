// SPDX-License-Identifier: GPL-3.0-or-later
// Ensemble statistics and fits of fragment data. The numerical work (quadrature, Brent's
// minimiser, TOMS 748 root finding) is Boost.Math's; what is here is the statistics around it.
// The rules each function applies are documented in statistics.hpp; the comments below say why
// the computation is arranged the way it is.
#include "ringfrag/common/statistics.hpp"

#include <algorithm>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/tools/minima.hpp>
#include <boost/math/tools/roots.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace ringfrag {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 6.283185307179586476925286766559;

[[noreturn]] void fail(const std::string& message) {
  throw std::invalid_argument(message);
}

std::string index_message(const char* function, const char* argument, std::size_t i,
                          const char* what, double value) {
  std::ostringstream s;
  s << function << ": " << argument << "[" << i << "] = " << value << " " << what;
  return s.str();
}

void require_positive_finite(const char* function, const char* argument,
                             const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(std::isfinite(v[i]) && v[i] > 0.0))
      fail(index_message(function, argument, i, "is not positive and finite", v[i]));
}

void require_positive_finite(const char* function, const char* argument, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream s;
    s << function << ": " << argument << " = " << value << " is not positive and finite";
    fail(s.str());
  }
}

void require_same_size(const char* function, const char* a, std::size_t na, const char* b,
                       std::size_t nb) {
  if (na != nb) {
    std::ostringstream s;
    s << function << ": " << a << " has " << na << " entries but " << b << " has " << nb;
    fail(s.str());
  }
}

void require_ascending_rates(const char* function, const char* argument,
                             const std::vector<double>& rates) {
  require_positive_finite(function, argument, rates);
  for (std::size_t i = 1; i < rates.size(); ++i)
    if (!(rates[i] > rates[i - 1]))
      fail(index_message(function, argument, i,
                         "is not above the previous rate (rates must be "
                         "strictly ascending)",
                         rates[i]));
}

double to_double(std::size_t n) {
  return static_cast<double>(n);
}

/// Uniform double in (0, 1) from the top 53 bits of one 64-bit draw — the same on every
/// platform, unlike std::uniform_real_distribution.
double uniform_open(std::mt19937_64& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

/// Standard normal deviate by Box–Muller (one of the pair; portable, see uniform_open).
double standard_normal(std::mt19937_64& rng) {
  const double u1 = uniform_open(rng);
  const double u2 = uniform_open(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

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

// --- Means ------------------------------------------------------------------------------------

MeanError mean_and_error(const std::vector<double>& values) {
  MeanError r;
  r.n = values.size();
  if (r.n == 0) {
    r.mean = r.standard_error = kNaN;
    return r;
  }
  double sum = 0.0;
  for (const double v : values) sum += v;
  r.mean = sum / to_double(r.n);
  if (r.n == 1) {
    r.standard_error = 0.0;
    return r;
  }
  double squares = 0.0;  // two-pass: no cancellation for values with a large common offset
  for (const double v : values) squares += (v - r.mean) * (v - r.mean);
  r.standard_error = std::sqrt(squares / to_double(r.n - 1) / to_double(r.n));
  return r;
}

// --- Histograms -------------------------------------------------------------------------------

LogHistogram log_histogram(const std::vector<double>& masses, double unit_mass,
                           double bins_per_decade) {
  constexpr const char* fn = "log_histogram";
  require_positive_finite(fn, "unit_mass", unit_mass);
  require_positive_finite(fn, "bins_per_decade", bins_per_decade);
  require_positive_finite(fn, "masses", masses);
  LogHistogram h;
  h.bins_per_decade = bins_per_decade;
  h.n = masses.size();
  if (masses.empty()) return h;

  std::vector<double> x(masses.size());
  std::transform(masses.begin(), masses.end(), x.begin(),
                 [unit_mass](double m) { return m / unit_mass; });
  const auto [min_it, max_it] = std::minmax_element(x.begin(), x.end());
  const double x_min = *min_it, x_max = *max_it;
  auto edge = [bins_per_decade](double k) { return std::pow(10.0, k / bins_per_decade); };
  // Integer edge indices, first from the logarithms, then corrected against the edges as they
  // will be computed, so that every mass falls inside [edge(k_low), edge(k_high)).
  double k_low = std::floor(std::log10(x_min) * bins_per_decade);
  double k_high = std::floor(std::log10(x_max) * bins_per_decade) + 1.0;
  while (edge(k_low) > x_min) k_low -= 1.0;
  while (edge(k_low + 1.0) <= x_min) k_low += 1.0;
  while (edge(k_high) <= x_max) k_high += 1.0;
  while (k_high - 1.0 > k_low && edge(k_high - 1.0) > x_max) k_high -= 1.0;
  const double n_bins_real = k_high - k_low;
  if (n_bins_real > 1e6) fail("log_histogram: more than 10^6 bins (bins_per_decade too large?)");
  const auto n_bins = static_cast<std::size_t>(n_bins_real);

  h.edges.resize(n_bins + 1);
  for (std::size_t i = 0; i <= n_bins; ++i) h.edges[i] = edge(k_low + to_double(i));
  h.counts.assign(n_bins, 0);
  for (const double v : x) {
    const auto it = std::upper_bound(h.edges.begin(), h.edges.end(), v);
    ++h.counts[static_cast<std::size_t>(it - h.edges.begin()) - 1];
  }
  h.centers.resize(n_bins);
  h.widths.resize(n_bins);
  h.density.resize(n_bins);
  for (std::size_t i = 0; i < n_bins; ++i) {
    h.centers[i] = std::sqrt(h.edges[i] * h.edges[i + 1]);
    h.widths[i] = h.edges[i + 1] - h.edges[i];
    h.density[i] = to_double(h.counts[i]) / (to_double(h.n) * h.widths[i]);
  }
  return h;
}

// --- Ensemble statistics ----------------------------------------------------------------------

EnsembleStatistics ensemble_statistics(const std::vector<FragmentSummary>& runs,
                                       const std::vector<RealizationMasses>* masses,
                                       const EnsembleOptions& options) {
  constexpr const char* fn = "ensemble_statistics";
  const std::size_t n = runs.size();
  const std::vector<double>& units = options.unit_mass;
  if (units.size() > 1) require_same_size(fn, "runs", n, "options.unit_mass", units.size());
  require_positive_finite(fn, "options.unit_mass", units);
  auto unit_of = [&](std::size_t r) {
    return units.empty() ? 1.0 : units.size() == 1 ? units[0] : units[r];
  };
  if (masses) require_same_size(fn, "runs", n, "masses", masses->size());

  EnsembleStatistics e;
  e.realizations = n;

  // One column of per-realization numbers per statistic.
  std::vector<double> total, spanning, bulk, inner, outer, powder, non_spanning;
  std::vector<double> f_spanning, f_non_spanning, f_bulk, f_inner, f_outer, f_powder, s, big_s;
  std::vector<double> broken;
  std::vector<double> m_all, m_spanning, m_non_spanning, m_bulk, m_inner, m_outer, m_powder;
  auto mean_mass = [](std::vector<double>& column, double mass, std::size_t count, double unit) {
    if (count > 0) column.push_back(mass / to_double(count) / unit);
  };
  for (std::size_t r = 0; r < n; ++r) {
    const FragmentSummary& f = runs[r];
    const double unit = unit_of(r);
    if (f.spanning > f.total)
      fail("ensemble_statistics: runs[" + std::to_string(r) + "] has more spanning fragments (" +
           std::to_string(f.spanning) + ") than fragments (" + std::to_string(f.total) + ")");
    total.push_back(to_double(f.total));
    spanning.push_back(to_double(f.spanning));
    bulk.push_back(to_double(f.bulk));
    inner.push_back(to_double(f.inner_surface));
    outer.push_back(to_double(f.outer_surface));
    powder.push_back(to_double(f.powder));
    non_spanning.push_back(to_double(f.total - f.spanning));
    f_spanning.push_back(f.fraction_spanning);
    f_non_spanning.push_back(f.fraction_bulk + f.fraction_inner_surface + f.fraction_outer_surface);
    f_bulk.push_back(f.fraction_bulk);
    f_inner.push_back(f.fraction_inner_surface);
    f_outer.push_back(f.fraction_outer_surface);
    f_powder.push_back(f.fraction_powder);
    s.push_back(f.shattering_degree);
    big_s.push_back(f.S);
    broken.push_back(f.total >= 2 ? 1.0 : 0.0);
    mean_mass(m_all, f.mass_total, f.total, unit);
    mean_mass(m_spanning, f.mass_spanning, f.spanning, unit);
    mean_mass(m_non_spanning, f.mass_bulk + f.mass_inner_surface + f.mass_outer_surface,
              f.total - f.spanning, unit);
    mean_mass(m_bulk, f.mass_bulk, f.bulk, unit);
    mean_mass(m_inner, f.mass_inner_surface, f.inner_surface, unit);
    mean_mass(m_outer, f.mass_outer_surface, f.outer_surface, unit);
    mean_mass(m_powder, f.mass_powder, f.powder, unit);

    if (masses) {
      const RealizationMasses& rm = (*masses)[r];
      const std::string name = "masses[" + std::to_string(r) + "]";
      require_same_size(fn, (name + ".spanning").c_str(), rm.spanning.size(),
                        "its summary's spanning count", f.spanning);
      require_same_size(fn, (name + ".non_spanning").c_str(), rm.non_spanning.size(),
                        "its summary's total − spanning count", f.total - f.spanning);
      require_positive_finite(fn, (name + ".spanning").c_str(), rm.spanning);
      require_positive_finite(fn, (name + ".non_spanning").c_str(), rm.non_spanning);
      for (const double m : rm.spanning) e.masses_spanning.push_back(m / unit);
      for (const double m : rm.non_spanning) e.masses_non_spanning.push_back(m / unit);
    }
  }
  e.total = mean_and_error(total);
  e.spanning = mean_and_error(spanning);
  e.bulk = mean_and_error(bulk);
  e.inner_surface = mean_and_error(inner);
  e.outer_surface = mean_and_error(outer);
  e.powder = mean_and_error(powder);
  e.non_spanning = mean_and_error(non_spanning);
  e.fraction_spanning = mean_and_error(f_spanning);
  e.fraction_non_spanning = mean_and_error(f_non_spanning);
  e.fraction_bulk = mean_and_error(f_bulk);
  e.fraction_inner_surface = mean_and_error(f_inner);
  e.fraction_outer_surface = mean_and_error(f_outer);
  e.fraction_powder = mean_and_error(f_powder);
  e.shattering_degree = mean_and_error(s);
  e.S = mean_and_error(big_s);
  e.fraction_broken = mean_and_error(broken);
  e.mean_mass = mean_and_error(m_all);
  e.mean_mass_spanning = mean_and_error(m_spanning);
  e.mean_mass_non_spanning = mean_and_error(m_non_spanning);
  e.mean_mass_bulk = mean_and_error(m_bulk);
  e.mean_mass_inner_surface = mean_and_error(m_inner);
  e.mean_mass_outer_surface = mean_and_error(m_outer);
  e.mean_mass_powder = mean_and_error(m_powder);
  if (masses) {
    e.histogram_spanning = log_histogram(e.masses_spanning, 1.0, options.bins_per_decade);
    e.histogram_non_spanning = log_histogram(e.masses_non_spanning, 1.0, options.bins_per_decade);
  }
  return e;
}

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

// --- Characteristic strain rates ---------------------------------------------------------------

std::optional<double> first_crossing(const std::vector<double>& rates,
                                     const std::vector<double>& values, double level, bool rising) {
  constexpr const char* fn = "first_crossing";
  require_same_size(fn, "rates", rates.size(), "values", values.size());
  require_ascending_rates(fn, "rates", rates);
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) fail(index_message(fn, "values", i, "is not finite", values[i]));
  if (!std::isfinite(level)) fail("first_crossing: level is not finite");
  for (std::size_t j = 0; j < values.size(); ++j) {
    const bool reached = rising ? values[j] >= level : values[j] <= level;
    if (!reached) continue;
    if (j == 0) return std::nullopt;  // already there at the lowest rate: not bracketed
    const double t = (level - values[j - 1]) / (values[j] - values[j - 1]);
    const double log_rate =
        std::log(rates[j - 1]) + t * (std::log(rates[j]) - std::log(rates[j - 1]));
    return std::exp(log_rate);
  }
  return std::nullopt;
}

CharacteristicRates characteristic_rates(const std::vector<double>& rates,
                                         const std::vector<EnsembleStatistics>& points) {
  require_same_size("characteristic_rates", "rates", rates.size(), "points", points.size());
  std::vector<double> broken, non_spanning, spanning_count, big_s;
  for (const EnsembleStatistics& p : points) {
    broken.push_back(p.fraction_broken.mean);
    non_spanning.push_back(p.fraction_non_spanning.mean);
    spanning_count.push_back(p.spanning.mean);
    big_s.push_back(p.S.mean);
  }
  CharacteristicRates c;
  c.breakup = first_crossing(rates, broken, kBreakupLevel, true);
  c.crossover_start = first_crossing(rates, non_spanning, kCrossoverStartLevel, true);
  c.crossover_end = first_crossing(rates, spanning_count, kCrossoverEndLevel, false);
  c.shattering = first_crossing(rates, big_s, kShatteringLevel, false);
  return c;
}

}  // namespace ringfrag
