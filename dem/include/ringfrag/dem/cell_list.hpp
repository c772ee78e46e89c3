// SPDX-License-Identifier: GPL-3.0-or-later
// Candidate contact pairs from a uniform grid (docs/dem.md: "candidate pairs come from a cell
// list, not from all pairs").
//
// Bodies are circles (centre, bounding radius). A pair (i, j) is a candidate exactly when
// bounding_circles_overlap() holds for it — the same predicate, evaluated on the same
// numbers, as a brute-force loop over all pairs, so both give the same set bit for bit.
// Pairs come out sorted by (i, j), i < j: the order depends only on the input, not on the
// grid or the history of the object, so forces summed in pair order are reproducible.
//
// Method: a counting sort bins the bodies into square cells at least 2·max radius wide (so
// overlapping circles lie in the same or adjacent cells); each cell is paired with itself and
// its E, NW, N and NE neighbours (half the stencil, every cell pair once), and a second
// counting sort puts the pairs in (i, j) order. The number of cells is capped at max(2N, 64)
// (the cells grow when the bodies spread far apart), so time and memory are O(N + pairs).
// Buffers are reused: once sized for the largest N and pair count seen, updates allocate
// nothing.
//
// To update less often than every step, pass radii enlarged by a skin (Verlet-list style)
// and rebuild when a body has moved by more than half of it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ringfrag/common/polygon.hpp"
#include "ringfrag/dem/contact_geometry.hpp"

namespace ringfrag::dem {

struct CandidatePair {
  std::uint32_t i;  ///< i < j
  std::uint32_t j;
};

inline bool operator==(CandidatePair p, CandidatePair q) {
  return p.i == q.i && p.j == q.j;
}
inline bool operator<(CandidatePair p, CandidatePair q) {
  return p.i != q.i ? p.i < q.i : p.j < q.j;
}

class CellList {
 public:
  /// Bins bodies with centres (x[k], y[k]) [l0] and bounding radii radius[k] ≥ 0 [l0],
  /// k < n. The grid's cell size is at least twice the largest radius. Throws
  /// std::domain_error for a non-finite centre or radius (a blown-up simulation) and
  /// std::length_error for n ≥ 2³².
  void update(const double* x, const double* y, const double* radius, std::size_t n);
  /// The same, centres as Vec2.
  void update(const Vec2* centre, const double* radius, std::size_t n);

  /// Writes to `pairs` (resized, capacity kept) every pair (i, j), i < j, of the bodies of
  /// the last update whose bounding circles overlap and for which keep(i, j) is true, sorted
  /// by (i, j). `keep` is any callable (std::uint32_t i, std::uint32_t j) -> bool with i < j,
  /// inlined (no virtual call), e.g. "no intact beam joins i and j"; it must not depend on
  /// the order of the calls. Uses scratch buffers of this object: one call at a time.
  template <class Keep>
  void candidate_pairs(std::vector<CandidatePair>& pairs, Keep&& keep);

  /// All pairs whose bounding circles overlap.
  void candidate_pairs(std::vector<CandidatePair>& pairs) {
    candidate_pairs(pairs, [](std::uint32_t, std::uint32_t) { return true; });
  }

  std::size_t size() const { return body_.size(); }
  double cell_size() const { return cell_size_; }  ///< [l0]
  std::size_t cells_x() const { return nx_; }
  std::size_t cells_y() const { return ny_; }

 private:
  template <class CentreAt>
  void bin(CentreAt centre, const double* radius, std::size_t n);

  double cell_size_ = 1.0;  // [l0]
  std::size_t nx_ = 1;
  std::size_t ny_ = 1;
  // Bodies of cell c = gy·nx + gx are the slots [cell_start_[c], cell_start_[c+1]), with
  // ascending body index. Per slot: body index, grid column, centre, radius.
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> body_;
  std::vector<std::uint32_t> column_;
  std::vector<std::uint32_t> row_;
  std::vector<double> x_;
  std::vector<double> y_;
  std::vector<double> radius_;
  // Scratch: the cell of each body (update), the pairs in cell order and the start of each
  // body's pairs (candidate_pairs).
  std::vector<std::uint32_t> cell_of_;
  std::vector<CandidatePair> unsorted_;
  std::vector<std::uint32_t> first_of_body_;
};

template <class Keep>
void CellList::candidate_pairs(std::vector<CandidatePair>& pairs, Keep&& keep) {
  const std::size_t n = body_.size();
  // Raw pointers in locals: the compiler cannot otherwise tell that stores to the scratch
  // buffers leave the vectors' data pointers unchanged, and reloads them in the inner loop.
  const std::uint32_t* const cell_start = cell_start_.data();
  const std::uint32_t* const body = body_.data();
  const double* const xs = x_.data();
  const double* const ys = y_.data();
  const double* const radii = radius_.data();
  const std::size_t nx = nx_;
  const std::size_t ny = ny_;

  // 1. Half-stencil sweep. For the body in slot s of cell (gx, gy), the partners are the later
  //    slots of its cell followed by those of the E cell (contiguous), and the slots of the
  //    NW, N and NE cells (contiguous in the next row). Candidates are written without a
  //    branch: the slot is always filled and the count advances only when the circles
  //    overlap, which avoids a mispredicted branch for most candidates.
  std::size_t m = 0;
  for (std::size_t s = 0; s < n; ++s) {
    const std::size_t gx = column_[s];
    const std::size_t gy = row_[s];
    const std::size_t x_end = std::min(gx + 2, nx);
    const std::size_t same_end = cell_start[gy * nx + x_end];
    std::size_t above_begin = 0;
    std::size_t above_end = 0;
    if (gy + 1 < ny) {
      above_begin = cell_start[(gy + 1) * nx + (gx > 0 ? gx - 1 : 0)];
      above_end = cell_start[(gy + 1) * nx + x_end];
    }
    const std::size_t needed = m + (same_end - s - 1) + (above_end - above_begin);
    if (needed > unsorted_.size()) unsorted_.resize(std::max(needed, 2 * unsorted_.size()));
    CandidatePair* const out = unsorted_.data();

    const std::uint32_t b = body[s];
    const Vec2 centre{xs[s], ys[s]};
    const double radius = radii[s];
    const auto test = [&](std::size_t t) {
      const std::uint32_t c = body[t];
      out[m] = CandidatePair{std::min(b, c), std::max(b, c)};
      m += static_cast<std::size_t>(
          bounding_circles_overlap(centre, radius, Vec2{xs[t], ys[t]}, radii[t]));
    };
    for (std::size_t t = s + 1; t < same_end; ++t) test(t);
    for (std::size_t t = above_begin; t < above_end; ++t) test(t);
  }

  // 2. The caller's filter, then a counting sort by i and an insertion sort of each body's
  //    few partners by j.
  std::size_t kept = 0;
  for (std::size_t q = 0; q < m; ++q) {
    const CandidatePair p = unsorted_[q];
    if (keep(p.i, p.j)) unsorted_[kept++] = p;
  }
  first_of_body_.assign(n + 1, 0);
  for (std::size_t q = 0; q < kept; ++q) ++first_of_body_[unsorted_[q].i + 1];
  for (std::size_t k = 0; k < n; ++k) first_of_body_[k + 1] += first_of_body_[k];
  pairs.resize(kept);
  CandidatePair* const sorted = pairs.data();
  for (std::size_t q = 0; q < kept; ++q) sorted[first_of_body_[unsorted_[q].i]++] = unsorted_[q];
  // first_of_body_[k] is now the end of body k's pairs.
  std::size_t begin = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t end = first_of_body_[k];
    for (std::size_t p = begin + 1; p < end; ++p) {
      const CandidatePair moving = sorted[p];
      std::size_t q = p;
      for (; q > begin && sorted[q - 1].j > moving.j; --q) sorted[q] = sorted[q - 1];
      sorted[q] = moving;
    }
    begin = end;
  }
}

}  // namespace ringfrag::dem
