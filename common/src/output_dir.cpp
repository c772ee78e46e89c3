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

std::filesystem::path cache_file(const std::string& name) {
  if (const char* dir = std::getenv("RINGFRAG_CACHE_DIR")) return std::filesystem::path(dir) / name;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"))
    return std::filesystem::path(xdg) / "ringfrag" / name;
  if (const char* home = std::getenv("HOME"))
    return std::filesystem::path(home) / ".cache/ringfrag" / name;
  return {};
}

}  // namespace

void store_cached_document(const std::string& file, const std::string& key,
                           const nlohmann::json& document) {
  const auto path = cache_file(file);
  if (path.empty()) return;
  try {
    std::filesystem::create_directories(path.parent_path());
    std::ifstream in(path);
    nlohmann::json cache = nlohmann::json::object();
    if (in) {
      try {
        in >> cache;
      } catch (const std::exception&) {
        cache = nlohmann::json::object();  // unreadable: rewritten
      }
    }
    if (!cache.is_object()) cache = nlohmann::json::object();
    cache[key] = document;
    write_json_file(path.string(), cache);
  } catch (const std::exception&) {
    // A read-only home is no reason to fail a run: the value is simply measured next time.
  }
}

nlohmann::json cached_document(const std::string& file, const std::string& key,
                               const std::function<nlohmann::json()>& measure, bool* from_cache) {
  const auto path = cache_file(file);
  if (!path.empty()) {
    std::ifstream in(path);
    nlohmann::json cache;
    try {
      if (in) in >> cache;
    } catch (const std::exception&) {
      cache = nullptr;  // unreadable cache: measure again and rewrite it
    }
    if (cache.is_object() && cache.contains(key)) {
      if (from_cache) *from_cache = true;
      return cache[key];
    }
  }
  const nlohmann::json v = measure();
  if (from_cache) *from_cache = false;
  store_cached_document(file, key, v);
  return v;
}

double cached_value(const std::string& key, const std::function<double()>& measure,
                    bool* from_cache) {
  bool cached = false;
  const nlohmann::json v = cached_document(
      "wave_speed.json", key, [&] { return nlohmann::json(measure()); }, &cached);
  if (v.is_number()) {
    if (from_cache) *from_cache = cached;
    return v.get<double>();
  }
  // A malformed entry: measure again (and do not keep the bad one).
  if (from_cache) *from_cache = false;
  return measure();
}

}  // namespace ringfrag
