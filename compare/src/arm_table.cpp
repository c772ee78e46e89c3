// SPDX-License-Identifier: GPL-3.0-or-later
// The entries of an open table of named tables, grouped and checked (arm_table.hpp).
#include "ringfrag/compare/arm_table.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace ringfrag::compare::detail {

std::vector<NamedEntries> named_entries(const Config& config, const NamedTableGrammar& grammar) {
  const std::string table = grammar.table, noun = grammar.noun;
  std::vector<NamedEntries> given;  // in the order first given
  for (const OpenTableEntry& e : config.open_table(table)) {
    const std::string source = table + "." + e.key;
    const auto dot = e.key.find('.');
    if (dot == std::string::npos)
      throw ConfigError(source, noun + " is a table: " + table + "." + e.key + grammar.shape);
    const std::string name = e.key.substr(0, dot), below = e.key.substr(dot + 1);
    if (!valid_arm_name(name))
      throw ConfigError(source, noun + " name has letters, digits, '_' and '-' only");
    auto it = std::find_if(given.begin(), given.end(),
                           [&](const NamedEntries& g) { return g.name == name; });
    if (it == given.end()) it = given.insert(given.end(), NamedEntries{name, {}, {}});
    if (std::find(grammar.fields.begin(), grammar.fields.end(), below) != grammar.fields.end()) {
      const std::optional<std::string> value = toml_string(e.text);
      if (!value)
        throw ConfigError(source,
                          std::string("expected ") + grammar.field_kind + ", got " + e.text);
      it->fields[below] = *value;
    } else if (below.rfind("set.", 0) == 0 && below.size() > 4) {
      const std::string key = below.substr(4);
      if (shared_by_every_arm(key))
        throw ConfigError(
            source, key + " is the same for " + grammar.shared_by + ": set it outside " + table);
      it->set.push_back({key, e.text, source});
    } else {
      throw ConfigError(source, fmt::format("unknown key of {} ({}, set.<parameter>)", noun,
                                            fmt::join(grammar.fields, ", ")));
    }
  }
  return given;
}

}  // namespace ringfrag::compare::detail
