// SPDX-License-Identifier: GPL-3.0-or-later
// One default, one place: a parameter struct lists each of its fields once, with key, unit, doc
// and range, in a member template
//
//   template <class Binder> void bind(Binder& b) {
//     b.real("beam.eps_th", eps_th, "1", "axial strain threshold of the breaking rule", positive);
//   }
//
// next to the field's default initialiser. declare_parameters<P>() registers every field with the
// value of a default-constructed P as its default; read_parameters<P>() reads every field from a
// resolved Config. (The same idea as deal.II's ParameterAcceptor::add_parameter and Akantu's
// registerParam: the declaration is bound to the variable, so the default cannot be written twice.)
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "ringfrag/common/config.hpp"

namespace ringfrag {

/// Registers each bound field, with its current value as the default.
class ParameterDeclarer {
 public:
  explicit ParameterDeclarer(ParameterRegistry& registry) : registry_(registry) {}

  void real(const std::string& key, const double& field, const std::string& unit,
            const std::string& doc, Range range = {}) {
    registry_.declare_real(key, field, unit, doc, range);
  }
  template <class Int>
  void integer(const std::string& key, const Int& field, const std::string& unit,
               const std::string& doc, Range range = {}) {
    static_assert(std::is_integral_v<Int>, "integer parameters bind integral fields");
    registry_.declare_integer(key, static_cast<std::int64_t>(field), unit, doc, range);
  }
  void boolean(const std::string& key, const bool& field, const std::string& doc) {
    registry_.declare_boolean(key, field, doc);
  }
  void string(const std::string& key, const std::string& field, const std::string& doc,
              std::vector<std::string> choices = {}) {
    registry_.declare_string(key, field, doc, std::move(choices));
  }
  void real_list(const std::string& key, const std::vector<double>& field, const std::string& unit,
                 const std::string& doc, Range range = {}) {
    registry_.declare_real_list(key, field, unit, doc, range);
  }
  /// An enumeration stored as one of `names` (value, name) in the configuration.
  template <class Enum>
  void choice(const std::string& key, const Enum& field, const std::string& doc,
              const std::vector<std::pair<Enum, std::string>>& names) {
    std::vector<std::string> choices;
    std::string default_name;
    for (const auto& [value, name] : names) {
      choices.push_back(name);
      if (value == field) default_name = name;
    }
    registry_.declare_string(key, default_name, doc, std::move(choices));
  }
  /// A field read from a key that another group declares (e.g. material.density): nothing to
  /// declare.
  void shared_real(const std::string&, const double&) {}

 private:
  ParameterRegistry& registry_;
};

/// Reads each bound field from a resolved configuration.
class ParameterReader {
 public:
  explicit ParameterReader(const Config& config) : config_(config) {}

  void real(const std::string& key, double& field, const std::string&, const std::string&,
            Range = {}) {
    field = config_.real(key);
  }
  template <class Int>
  void integer(const std::string& key, Int& field, const std::string&, const std::string&,
               Range = {}) {
    field = static_cast<Int>(config_.integer(key));
  }
  void boolean(const std::string& key, bool& field, const std::string&) {
    field = config_.boolean(key);
  }
  void string(const std::string& key, std::string& field, const std::string&,
              const std::vector<std::string>& = {}) {
    field = config_.string(key);
  }
  void real_list(const std::string& key, std::vector<double>& field, const std::string&,
                 const std::string&, Range = {}) {
    field = config_.real_list(key);
  }
  template <class Enum>
  void choice(const std::string& key, Enum& field, const std::string&,
              const std::vector<std::pair<Enum, std::string>>& names) {
    const std::string& text = config_.string(key);
    for (const auto& [value, name] : names)
      if (name == text) field = value;
  }
  void shared_real(const std::string& key, double& field) { field = config_.real(key); }

 private:
  const Config& config_;
};

/// Declares every parameter `defaults` binds, with its member values as the defaults (for a P
/// whose defaults depend on the program, e.g. the choices of a key).
template <class P>
void declare_parameters(ParameterRegistry& registry, P defaults) {
  ParameterDeclarer declarer(registry);
  defaults.bind(declarer);
}

/// Declares every parameter P binds, with P's default member values as the defaults.
template <class P>
void declare_parameters(ParameterRegistry& registry) {
  declare_parameters(registry, P{});
}

/// P with every bound field read from `config` (checks across fields stay with P's own reader).
template <class P>
P read_parameters(const Config& config) {
  P parameters;
  ParameterReader reader(config);
  parameters.bind(reader);
  return parameters;
}

}  // namespace ringfrag
