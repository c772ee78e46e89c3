// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/config.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "ringfrag/common/suggestion.hpp"

namespace ringfrag {

namespace {

/// A value as an error message quotes it: whole when short, else its beginning and its length
/// (a message is one line, whatever was pasted into --set).
std::string quoted(const std::string& text) {
  constexpr std::size_t kLongest = 60;
  if (text.size() <= kLongest) return "\"" + text + "\"";
  return fmt::format("\"{}…\" ({} characters)", text.substr(0, kLongest - 20), text.size());
}

std::string format_real(double v) {
  // Shortest text that reads back to the same double, always with a decimal point or exponent
  // so TOML keeps it a float.
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

/// A bound as a reader takes it in at a glance: 1e12, 1e-9, 1000, 0.5 (not 1000000000000.0).
std::string format_bound(double v) {
  std::string s = fmt::format("{:.6g}", v);
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string exponent = s.substr(e + 1);
  const bool negative = exponent.front() == '-';
  exponent.erase(0, exponent.find_first_not_of("+-0"));
  return s.substr(0, e) + "e" + (negative ? "-" : "") + exponent;
}

std::string format_value(const ParameterValue& value) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return format_real(d); }
    std::string operator()(const std::string& s) const {
      std::string out = "\"";
      for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
      }
      return out + "\"";
    }
    std::string operator()(const std::vector<double>& list) const {
      std::string out = "[";
      for (std::size_t i = 0; i < list.size(); ++i) out += (i ? ", " : "") + format_real(list[i]);
      return out + "]";
    }
  };
  return std::visit(Visitor{}, value);
}

const char* type_name(ParameterType type) {
  switch (type) {
    case ParameterType::boolean:
      return "a boolean (true or false)";
    case ParameterType::integer:
      return "an integer";
    case ParameterType::real:
      return "a number";
    case ParameterType::string:
      return "a string";
    case ParameterType::real_list:
      return "a list of numbers";
  }
  return "?";
}

/// Why `text` is no number a parameter can take ("" when it is one, then in `out`): not a
/// number at all, or one beyond what a double holds (1e400, and 5e-324, below the smallest
/// normal double, are numbers, but not ones the model can compute with).
std::string real_error(const std::string& text, double& out) {
  char* end = nullptr;
  errno = 0;
  out = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) return "expected a number";
  if (errno == ERANGE && std::abs(out) > 1.0)
    return "is a number beyond the range of a double (about 1.8e308)";
  if (errno == ERANGE)  // an underflow: to 0, or to a subnormal double
    return "is a number below the smallest normal double (about 2.2e-308)";
  if (!std::isfinite(out)) return "expected a finite number";
  return "";
}

bool parse_real(const std::string& text, double& out) {
  return real_error(text, out).empty();
}

bool parse_integer(const std::string& text, std::int64_t& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  long long v = std::strtoll(text.c_str(), &end, 10);
  out = v;
  return errno == 0 && end == text.c_str() + text.size();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

/// The TOML text of a --set value whose type nobody declared (an open table's): booleans,
/// numbers and lists of numbers as such (in the form Config writes them), a quoted string as it
/// stands, anything else as a quoted string.
std::string toml_literal(const std::string& text) {
  if (text == "true" || text == "false") return text;
  std::int64_t i = 0;
  if (parse_integer(text, i)) return format_value(i);
  double d = 0;
  if (parse_real(text, d)) return format_value(d);
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') return text;
  if (text.size() >= 2 && text.front() == '[' && text.back() == ']') {
    std::vector<double> list;
    std::stringstream stream(text.substr(1, text.size() - 2));
    std::string item;
    bool numbers = true;
    while (numbers && std::getline(stream, item, ',')) {
      numbers = parse_real(trim(item), d);
      list.push_back(d);
    }
    if (numbers && !list.empty()) return format_value(list);
  }
  return format_value(text);
}

/// A key of an open table as a TOML dotted key: bare components where TOML allows, quoted ones
/// elsewhere.
std::string toml_dotted_key(const std::string& key) {
  std::string out;
  std::stringstream stream(key);
  std::string part;
  while (std::getline(stream, part, '.')) {
    const bool bare = !part.empty() && std::all_of(part.begin(), part.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
    out += (out.empty() ? "" : ".") + (bare ? part : format_value(part));
  }
  return out;
}

std::string closest_key(const ParameterRegistry& registry, const std::string& key) {
  // A declared key with the same last component (a key in the wrong table: beam.density), else
  // the key a typo away (ring.raduis).
  const auto dot = key.rfind('.');
  const std::string leaf = dot == std::string::npos ? key : key.substr(dot + 1);
  // Then a key whose last component is a typo away (beam.densty: material.density), then the
  // keys of the table named (ring.radius: ring.R or ring.thickness).
  const std::string table = dot == std::string::npos ? std::string() : key.substr(0, dot + 1);
  std::vector<std::string> names, leaves, in_table;
  for (const auto& spec : registry.specs()) {
    const auto sdot = spec.name.rfind('.');
    const std::string sleaf = sdot == std::string::npos ? spec.name : spec.name.substr(sdot + 1);
    if (sleaf == leaf) return spec.name;
    names.push_back(spec.name);
    leaves.push_back(sleaf);
    if (!table.empty() && spec.name.rfind(table, 0) == 0) in_table.push_back(spec.name);
  }
  if (std::string hint = closest_name(key, names); !hint.empty()) return hint;
  // (Only a last component that one key has: wave_sped is dem's or fem's.)
  if (const std::string hint = closest_name(leaf, leaves);
      !hint.empty() && std::count(leaves.begin(), leaves.end(), hint) == 1)
    for (std::size_t i = 0; i < leaves.size(); ++i)
      if (leaves[i] == hint) return names[i];
  if (in_table.empty() || in_table.size() > 6) return {};
  std::string list;
  for (std::size_t i = 0; i < in_table.size(); ++i)
    list += (i == 0 ? "" : i + 1 == in_table.size() ? " or " : ", ") + in_table[i];
  return list;
}

}  // namespace

std::string Range::describe() const {
  if (!min && !max) return "";
  const auto bound = [this](double v) {
    return integer ? std::to_string(static_cast<long long>(v)) : format_bound(v);
  };
  std::string s = min ? (min_open ? "(" : "[") + bound(*min) : std::string("(-inf");
  s += ", ";
  s += max ? bound(*max) + (max_open ? ")" : "]") : std::string("inf)");
  return s;
}

bool Range::contains(double v) const {
  if (min && (min_open ? !(v > *min) : !(v >= *min))) return false;
  if (max && (max_open ? !(v < *max) : !(v <= *max))) return false;
  return true;
}

void ParameterRegistry::add(ParameterSpec spec) {
  if (index_.count(spec.name)) throw std::logic_error("parameter declared twice: " + spec.name);
  if (open_table_of(spec.name))
    throw std::logic_error("parameter declared inside an open table: " + spec.name);
  index_[spec.name] = specs_.size();
  specs_.push_back(std::move(spec));
}

void ParameterRegistry::declare_real(const std::string& name, double default_value,
                                     const std::string& unit, const std::string& doc, Range range) {
  add({name, ParameterType::real, default_value, unit, doc, range, {}});
}
void ParameterRegistry::declare_integer(const std::string& name, std::int64_t default_value,
                                        const std::string& unit, const std::string& doc,
                                        Range range) {
  range.integer = true;
  add({name, ParameterType::integer, default_value, unit, doc, range, {}});
}
void ParameterRegistry::declare_boolean(const std::string& name, bool default_value,
                                        const std::string& doc) {
  add({name, ParameterType::boolean, default_value, "", doc, {}, {}});
}
void ParameterRegistry::declare_string(const std::string& name, const std::string& default_value,
                                       const std::string& doc, std::vector<std::string> choices) {
  add({name, ParameterType::string, default_value, "", doc, {}, std::move(choices)});
}
void ParameterRegistry::declare_real_list(const std::string& name,
                                          std::vector<double> default_value,
                                          const std::string& unit, const std::string& doc,
                                          Range range) {
  add({name, ParameterType::real_list, std::move(default_value), unit, doc, range, {}});
}

void ParameterRegistry::declare_constraint(std::function<void(const Config&)> check) {
  constraints_.push_back(std::move(check));
}

void ParameterRegistry::declare_open_table(const std::string& prefix, const std::string& doc) {
  for (const OpenTableSpec& t : open_tables_)
    if (t.prefix == prefix) throw std::logic_error("open table declared twice: " + prefix);
  for (const ParameterSpec& spec : specs_)
    if (spec.name.rfind(prefix + ".", 0) == 0)
      throw std::logic_error("parameter declared inside an open table: " + spec.name);
  open_tables_.push_back({prefix, doc});
}

const OpenTableSpec* ParameterRegistry::open_table_of(const std::string& key) const {
  for (const OpenTableSpec& t : open_tables_)
    if (key.size() > t.prefix.size() + 1 && key.rfind(t.prefix + ".", 0) == 0) return &t;
  return nullptr;
}

const ParameterSpec* ParameterRegistry::find(const std::string& name) const {
  auto it = index_.find(name);
  return it == index_.end() ? nullptr : &specs_[it->second];
}

Config::Config(const ParameterRegistry& registry) : registry_(&registry) {
  for (const auto& spec : registry.specs()) values_[spec.name] = spec.default_value;
}

void Config::set_open(const OpenTableSpec& table, const std::string& key, std::string text) {
  const std::string below = key.substr(table.prefix.size() + 1);
  std::vector<OpenTableEntry>& entries = open_values_[table.prefix];
  for (OpenTableEntry& e : entries)
    if (e.key == below) {
      e.text = std::move(text);
      return;
    }
  entries.push_back({below, std::move(text)});
}

namespace {
void require_open_table(const ParameterRegistry& registry, const std::string& prefix) {
  for (const OpenTableSpec& t : registry.open_tables())
    if (t.prefix == prefix) return;
  throw std::logic_error("open table not declared: " + prefix);
}
}  // namespace

std::vector<OpenTableEntry> Config::open_table(const std::string& prefix) const {
  require_open_table(*registry_, prefix);
  const auto it = open_values_.find(prefix);
  return it == open_values_.end() ? std::vector<OpenTableEntry>{} : it->second;
}

void Config::clear_open_table(const std::string& prefix) {
  require_open_table(*registry_, prefix);
  open_values_.erase(prefix);
}

void Config::set(const std::string& key, ParameterValue value) {
  if (const OpenTableSpec* table = registry_->open_table_of(key))
    return set_open(*table, key, format_value(value));
  const ParameterSpec* spec = registry_->find(key);
  if (!spec) {
    const std::string hint = closest_key(*registry_, key);
    throw ConfigError(
        key,
        "unknown parameter" + (hint.empty() ? std::string(" (ringfrag config --defaults lists all)")
                                            : " (did you mean " + hint + "?)"));
  }
  // Accept an integer where a real is declared.
  if (spec->type == ParameterType::real && std::holds_alternative<std::int64_t>(value))
    value = static_cast<double>(std::get<std::int64_t>(value));
  if (spec->type == ParameterType::real_list && std::holds_alternative<double>(value))
    value = std::vector<double>{std::get<double>(value)};
  const bool type_ok =
      (spec->type == ParameterType::boolean && std::holds_alternative<bool>(value)) ||
      (spec->type == ParameterType::integer && std::holds_alternative<std::int64_t>(value)) ||
      (spec->type == ParameterType::real && std::holds_alternative<double>(value)) ||
      (spec->type == ParameterType::string && std::holds_alternative<std::string>(value)) ||
      (spec->type == ParameterType::real_list &&
       std::holds_alternative<std::vector<double>>(value));
  if (!type_ok)
    throw ConfigError(
        key, std::string("expected ") + type_name(spec->type) + ", got " + format_value(value));
  auto check_range = [&](double v) {
    if (!spec->range.contains(v))
      throw ConfigError(key, "value " + format_value(value) + " is outside the allowed range " +
                                 spec->range.describe());
  };
  if (spec->type == ParameterType::real) check_range(std::get<double>(value));
  if (spec->type == ParameterType::integer)
    check_range(static_cast<double>(std::get<std::int64_t>(value)));
  if (spec->type == ParameterType::real_list) {
    const auto& list = std::get<std::vector<double>>(value);
    // Only a list declared empty by default (an optional list, e.g. sweep.keep_states) may be.
    if (list.empty() && !std::get<std::vector<double>>(spec->default_value).empty())
      throw ConfigError(key, "the list must not be empty");
    for (double v : list) check_range(v);
  }
  if (spec->type == ParameterType::string && !spec->choices.empty()) {
    const auto& s = std::get<std::string>(value);
    bool found = false;
    std::string allowed;
    for (const auto& c : spec->choices) {
      found = found || c == s;
      allowed += (allowed.empty() ? "" : " | ") + c;
    }
    if (!found) throw ConfigError(key, "value " + quoted(s) + " is not one of " + allowed);
  }
  values_[key] = std::move(value);
}

void Config::set_from_string(const std::string& key, const std::string& raw) {
  if (const OpenTableSpec* table = registry_->open_table_of(key))
    return set_open(*table, key, toml_literal(trim(raw)));
  const ParameterSpec* spec = registry_->find(key);
  if (!spec) {
    set(key, raw);  // reports the unknown key
    return;
  }
  const std::string text = trim(raw);
  switch (spec->type) {
    case ParameterType::boolean:
      if (text == "true" || text == "false") return set(key, text == "true");
      throw ConfigError(key, "expected a boolean (true or false), got " + quoted(text));
    case ParameterType::integer: {
      std::int64_t v = 0;
      if (parse_integer(text, v)) return set(key, v);
      throw ConfigError(key, "expected an integer, got " + quoted(text));
    }
    case ParameterType::real: {
      double v = 0;
      const std::string error = real_error(text, v);
      if (error.empty()) return set(key, v);
      throw ConfigError(key, error.rfind("expected", 0) == 0 ? error + ", got " + quoted(text)
                                                             : quoted(text) + " " + error);
    }
    case ParameterType::string: {
      std::string s = text;
      if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
      return set(key, s);
    }
    case ParameterType::real_list: {
      std::string s = text;
      if (s.size() >= 2 && s.front() == '[' && s.back() == ']') s = s.substr(1, s.size() - 2);
      std::vector<double> list;
      std::stringstream stream(s);
      std::string item;
      while (std::getline(stream, item, ',')) {
        double v = 0;
        if (!parse_real(trim(item), v))
          throw ConfigError(key, "expected a list of numbers like [0.1, 0.2], got " + quoted(text));
        list.push_back(v);
      }
      return set(key, list);
    }
  }
}

const ParameterValue& Config::value(const std::string& key, ParameterType type) const {
  const ParameterSpec* spec = registry_->find(key);
  if (!spec || spec->type != type)
    throw std::logic_error("parameter not declared with this type: " + key);
  return values_.at(key);
}

double Config::real(const std::string& key) const {
  return std::get<double>(value(key, ParameterType::real));
}
std::int64_t Config::integer(const std::string& key) const {
  return std::get<std::int64_t>(value(key, ParameterType::integer));
}
bool Config::boolean(const std::string& key) const {
  return std::get<bool>(value(key, ParameterType::boolean));
}
const std::string& Config::string(const std::string& key) const {
  return std::get<std::string>(value(key, ParameterType::string));
}
const std::vector<double>& Config::real_list(const std::string& key) const {
  return std::get<std::vector<double>>(value(key, ParameterType::real_list));
}

std::string Config::value_text(const std::string& key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("parameter not declared: " + key);
  return format_value(it->second);
}

std::string Config::to_toml(bool with_docs) const {
  std::string out;
  std::string table;
  // One TOML table per section, in the order the sections were first declared (keys of one
  // section may be declared by different modules, e.g. run.* by common/ and the DEM).
  const auto table_of = [](const std::string& name) {
    const auto dot = name.rfind('.');
    return dot == std::string::npos ? std::string() : name.substr(0, dot);
  };
  std::vector<std::string> table_order;
  for (const auto& spec : registry_->specs())
    if (std::find(table_order.begin(), table_order.end(), table_of(spec.name)) == table_order.end())
      table_order.push_back(table_of(spec.name));
  std::vector<const ParameterSpec*> ordered;
  for (const auto& t : table_order)
    for (const auto& spec : registry_->specs())
      if (table_of(spec.name) == t) ordered.push_back(&spec);
  for (const ParameterSpec* spec_pointer : ordered) {
    const ParameterSpec& spec = *spec_pointer;
    const auto dot = spec.name.rfind('.');
    const std::string spec_table = dot == std::string::npos ? "" : spec.name.substr(0, dot);
    const std::string leaf = dot == std::string::npos ? spec.name : spec.name.substr(dot + 1);
    if (spec_table != table) {
      out += "\n[" + spec_table + "]\n";
      table = spec_table;
    }
    if (with_docs) {
      std::string line = "# " + spec.doc;
      if (!spec.unit.empty()) line += " [" + spec.unit + "]";
      if (!spec.range.describe().empty()) line += "; range " + spec.range.describe();
      if (!spec.choices.empty()) {
        std::string allowed;
        for (const auto& c : spec.choices) allowed += (allowed.empty() ? "" : " | ") + c;
        line += "; one of " + allowed;
      }
      out += line + "\n";
    }
    out += leaf + " = " + format_value(values_.at(spec.name)) + "\n";
  }
  for (const OpenTableSpec& t : registry_->open_tables()) {
    const auto it = open_values_.find(t.prefix);
    const bool empty = it == open_values_.end() || it->second.empty();
    if (empty) {
      if (with_docs) out += "\n# [" + t.prefix + "]: " + t.doc + "\n";
      continue;
    }
    out += "\n[" + t.prefix + "]\n";
    if (with_docs) out += "# " + t.doc + "\n";
    for (const OpenTableEntry& e : it->second)
      out += toml_dotted_key(e.key) + " = " + e.text + "\n";
  }
  return out;
}

namespace {

void apply_toml_table(Config& config, const toml::table& table, const std::string& prefix,
                      const std::string& file) {
  // In the order of the file (a toml::table iterates its keys sorted): the entries of an open
  // table keep the order they were written in (the first arm of compare.arms is the reference).
  std::vector<std::pair<std::string_view, const toml::node*>> in_file_order;
  for (const auto& [k, node] : table) in_file_order.emplace_back(k.str(), &node);
  std::stable_sort(in_file_order.begin(), in_file_order.end(), [](const auto& a, const auto& b) {
    const toml::source_position pa = a.second->source().begin, pb = b.second->source().begin;
    return pa.line != pb.line ? pa.line < pb.line : pa.column < pb.column;
  });
  for (const auto& [k, node_pointer] : in_file_order) {
    const toml::node& node = *node_pointer;
    const std::string key = prefix.empty() ? std::string(k) : prefix + "." + std::string(k);
    if (const auto* sub = node.as_table()) {
      apply_toml_table(config, *sub, key, file);
    } else if (const auto* array = node.as_array()) {
      std::vector<double> list;
      for (const auto& item : *array) {
        if (auto v = item.value<double>())
          list.push_back(*v);
        else
          throw ConfigError(key, "expected a list of numbers in " + file);
      }
      config.set(key, list);
    } else if (auto b = node.value_exact<bool>()) {
      config.set(key, *b);
    } else if (auto i = node.value_exact<std::int64_t>()) {
      config.set(key, *i);
    } else if (auto d = node.value_exact<double>()) {
      config.set(key, *d);
    } else if (auto s = node.value_exact<std::string>()) {
      config.set(key, *s);
    } else {
      throw ConfigError(key, "unsupported value type in " + file);
    }
  }
}

}  // namespace

Config load_config(const ParameterRegistry& registry, const std::optional<std::string>& file,
                   const std::vector<std::string>& overrides) {
  Config config(registry);
  if (file) {
    // A directory opens as a stream on Linux and reads as empty: it would run the defaults.
    std::error_code status;
    if (std::filesystem::is_directory(*file, status))
      throw ConfigError(*file, "is a directory, not a configuration file");
    std::ifstream stream(*file);
    if (!stream) throw ConfigError(*file, "cannot read the configuration file");
    std::stringstream buffer;
    buffer << stream.rdbuf();
    toml::table table;
    try {
      table = toml::parse(buffer.str(), *file);
    } catch (const toml::parse_error& error) {
      throw ConfigError(*file, fmt::format("TOML parse error at line {}, column {}: {}",
                                           error.source().begin.line, error.source().begin.column,
                                           error.description()));
    }
    apply_toml_table(config, table, "", *file);
  }
  for (const auto& item : overrides) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError(item.empty() ? "--set" : item, "expected --set key=value");
    config.set_from_string(trim(item.substr(0, eq)), item.substr(eq + 1));
  }
  for (const auto& check : registry.constraints()) check(config);
  return config;
}

}  // namespace ringfrag
