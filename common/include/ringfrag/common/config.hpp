// SPDX-License-Identifier: GPL-3.0-or-later
// Parameters are declared once (name, type, default, unit, range, one-line doc) in a
// ParameterRegistry; a Config is a fully resolved set of values for every declared parameter,
// built from the defaults, an optional TOML file and `--set key=value` overrides.
#pragma once

#include <cstdint>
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
  std::string describe() const;  ///< e.g. "(0, 1]"
  bool contains(double v) const;
};

struct ParameterSpec {
  std::string name;  ///< dotted key, e.g. "ring.R"
  ParameterType type = ParameterType::real;
  ParameterValue default_value;
  std::string unit;  ///< e.g. "l0", "1" for dimensionless, "" for none
  std::string doc;   ///< one line
  Range range;
  std::vector<std::string> choices;  ///< allowed values of a string parameter (empty: any)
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
  void declare_real_list(const std::string& name, std::vector<double> default_value,
                         const std::string& unit, const std::string& doc, Range range = {});

  const ParameterSpec* find(const std::string& name) const;
  /// In declaration order.
  const std::vector<ParameterSpec>& specs() const { return specs_; }

 private:
  void add(ParameterSpec spec);
  std::vector<ParameterSpec> specs_;
  std::map<std::string, std::size_t> index_;
};

class Config {
 public:
  explicit Config(const ParameterRegistry& registry);  ///< all defaults

  /// Sets `key` from a TOML-like text value ("1.5", "true", "poisson", "[0.1, 0.2]").
  void set_from_string(const std::string& key, const std::string& text);
  /// Sets `key` to a typed value after checking type and range.
  void set(const std::string& key, ParameterValue value);

  double real(const std::string& key) const;
  std::int64_t integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  const std::vector<double>& real_list(const std::string& key) const;

  /// Every parameter as a TOML document, grouped in tables, each preceded by its doc line
  /// (unit, range, default) when `with_docs` is set.
  std::string to_toml(bool with_docs) const;

  /// The value of `key` as TOML text (e.g. "0.1", "\"poisson\"", "[1.0, 2.0]").
  std::string value_text(const std::string& key) const;

  const ParameterRegistry& registry() const { return *registry_; }

 private:
  const ParameterValue& value(const std::string& key, ParameterType type) const;
  const ParameterRegistry* registry_;
  std::map<std::string, ParameterValue> values_;
};

/// Defaults, then the TOML file (if given), then each "key=value" override in order.
/// Throws ConfigError for an unreadable file, a parse error, an unknown key, a wrong type or
/// a value out of range.
Config load_config(const ParameterRegistry& registry, const std::optional<std::string>& file,
                   const std::vector<std::string>& overrides);

}  // namespace ringfrag
