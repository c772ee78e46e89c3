// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/plugin.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <map>
#include <mutex>
#include <stdexcept>

namespace ringfrag {

std::string library_directory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&plugin_path), &info) == 0 || !info.dli_fname)
    throw std::runtime_error("cannot find the directory of libringfrag-common.so");
  const std::string file = info.dli_fname;
  const auto slash = file.rfind('/');
  return slash == std::string::npos ? std::string(".") : file.substr(0, slash);
}

std::string plugin_path(const std::string& name) {
  return library_directory() + "/libringfrag-" + name + ".so";
}

void* plugin_symbol(const std::string& name, const char* symbol) {
  static std::mutex mutex;
  static std::map<std::string, void*> opened;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = opened.find(name);
  if (it == opened.end()) {
    const std::string file = plugin_path(name);
    void* handle = dlopen(file.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      throw std::runtime_error(fmt::format("cannot load the {} part of ringfrag ({}): {}", name,
                                           file, why ? why : "unknown reason"));
    }
    it = opened.emplace(name, handle).first;
  }
  dlerror();
  void* address = dlsym(it->second, symbol);
  if (!address)
    throw std::runtime_error(fmt::format("{} has no {}: it is not a ringfrag {} plugin",
                                         plugin_path(name), symbol, name));
  return address;
}

namespace detail {

void plugin_version_mismatch(const std::string& name, int found, int expected) {
  throw std::runtime_error(
      fmt::format("{} is of another ringfrag build (interface {}, this program expects {}): "
                  "install the two from one build",
                  plugin_path(name), found, expected));
}

}  // namespace detail

}  // namespace ringfrag
