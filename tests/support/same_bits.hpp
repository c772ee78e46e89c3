// SPDX-License-Identifier: GPL-3.0-or-later
// Test helper: bit-for-bit comparison of double arrays (for determinism tests).
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

namespace ringfrag::testing {

/// True when a and b hold the same doubles bit for bit (so +0 ≠ −0, NaNs compare by payload).
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    std::uint64_t bits_a = 0, bits_b = 0;
    std::memcpy(&bits_a, &a[k], sizeof bits_a);
    std::memcpy(&bits_b, &b[k], sizeof bits_b);
    if (bits_a != bits_b) return false;
  }
  return true;
}

}  // namespace ringfrag::testing
