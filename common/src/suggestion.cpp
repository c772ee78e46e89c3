// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/suggestion.hpp"

#include <algorithm>
#include <limits>

namespace ringfrag {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  // d[i][j]: the distance between the first i characters of a and the first j of b.
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + substitution});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

std::string closest_name(const std::string& word, const std::vector<std::string>& known) {
  const std::size_t allowed = word.size() <= 4 ? 1 : word.size() <= 9 ? 2 : 3;
  std::size_t best = std::numeric_limits<std::size_t>::max();
  std::string found;
  bool tie = false;
  for (const std::string& name : known) {
    const std::size_t d = edit_distance(word, name);
    if (d < best) {
      best = d;
      found = name;
      tie = false;
    } else if (d == best && name != found) {
      tie = true;
    }
  }
  return best <= allowed && !tie ? found : std::string();
}

}  // namespace ringfrag
