// SPDX-License-Identifier: GPL-3.0-or-later
// What the two open tables of a comparison, compare.arms (comparison.cpp) and compare.factors
// (attribution.cpp), read alike: their entries grouped into named tables (`named_entries`), a
// name that is a directory name, a TOML string, the keys an arm may not set, the reason of a
// ConfigError to name under another key.
#pragma once

#include <algorithm>
#include <cctype>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/errors.hpp"

namespace ringfrag::compare {

/// One parameter override of an arm, applied last.
struct ArmOverride {
  std::string key;     ///< a registered parameter, e.g. "cohesive.sigma_c"
  std::string text;    ///< its value as TOML text
  std::string source;  ///< the key the user wrote, named by errors: compare.arms.fem.set.…
};

namespace detail {

/// The string a TOML text holds ("\"fem\"" → fem); none when it is no string.
inline std::optional<std::string> toml_string(const std::string& text) {
  if (text.size() < 2 || text.front() != '"' || text.back() != '"') return std::nullopt;
  std::string out;
  for (std::size_t i = 1; i + 1 < text.size(); ++i) {
    if (text[i] == '\\' && i + 2 < text.size()) ++i;
    out += text[i];
  }
  return out;
}

/// An arm's (or a factor's) name: letters, digits, '_' and '-' (it is a directory name).
inline bool valid_arm_name(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

/// Keys an arm may not set: the grid every arm shares, the method (the arm's own key), and the
/// comparison's own.
inline bool shared_by_every_arm(const std::string& key) {
  for (const char* k : {"sweep.method", "sweep.thicknesses", "sweep.strain_rates",
                        "sweep.realizations", "sweep.seed"})
    if (key == k) return true;
  return key.rfind("compare.", 0) == 0;
}

/// How an open table of named tables reads (TABLE.NAME.FIELD = "…", TABLE.NAME.set.KEY = value)
/// and how its errors say so.
struct NamedTableGrammar {
  const char* table;                ///< "compare.arms"
  const char* noun;                 ///< "an arm": "an arm is a table", "an arm name has …"
  const char* shape;                ///< what follows TABLE.NAME in the example of a table
  std::vector<std::string> fields;  ///< the string fields, e.g. method, calibration
  const char* field_kind;           ///< what a field holds: "expected FIELD_KIND, got …"
  const char* shared_by;            ///< "KEY is the same for SHARED_BY: set it outside TABLE"
};

/// One named table as given: its string fields and its set.<key> overrides, in order.
struct NamedEntries {
  std::string name;
  std::map<std::string, std::string> fields;
  std::vector<ArmOverride> set;
  std::optional<std::string> field(const std::string& key) const {
    const auto it = fields.find(key);
    return it == fields.end() ? std::nullopt : std::optional<std::string>(it->second);
  }
};

/// The entries of `grammar.table` in `config`, grouped by name in the order first given, each
/// checked: a valid name, a known field holding a string, a set key an arm may set (ConfigError
/// naming the entry's key). The values of the set keys are checked by arm_config.
std::vector<NamedEntries> named_entries(const Config& config, const NamedTableGrammar& grammar);

}  // namespace detail

}  // namespace ringfrag::compare
