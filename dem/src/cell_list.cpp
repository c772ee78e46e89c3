// SPDX-License-Identifier: GPL-3.0-or-later
// Binning of bodies into a uniform grid by a counting sort.
#include "ringfrag/dem/cell_list.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ringfrag::dem {

template <class CentreAt>
void CellList::bin(CentreAt centre, const double* radius, std::size_t n) {
  if (n >= std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error("CellList: too many bodies for 32-bit indices");
  }
  cell_of_.resize(n);
  body_.resize(n);
  column_.resize(n);
  row_.resize(n);
  x_.resize(n);
  y_.resize(n);
  radius_.resize(n);
  if (n == 0) {
    nx_ = ny_ = 1;
    cell_start_.assign(2, 0);
    return;
  }

  double x_min = std::numeric_limits<double>::infinity();
  double y_min = x_min;
  double x_max = -x_min;
  double y_max = -x_min;
  double r_max = 0.0;
  bool finite = true;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 c = centre(k);
    finite = finite && std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(radius[k]);
    x_min = std::min(x_min, c.x);
    x_max = std::max(x_max, c.x);
    y_min = std::min(y_min, c.y);
    y_max = std::max(y_max, c.y);
    r_max = std::max(r_max, radius[k]);
  }
  if (!finite) throw std::domain_error("CellList: a body has a non-finite centre or radius");

  // Two bodies with overlapping circles are less than r_i + r_j ≤ 2·r_max apart, so with
  // cells at least that wide they lie in the same or adjacent cells. The relative margin
  // covers the round-off in computing cell coordinates (≈ 1e-16 × cells per row, which the
  // cap below keeps far under it for any N that fits in memory).
  const double extent_x = x_max - x_min;
  const double extent_y = y_max - y_min;
  double h = 2.0 * r_max * (1.0 + 1e-6);
  if (!(h > 0.0)) h = std::max({extent_x, extent_y, 1.0});  // all radii 0: nothing overlaps
  const double max_cells = static_cast<double>(std::max<std::size_t>(2 * n, 64));
  while ((std::floor(extent_x / h) + 1.0) * (std::floor(extent_y / h) + 1.0) > max_cells) h *= 1.5;
  cell_size_ = h;
  nx_ = static_cast<std::size_t>(std::floor(extent_x / h)) + 1;
  ny_ = static_cast<std::size_t>(std::floor(extent_y / h)) + 1;
  const std::size_t n_cells = nx_ * ny_;
  const double inv_h = 1.0 / h;

  cell_start_.assign(n_cells + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 c = centre(k);
    const std::size_t gx = std::min(static_cast<std::size_t>((c.x - x_min) * inv_h), nx_ - 1);
    const std::size_t gy = std::min(static_cast<std::size_t>((c.y - y_min) * inv_h), ny_ - 1);
    const std::size_t cell = gy * nx_ + gx;
    cell_of_[k] = static_cast<std::uint32_t>(cell);
    ++cell_start_[cell + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) cell_start_[c + 1] += cell_start_[c];
  // Stable scatter: within a cell, bodies keep ascending index. cell_start_[c] serves as the
  // cell's fill pointer and is restored afterwards by shifting.
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t cell = cell_of_[k];
    const std::uint32_t slot = cell_start_[cell]++;
    const Vec2 c = centre(k);
    body_[slot] = static_cast<std::uint32_t>(k);
    column_[slot] = static_cast<std::uint32_t>(cell % nx_);
    row_[slot] = static_cast<std::uint32_t>(cell / nx_);
    x_[slot] = c.x;
    y_[slot] = c.y;
    radius_[slot] = radius[k];
  }
  for (std::size_t c = n_cells; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;
}

void CellList::update(const double* x, const double* y, const double* radius, std::size_t n) {
  bin([x, y](std::size_t k) { return Vec2{x[k], y[k]}; }, radius, n);
}

void CellList::update(const Vec2* centre, const double* radius, std::size_t n) {
  bin([centre](std::size_t k) { return centre[k]; }, radius, n);
}

}  // namespace ringfrag::dem
