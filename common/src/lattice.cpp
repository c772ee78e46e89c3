// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/lattice.hpp"

#include <cmath>
#include <random>

namespace ringfrag {

namespace {

/// Uniform double in [0, 1) from the top 53 bits (std::uniform_real_distribution is
/// implementation-defined, so it is not used).
double unit_uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Poisson(1) by inversion of the CDF; exact for the tail that matters (k ≤ 20).
int poisson_one(std::mt19937_64& rng) {
  const double u = unit_uniform(rng);
  double p = std::exp(-1.0), cdf = p;
  int k = 0;
  while (u >= cdf && k < 20) {
    ++k;
    p /= k;
    cdf += p;
  }
  return k;
}

}  // namespace

std::vector<Vec2> generate_lattice(LatticeType type, double disorder, std::uint64_t seed,
                                   int half_width) {
  std::mt19937_64 rng(seed);
  std::vector<Vec2> points;
  const std::size_t n_side = 2 * static_cast<std::size_t>(half_width);
  points.reserve(n_side * n_side + n_side);
  for (int j = -half_width; j < half_width; ++j) {
    for (int i = -half_width; i < half_width; ++i) {
      if (type == LatticeType::vectorizable) {
        const double u = unit_uniform(rng), w = unit_uniform(rng);
        points.push_back({i + 0.5 + disorder * (u - 0.5), j + 0.5 + disorder * (w - 0.5)});
      } else {
        const int n = poisson_one(rng);
        for (int k = 0; k < n; ++k) {
          const double u = unit_uniform(rng), w = unit_uniform(rng);
          points.push_back({i + u, j + w});
        }
      }
    }
  }
  return points;
}

}  // namespace ringfrag
