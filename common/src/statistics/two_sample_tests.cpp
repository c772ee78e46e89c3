// SPDX-License-Identifier: GPL-3.0-or-later
// The two-sample Kolmogorov–Smirnov test and the Kolmogorov distribution
// (two_sample_tests.hpp).
#include "ringfrag/common/statistics/two_sample_tests.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ringfrag {

namespace {

void require_finite(const std::vector<double>& values, const char* name) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw std::invalid_argument(std::string("kolmogorov_smirnov: ") + name + "[" +
                                  std::to_string(i) + "] is not finite");
}

}  // namespace

double kolmogorov_survival(double lambda) {
  if (std::isnan(lambda)) throw std::invalid_argument("kolmogorov_survival: lambda is NaN");
  if (lambda <= 0.0) return 1.0;
  constexpr double pi = 3.14159265358979323846;
  if (lambda < 1.18) {
    // The cumulative distribution by the theta-function form: its terms fall as
    // exp(−(2k−1)²π²/(8λ²)), below 1e−17 relative within k ≤ 6 for λ < 1.18.
    const double c = -pi * pi / (8.0 * lambda * lambda);
    double sum = 0.0;
    for (int k = 1; k <= 20; ++k) {
      const double odd = 2.0 * k - 1.0;
      const double term = std::exp(c * odd * odd);
      sum += term;
      if (term < 1e-17 * sum) break;
    }
    return std::clamp(1.0 - std::sqrt(2.0 * pi) / lambda * sum, 0.0, 1.0);
  }
  // The alternating series: terms fall as exp(−2k²λ²), below 1e−17 within k ≤ 6 for λ ≥ 1.18.
  double sum = 0.0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * lambda * lambda);
    sum += (k % 2 == 1 ? term : -term);
    if (term < 1e-17 * sum) break;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}

KolmogorovSmirnovTest kolmogorov_smirnov(std::vector<double> a, std::vector<double> b) {
  require_finite(a, "a");
  require_finite(b, "b");
  KolmogorovSmirnovTest test;
  test.n_a = a.size();
  test.n_b = b.size();
  if (a.empty() || b.empty()) {
    test.distance = test.p_value = std::nan("");
    return test;
  }
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  std::size_t i = 0, j = 0;
  double d = 0.0;
  while (i < a.size() && j < b.size()) {
    // Past every value equal to the next smallest one, in both samples: ties move both
    // empirical distributions at once.
    const double x = std::min(a[i], b[j]);
    while (i < a.size() && a[i] <= x) ++i;
    while (j < b.size() && b[j] <= x) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / na - static_cast<double>(j) / nb));
  }
  // Once one sample is exhausted its distribution is 1 and the other's only grows towards 1:
  // the difference can only shrink, so the supremum has been seen.
  test.valid = true;
  test.distance = d;
  const double ne = std::sqrt(na * nb / (na + nb));
  test.p_value = kolmogorov_survival((ne + 0.12 + 0.11 / ne) * d);
  return test;
}

}  // namespace ringfrag
