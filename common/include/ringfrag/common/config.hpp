// SPDX-License-Identifier: GPL-3.0-or-later
// Parameters are declared once (name, type, default, unit, range, one-line doc) in a
// ParameterRegistry; a Config is a fully resolved set of values for every declared parameter,
// built from the defaults, an optional TOML file and `--set key=value` overrides.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "ringfrag/common/errors.hpp"

namespace ringfrag {

enum class ParameterType { boolean, integer, real, string, real_list };

using ParameterValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;

/// Closed or open bounds on a number (or on every entry of a real list).
struct Range {
  std::optional<double> min;
  std::optional<double> max;
  bool min_open = false;
  bool max_open = false;
  bool integer = false;          ///< the bounds of an integer parameter (set by declare_integer)
  std::string describe() const;  ///< e.g. "(0, 1]", "[0, 1024]" for an integer
  bool contains(double v) const;
};

/// The range of a parameter that sets a scale of the material in the units of the model (l0, ρ,
/// E): twelve decades either way of the unit, so that no product of a few of them overflows or
/// underflows a double (1e300 is refused naming the key, not by a solver on the way); `zero`
/// lets 0 in (e.g. "0 = measured").
inline Range material_scale(bool zero = false) {
  return Range{zero ? 0.0 : 1e-12, 1e12, false, false};
}

/// The range of a normalised loading rate ε̇R/v_e: at most 1000, and at least 1e-9. Below that
/// the initial kinetic energy (∝ rate²) falls to the round-off of the elastic energy, where no
/// energy check can tell a growing energy from noise, and the ring would need some 10⁶ R/v_e
/// to break; the committed campaigns run rates from 0.001 to 23.
inline Range normalised_rate_range() {
  return Range{1e-9, 1000.0, false, false};
}

class Config;

struct ParameterSpec {
  std::string name;  ///< dotted key, e.g. "ring.R"
  ParameterType type = ParameterType::real;
  ParameterValue default_value;
  std::string unit;  ///< e.g. "l0", "1" for dimensionless, "" for none
  std::string doc;   ///< one line
  Range range;
  std::vector<std::string> choices;  ///< allowed values of a string parameter (empty: any)
};

/// A table whose keys the user names (e.g. compare.arms: the arms of a comparison and their
/// overrides), declared by its owner, who reads and checks its entries (Config::open_table).
struct OpenTableSpec {
  std::string prefix;  ///< e.g. "compare.arms": every key "compare.arms.…" belongs to it
  std::string doc;     ///< one line, printed by `config --defaults`
};

class ParameterRegistry {
 public:
  void declare_real(const std::string& name, double default_value, const std::string& unit,
                    const std::string& doc, Range range = {});
  void declare_integer(const std::string& name, std::int64_t default_value, const std::string& unit,
                       const std::string& doc, Range range = {});
  void declare_boolean(const std::string& name, bool default_value, const std::string& doc);
  void declare_string(const std::string& name, const std::string& default_value,
                      const std::string& doc, std::vector<std::string> choices = {});
  /// A list may be set empty only when its default is empty (an optional list).
  void declare_real_list(const std::string& name, std::vector<double> default_value,
                         const std::string& unit, const std::string& doc, Range range = {});

  /// Declares the open table `prefix`: any key below it is accepted as it stands, kept as TOML
  /// text in the order given, and left to the owner to check. Throws std::logic_error when a
  /// parameter lies below the prefix or the table is declared twice.
  void declare_open_table(const std::string& prefix, const std::string& doc);

  /// A rule between keys (run.t_min ≤ run.t_max, …), checked by load_config once the file and
  /// every --set are applied, before any work: `check` throws ConfigError naming the key.
  void declare_constraint(std::function<void(const Config&)> check);
  const std::vector<std::function<void(const Config&)>>& constraints() const {
    return constraints_;
  }

  const ParameterSpec* find(const std::string& name) const;
  /// In declaration order.
  const std::vector<ParameterSpec>& specs() const { return specs_; }
  /// The open table that `key` lies below, or nullptr.
  const OpenTableSpec* open_table_of(const std::string& key) const;
  const std::vector<OpenTableSpec>& open_tables() const { return open_tables_; }

 private:
  void add(ParameterSpec spec);
  std::vector<ParameterSpec> specs_;
  std::map<std::string, std::size_t> index_;
  std::vector<OpenTableSpec> open_tables_;
  std::vector<std::function<void(const Config&)>> constraints_;
};

/// One entry of an open table: its key below the table's prefix (e.g. "fem.set.cohesive.sigma_c"
/// of compare.arms) and its value as TOML text (e.g. "0.03", "\"fem\"", "[0.1, 0.2]").
struct OpenTableEntry {
  std::string key;
  std::string text;
};

class Config {
 public:
  explicit Config(const ParameterRegistry& registry);  ///< all defaults

  /// Sets `key` from a TOML-like text value ("1.5", "true", "poisson", "[0.1, 0.2]"). A key of
  /// an open table is kept as the TOML text of the value (a bare word becomes a quoted string).
  void set_from_string(const std::string& key, const std::string& text);
  /// Sets `key` to a typed value after checking type and range (a key of an open table: kept
  /// as its TOML text, unchecked).
  void set(const std::string& key, ParameterValue value);

  /// The entries of the open table `prefix` in the order they were first given (file, then
  /// --set); a key given again keeps its place and takes the later value. Throws
  /// std::logic_error when no such table is declared.
  std::vector<OpenTableEntry> open_table(const std::string& prefix) const;
  /// Drops every entry of the open table `prefix` (e.g. a configuration derived for one arm
  /// keeps no arms). Throws std::logic_error when no such table is declared.
  void clear_open_table(const std::string& prefix);

  double real(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  const std::vector<double>& real_list(const std::string& key) const;

  /// Every parameter as a TOML document, grouped in tables, each preceded by its doc line
  /// (unit, range, default) when `with_docs` is set; then every open table with entries (and,
  /// with docs, the doc line of each).
  std::string to_toml(bool with_docs) const;

  /// The value of `key` as TOML text (e.g. "0.1", "\"poisson\"", "[1.0, 2.0]").
  std::string value_text(const std::string& key) const;

  const ParameterRegistry& registry() const { return *registry_; }

 private:
  const ParameterValue& value(const std::string& key, ParameterType type) const;
  const ParameterRegistry* registry_;
  std::map<std::string, ParameterValue> values_;
  std::map<std::string, std::vector<OpenTableEntry>> open_values_;  ///< by table prefix
  void set_open(const OpenTableSpec& table, const std::string& key, std::string text);
};

/// Defaults, then the TOML file (if given), then each "key=value" override in order.
/// Throws ConfigError for an unreadable file, a parse error, an unknown key, a wrong type or
/// a value out of range.
Config load_config(const ParameterRegistry& registry, const std::optional<std::string>& file,
                   const std::vector<std::string>& overrides);

}  // namespace ringfrag
