// SPDX-License-Identifier: GPL-3.0-or-later
// Private to common/: the argument checks shared by ensemble_statistics.cpp, fits.cpp and
// characteristic_rates.cpp (each throws std::invalid_argument with a one-line message naming
// the function and the argument), and the NaN and infinity constants they use.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ringfrag::statistics_detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] inline void fail(const std::string& message) {
  throw std::invalid_argument(message);
}

inline std::string index_message(const char* function, const char* argument, std::size_t i,
                                 const char* what, double value) {
  std::ostringstream s;
  s << function << ": " << argument << "[" << i << "] = " << value << " " << what;
  return s.str();
}

inline void require_positive_finite(const char* function, const char* argument,
                                    const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(std::isfinite(v[i]) && v[i] > 0.0))
      fail(index_message(function, argument, i, "is not positive and finite", v[i]));
}

inline void require_positive_finite(const char* function, const char* argument, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream s;
    s << function << ": " << argument << " = " << value << " is not positive and finite";
    fail(s.str());
  }
}

inline void require_same_size(const char* function, const char* a, std::size_t na, const char* b,
                              std::size_t nb) {
  if (na != nb) {
    std::ostringstream s;
    s << function << ": " << a << " has " << na << " entries but " << b << " has " << nb;
    fail(s.str());
  }
}

inline void require_ascending_rates(const char* function, const char* argument,
                                    const std::vector<double>& rates) {
  require_positive_finite(function, argument, rates);
  for (std::size_t i = 1; i < rates.size(); ++i)
    if (!(rates[i] > rates[i - 1]))
      fail(index_message(function, argument, i,
                         "is not above the previous rate (rates must be "
                         "strictly ascending)",
                         rates[i]));
}

inline double to_double(std::size_t n) {
  return static_cast<double>(n);
}

}  // namespace ringfrag::statistics_detail
