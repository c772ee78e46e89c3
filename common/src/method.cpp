// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/method.hpp"

#include <algorithm>
#include <stdexcept>

namespace ringfrag {

std::function<Config(const Config&)> measure_once(const std::string& key,
                                                  std::function<double(const Config&)> measure) {
  return [key, measure = std::move(measure)](const Config& campaign) {
    Config config = campaign;
    if (config.real(key) == 0.0) config.set(key, measure(config));
    return config;
  };
}

std::function<Config(const Config&, double)> scale_parameter(const std::string& key) {
  return [key](const Config& run, double factor) {
    Config config = run;
    config.set(key, config.real(key) * factor);
    return config;
  };
}

void MethodRegistry::add(Method method) {
  if (contains(method.name)) throw std::logic_error("method registered twice: " + method.name);
  methods_.push_back(std::move(method));
}

bool MethodRegistry::contains(const std::string& name) const {
  for (const Method& m : methods_)
    if (m.name == name) return true;
  return false;
}

const Method& MethodRegistry::find(const std::string& name, const std::string& key) const {
  for (const Method& m : methods_)
    if (m.name == name) return m;
  std::string known;
  for (const Method& m : methods_) known += (known.empty() ? "" : ", ") + m.name;
  throw ConfigError(key, "unknown method '" + name + "' (this build has: " + known + ")");
}

std::vector<std::string> MethodRegistry::names() const {
  std::vector<std::string> names;
  for (const Method& m : methods_) names.push_back(m.name);
  return names;
}

std::vector<std::string> MethodRegistry::output_files() const {
  std::vector<std::string> files;
  for (const Method& m : methods_)
    for (const std::string& f : m.output_files)
      if (std::find(files.begin(), files.end(), f) == files.end()) files.push_back(f);
  return files;
}

}  // namespace ringfrag
