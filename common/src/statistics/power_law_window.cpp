// SPDX-License-Identifier: GPL-3.0-or-later
// The window of the τ fit, its goodness of fit and the model comparison (power_law_window.hpp
// documents the rules). The truncated power law is fits.cpp's; what is here is the pure power
// law above each candidate xmin, the KS scan, the bootstrap and the log-normal.
#include "ringfrag/common/statistics/power_law_window.hpp"

#include <algorithm>
#include <boost/math/tools/minima.hpp>
#include <cmath>
#include <random>
#include <utility>

#include "argument_checks.hpp"
#include "portable_random.hpp"

namespace ringfrag {

using namespace statistics_detail;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kBrentBits = 26;  // half the digits of a double: Brent's method cannot do better
constexpr double kDiscreteTauLow = 1.0 + 1e-6, kDiscreteTauHigh = 6.0;
constexpr double kVuongSignificance = 0.1;      // CSN §5: p < 0.1 makes the sign meaningful
constexpr double kBootstrapSignificance = 0.1;  // CSN §4.1: p < 0.1 rules the power law out

/// The values sorted ascending, with the suffix sums of ln x (the pure power law's only
/// statistic above any xmin).
struct SortedValues {
  std::vector<double> x;
  std::vector<double> log_x;       // ln x_j (the KS scan evaluates exp, cheaper than pow)
  std::vector<double> suffix_log;  // suffix_log[i] = Σ_{j ≥ i} ln x_j; size n + 1
};

SortedValues sort_values(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  SortedValues s;
  s.suffix_log.assign(x.size() + 1, 0.0);
  s.log_x.resize(x.size());
  for (std::size_t i = x.size(); i-- > 0;) {
    s.log_x[i] = std::log(x[i]);
    s.suffix_log[i] = s.suffix_log[i + 1] + s.log_x[i];
  }
  s.x = std::move(x);
  return s;
}

void check_values(const std::vector<double>& x, PowerLawSupport support, const char* fn) {
  require_positive_finite(fn, "x", x);
  if (support == PowerLawSupport::discrete)
    for (std::size_t i = 0; i < x.size(); ++i)
      if (!(x[i] >= 1.0 && std::floor(x[i]) == x[i]))
        fail(index_message(fn, "x", i, "is not an integer ≥ 1 (discrete support)", x[i]));
}

/// The second derivative of ln ζ(τ, xmin) in τ (the variance of ln k under the model: the
/// Fisher information per value), by a central difference of step 1e−3 (ζ is accurate to
/// ~1e−15, so the error is ~1e−6 relative).
double log_zeta_curvature(double tau, double xmin) {
  constexpr double h = 1e-3;
  const double lo = std::max(tau - h, 1.0 + 0.5 * (tau - 1.0));
  const double hh = tau - lo;
  return (std::log(hurwitz_zeta(tau + hh, xmin)) - 2.0 * std::log(hurwitz_zeta(tau, xmin)) +
          std::log(hurwitz_zeta(lo, xmin))) /
         (hh * hh);
}

/// The pure power law above xmin of sorted values, x[first] the first value ≥ xmin.
PowerLawTail fit_tail_sorted(const SortedValues& s, std::size_t first, double xmin,
                             PowerLawSupport support) {
  PowerLawTail t;
  const std::size_t n_all = s.x.size();
  t.n_tail = n_all - first;
  t.xmin = xmin;
  t.tau = t.tau_error = t.ks_distance = kNaN;
  if (t.n_tail < 2 || !(s.x.back() > s.x[first])) return t;
  const double n = to_double(t.n_tail);
  const double sum_log = s.suffix_log[first];
  if (support == PowerLawSupport::continuous) {
    const double sum_u = sum_log - n * std::log(xmin);  // Σ ln(x/xmin) > 0
    t.tau = 1.0 + n / sum_u;
    t.tau_error = (t.tau - 1.0) / std::sqrt(n);
    const double log_xmin = std::log(xmin), a = t.tau - 1.0;
    double d = 0.0;
    for (std::size_t j = first; j < n_all; ++j) {
      const double model = 1.0 - std::exp(a * (log_xmin - s.log_x[j]));  // 1 − (xmin/x)^{τ−1}
      d = std::max(d, std::abs(model - to_double(j - first) / n));
    }
    t.ks_distance = d;
  } else {
    const double mean_log = sum_log / n;
    boost::uintmax_t iterations = 200;
    const auto best = boost::math::tools::brent_find_minima(
        [&](double tau) { return tau * mean_log + std::log(hurwitz_zeta(tau, xmin)); },
        kDiscreteTauLow, kDiscreteTauHigh, kBrentBits, iterations);
    t.tau = best.first;
    t.tau_error = 1.0 / std::sqrt(n * log_zeta_curvature(t.tau, xmin));
    const double z_min = hurwitz_zeta(t.tau, xmin);
    double d = 0.0;
    for (std::size_t j = first; j < n_all;) {
      const double k = s.x[j];
      const double model = 1.0 - hurwitz_zeta(t.tau, k) / z_min;  // P(X < k)
      d = std::max(d, std::abs(model - to_double(j - first) / n));
      while (j < n_all && s.x[j] == k) ++j;
    }
    t.ks_distance = d;
  }
  t.valid = true;
  return t;
}

/// The candidate first indices: the first index of every distinct value ≥ floor but the
/// largest, leaving ≥ min_tail values, thinned to at most max_candidates.
std::vector<std::size_t> candidate_indices(const SortedValues& s, const PowerLawWindowOptions& o) {
  std::vector<std::size_t> all;
  const std::size_t n = s.x.size();
  std::size_t i = static_cast<std::size_t>(std::lower_bound(s.x.begin(), s.x.end(), o.xmin_floor) -
                                           s.x.begin());
  while (i < n && s.x[i] < s.x.back() && n - i >= std::max<std::size_t>(o.min_tail, 2)) {
    all.push_back(i);
    const double v = s.x[i];
    while (i < n && s.x[i] == v) ++i;
  }
  if (all.size() <= o.max_candidates) return all;
  const std::size_t step = (all.size() + o.max_candidates - 1) / o.max_candidates;
  std::vector<std::size_t> thinned;
  for (std::size_t k = 0; k < all.size(); k += step) thinned.push_back(all[k]);
  return thinned;
}

PowerLawTail select_sorted(const SortedValues& s, const PowerLawWindowOptions& o,
                           std::size_t* candidates) {
  const std::vector<std::size_t> first = candidate_indices(s, o);
  if (candidates) *candidates = first.size();
  PowerLawTail best;
  best.xmin = best.tau = best.tau_error = best.ks_distance = kNaN;
  for (const std::size_t i : first) {
    const PowerLawTail t = fit_tail_sorted(s, i, s.x[i], o.support);
    if (t.valid && (!best.valid || t.ks_distance < best.ks_distance)) best = t;
  }
  return best;
}

/// One value of the fitted power law above xmin (inverse of the survival function; for
/// integers the continuous guess of CSN appendix D, then corrected to the exact quantile).
double draw_power_law(double tau, double xmin, double z_min, PowerLawSupport support,
                      std::mt19937_64& rng) {
  const double v = uniform_open(rng);  // survival probability P(X ≥ x)
  if (support == PowerLawSupport::continuous) return xmin * std::pow(v, -1.0 / (tau - 1.0));
  double k = std::floor((xmin - 0.5) * std::pow(v, -1.0 / (tau - 1.0)) + 0.5);
  k = std::max(k, xmin);
  if (k > 0x1.0p52) return k;  // beyond exact integers: the continuous guess is all there is
  auto survival = [&](double q) { return hurwitz_zeta(tau, q) / z_min; };
  // The quantile is the largest k with P(X ≥ k) ≥ v.
  while (k > xmin && survival(k) < v) k -= 1.0;
  while (survival(k + 1.0) >= v) k += 1.0;
  return k;
}

/// ln Q(z), Q the standard normal upper tail.
double log_normal_upper_tail(double z) {
  if (z < 35.0) return std::log(0.5 * std::erfc(z / std::sqrt(2.0)));
  // Asymptotic series (its first omitted term is below 1e−12 relative here).
  const double r = 1.0 / (z * z);
  const double series = 1.0 - r * (1.0 - 3.0 * r * (1.0 - 5.0 * r * (1.0 - 7.0 * r)));
  return -0.5 * z * z - std::log(z * std::sqrt(2.0 * kPi)) + std::log(series);
}

LikelihoodRatioTest vuong(const std::vector<double>& d) {
  const double n = to_double(d.size());
  double sum = 0.0;
  for (const double v : d) sum += v;
  const double mean = sum / n;
  double ss = 0.0;
  for (const double v : d) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / n);
  LikelihoodRatioTest t;
  t.statistic = sd > 0.0 ? sum / (std::sqrt(n) * sd) : 0.0;
  t.p_value = std::erfc(std::abs(t.statistic) / std::sqrt(2.0));
  return t;
}

}  // namespace

const char* power_law_verdict_name(PowerLawVerdict verdict) {
  switch (verdict) {
    case PowerLawVerdict::power_law:
      return "power law";
    case PowerLawVerdict::truncated_power_law:
      return "truncated power law";
    case PowerLawVerdict::log_normal:
      return "log-normal";
    case PowerLawVerdict::undecided:
      break;
  }
  return "undecided";
}

double PowerLawWindowFit::tau() const {
  if (!valid) return kNaN;
  return cutoff.valid && !cutoff.pure_power_law ? cutoff.tau : tail.tau;
}

double PowerLawWindowFit::tau_error() const {
  if (!valid) return kNaN;
  return cutoff.valid && !cutoff.pure_power_law ? cutoff.tau_error : tail.tau_error;
}

double hurwitz_zeta(double s, double q) {
  if (!(s > 1.0) || !(q > 0.0) || !std::isfinite(s) || !std::isfinite(q))
    fail("hurwitz_zeta: needs s > 1 and q > 0 (finite)");
  // Σ_{k<N} (q+k)^−s + a^{1−s}/(s−1) + a^{−s}/2 + Σ_j B_2j/(2j)! s(s+1)…(s+2j−2) a^{−s−2j+1},
  // a = q + N. With a ≥ 20 the terms of the last sum fall by ≳ (2πa)²/((s+2j)²) per step.
  constexpr int kTerms = 20;
  constexpr double kBernoulliOverFactorial[] = {
      1.0 / 12.0,                // B2/2!
      -1.0 / 720.0,              // B4/4!
      1.0 / 30240.0,             // B6/6!
      -1.0 / 1209600.0,          // B8/8!
      1.0 / 47900160.0,          // B10/10!
      -691.0 / 1307674368000.0,  // B12/12!
      1.0 / 74724249600.0,       // B14/14!
  };
  double sum = 0.0;
  int direct = q < kTerms ? kTerms : 0;
  for (int k = 0; k < direct; ++k) sum += std::pow(q + k, -s);
  const double a = q + direct;
  const double a_s = std::pow(a, -s);
  sum += a * a_s / (s - 1.0) + 0.5 * a_s;
  double rising = s;       // s(s+1)…(s+2j−2)
  double power = a_s / a;  // a^{−s−2j+1}
  for (int j = 0; j < 7; ++j) {
    sum += kBernoulliOverFactorial[j] * rising * power;
    rising *= (s + 2 * j + 1) * (s + 2 * j + 2);
    power /= a * a;
  }
  return sum;
}

PowerLawTail fit_power_law_tail(const std::vector<double>& x, double xmin,
                                PowerLawSupport support) {
  constexpr const char* fn = "fit_power_law_tail";
  check_values(x, support, fn);
  require_positive_finite(fn, "xmin", xmin);
  if (support == PowerLawSupport::discrete && std::floor(xmin) != xmin)
    fail("fit_power_law_tail: xmin is not an integer (discrete support)");
  const SortedValues s = sort_values(x);
  const std::size_t first =
      static_cast<std::size_t>(std::lower_bound(s.x.begin(), s.x.end(), xmin) - s.x.begin());
  if (first == s.x.size()) {
    PowerLawTail t;
    t.xmin = xmin;
    t.tau = t.tau_error = t.ks_distance = kNaN;
    return t;
  }
  return fit_tail_sorted(s, first, xmin, support);
}

PowerLawTail select_power_law_xmin(const std::vector<double>& x,
                                   const PowerLawWindowOptions& options, std::size_t* candidates) {
  check_values(x, options.support, "select_power_law_xmin");
  return select_sorted(sort_values(x), options, candidates);
}

LogNormalTailFit fit_lognormal_tail(const std::vector<double>& x, double lower) {
  constexpr const char* fn = "fit_lognormal_tail";
  require_positive_finite(fn, "x", x);
  require_positive_finite(fn, "lower", lower);
  LogNormalTailFit fit;
  fit.mu = fit.sigma = fit.log_likelihood = kNaN;
  double n = 0.0, sy = 0.0, syy = 0.0, lo = kInf, hi = -kInf;
  for (const double v : x) {
    if (v < lower) continue;
    const double y = std::log(v);
    n += 1.0;
    sy += y;
    syy += y * y;
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  if (n < 3.0 || !(hi > lo)) return fit;
  const double mean = sy / n;
  const double sd = std::sqrt(std::max(syy / n - mean * mean, 0.0));
  if (!(sd > 0.0)) return fit;
  const double y0 = std::log(lower);
  auto ll = [&](double mu, double sigma) {
    const double z0 = (y0 - mu) / sigma;
    return -sy - n * std::log(sigma) - 0.5 * n * std::log(2.0 * kPi) -
           (syy - 2.0 * mu * sy + n * mu * mu) / (2.0 * sigma * sigma) -
           n * log_normal_upper_tail(z0);
  };
  auto best_mu = [&](double sigma) {
    boost::uintmax_t iterations = 200;
    const auto b = boost::math::tools::brent_find_minima(
        [&](double mu) { return -ll(mu, sigma); }, y0 - 40.0 * sigma, mean + 5.0 * (sigma + sd),
        kBrentBits, iterations);
    return std::pair<double, double>{b.first, -b.second};
  };
  boost::uintmax_t iterations = 200;
  const auto b = boost::math::tools::brent_find_minima(
      [&](double log_sigma) { return -best_mu(std::exp(log_sigma)).second; }, std::log(1e-2 * sd),
      std::log(1e2 * sd), kBrentBits, iterations);
  fit.sigma = std::exp(b.first);
  const auto [mu, value] = best_mu(fit.sigma);
  fit.mu = mu;
  fit.log_likelihood = value;
  fit.valid = std::isfinite(value);
  return fit;
}

PowerLawWindowFit fit_power_law_window(const std::vector<double>& x,
                                       const PowerLawWindowOptions& options) {
  constexpr const char* fn = "fit_power_law_window";
  check_values(x, options.support, fn);
  if (!(std::isfinite(options.xmin_floor) && options.xmin_floor >= 0.0))
    fail("fit_power_law_window: options.xmin_floor is not finite and ≥ 0");
  if (options.max_candidates == 0) fail("fit_power_law_window: options.max_candidates is 0");

  PowerLawWindowFit fit;
  fit.support = options.support;
  fit.ks_p_value = fit.comparison_lower = kNaN;
  fit.truncated_vs_pure = fit.pure_vs_lognormal = fit.truncated_vs_lognormal = {kNaN, kNaN};
  fit.cutoff.tau = fit.cutoff.tau_pure = kNaN;
  const SortedValues s = sort_values(x);
  fit.tail = select_sorted(s, options, &fit.candidates);
  if (!fit.tail.valid) return fit;
  fit.valid = true;
  const PowerLawTail& tail = fit.tail;
  const std::size_t first =
      static_cast<std::size_t>(std::lower_bound(s.x.begin(), s.x.end(), tail.xmin) - s.x.begin());

  // Goodness of fit: CSN's semi-parametric bootstrap, the whole selection repeated.
  if (options.bootstrap > 0) {
    std::mt19937_64 rng(options.seed);
    const double share_tail = to_double(tail.n_tail) / to_double(s.x.size());
    const double z_min =
        options.support == PowerLawSupport::discrete ? hurwitz_zeta(tail.tau, tail.xmin) : 1.0;
    std::size_t at_least = 0, used = 0;
    std::vector<double> synthetic(s.x.size());
    for (std::size_t b = 0; b < options.bootstrap; ++b) {
      for (double& v : synthetic) {
        if (first == 0 || uniform_open(rng) < share_tail) {
          v = draw_power_law(tail.tau, tail.xmin, z_min, options.support, rng);
        } else {
          const auto k = static_cast<std::size_t>(uniform_open(rng) * to_double(first));
          v = s.x[std::min(k, first - 1)];
        }
      }
      const PowerLawTail t = select_sorted(sort_values(synthetic), options, nullptr);
      if (!t.valid) continue;  // too few distinct values to fit: not counted either way
      ++used;
      if (t.ks_distance >= tail.ks_distance) ++at_least;
    }
    fit.bootstrap = used;
    fit.ks_p_value = used > 0 ? to_double(at_least) / to_double(used) : kNaN;
  }

  // The comparisons, in the continuous approximation above `lower`.
  const double lower = options.support == PowerLawSupport::discrete ? tail.xmin - 0.5 : tail.xmin;
  fit.comparison_lower = lower;
  const std::vector<double> tail_values(s.x.begin() + static_cast<std::ptrdiff_t>(first),
                                        s.x.end());
  fit.cutoff = fit_power_law_cutoff(tail_values, lower);
  fit.lognormal = fit_lognormal_tail(tail_values, lower);
  const double n = to_double(tail_values.size());
  if (fit.cutoff.valid) {
    const double ratio =
        std::max(0.0, 2.0 * (fit.cutoff.log_likelihood - fit.cutoff.log_likelihood_pure));
    fit.truncated_vs_pure = {ratio, std::erfc(std::sqrt(0.5 * ratio))};
  }
  if (fit.cutoff.valid && fit.lognormal.valid) {
    // Pointwise log-likelihoods. Pure: the continuous power law above `lower` (τ by the same
    // closed form as the continuous tail). Truncated: −τ ln x − x/m0 + const, the constant from
    // the fit's total ℓ. Log-normal: the truncated density.
    double sum_log = 0.0, sum_x = 0.0;
    for (const double v : tail_values) sum_log += std::log(v), sum_x += v;
    const double tau_c = 1.0 + n / (sum_log - n * std::log(lower));
    const double tau_t = fit.cutoff.tau, m0 = fit.cutoff.m0;
    const double const_t = (fit.cutoff.log_likelihood + tau_t * sum_log + sum_x / m0) / n;
    const double mu = fit.lognormal.mu, sigma = fit.lognormal.sigma;
    const double const_ln = -std::log(sigma) - 0.5 * std::log(2.0 * kPi) -
                            log_normal_upper_tail((std::log(lower) - mu) / sigma);
    std::vector<double> d_pure(tail_values.size()), d_trunc(tail_values.size());
    for (std::size_t i = 0; i < tail_values.size(); ++i) {
      const double v = tail_values[i], lv = std::log(v);
      const double l_pure = std::log((tau_c - 1.0) / lower) - tau_c * (lv - std::log(lower));
      const double l_trunc = -tau_t * lv - v / m0 + const_t;
      const double l_ln = -lv + const_ln - (lv - mu) * (lv - mu) / (2.0 * sigma * sigma);
      d_pure[i] = l_pure - l_ln;
      d_trunc[i] = l_trunc - l_ln;
    }
    fit.pure_vs_lognormal = vuong(d_pure);
    fit.truncated_vs_lognormal = vuong(d_trunc);

    const bool truncated = !fit.cutoff.pure_power_law;
    const LikelihoodRatioTest& against =
        truncated ? fit.truncated_vs_lognormal : fit.pure_vs_lognormal;
    if (against.statistic < 0.0 && against.p_value < kVuongSignificance)
      fit.verdict = PowerLawVerdict::log_normal;
    else if (truncated)
      fit.verdict = PowerLawVerdict::truncated_power_law;
    else if (!(fit.ks_p_value < kBootstrapSignificance))  // NaN (no bootstrap) passes
      fit.verdict = PowerLawVerdict::power_law;
  }
  return fit;
}

}  // namespace ringfrag
