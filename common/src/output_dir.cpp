// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/output_dir.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "ringfrag/common/config.hpp"

namespace ringfrag {

void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw ConfigError("--out", "cannot create the output directory '" + dir + "'" +
                                   (ec ? ": " + ec.message() : std::string()));
}

AtomicFile::AtomicFile(std::string final_path)
    : final_(std::move(final_path)), temporary_(final_ + ".tmp") {}

AtomicFile::~AtomicFile() {
  if (!committed_) std::remove(temporary_.c_str());
}

void AtomicFile::commit() {
  std::error_code ec;
  std::filesystem::rename(temporary_, final_, ec);
  if (ec) throw std::runtime_error("cannot move " + temporary_ + " into place: " + ec.message());
  committed_ = true;
}

void write_text_file(const std::string& path, const std::string& text) {
  AtomicFile file(path);
  {
    std::ofstream out(file.temporary_path());
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + path);
  }
  file.commit();
}

void write_json_file(const std::string& path, const nlohmann::json& document) {
  write_text_file(path, document.dump(2) + "\n");
}

namespace {

std::filesystem::path cache_file() {
  if (const char* dir = std::getenv("RINGFRAG_CACHE_DIR"))
    return std::filesystem::path(dir) / "wave_speed.json";
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"))
    return std::filesystem::path(xdg) / "ringfrag/wave_speed.json";
  if (const char* home = std::getenv("HOME"))
    return std::filesystem::path(home) / ".cache/ringfrag/wave_speed.json";
  return {};
}

}  // namespace

double cached_value(const std::string& key, const std::function<double()>& measure,
                    bool* from_cache) {
  const auto path = cache_file();
  nlohmann::json cache = nlohmann::json::object();
  if (!path.empty()) {
    std::ifstream in(path);
    if (in) {
      try {
        in >> cache;
      } catch (const std::exception&) {
        cache = nlohmann::json::object();  // unreadable cache: measure again and rewrite it
      }
    }
    if (cache.is_object() && cache.contains(key) && cache[key].is_number()) {
      if (from_cache) *from_cache = true;
      return cache[key].get<double>();
    }
  }
  const double v = measure();
  if (from_cache) *from_cache = false;
  if (!path.empty()) {
    try {
      std::filesystem::create_directories(path.parent_path());
      if (!cache.is_object()) cache = nlohmann::json::object();
      cache[key] = v;
      write_json_file(path.string(), cache);
    } catch (const std::exception&) {
      // A read-only home is no reason to fail a run: the value is simply measured next time.
    }
  }
  return v;
}

}  // namespace ringfrag
