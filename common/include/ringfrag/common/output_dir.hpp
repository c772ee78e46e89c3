// SPDX-License-Identifier: GPL-3.0-or-later
// Results are written so that an interrupted run never leaves a corrupt file: each file is
// written to "<name>.tmp" and renamed into place only when complete (rename is atomic on POSIX).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace ringfrag {

/// Creates `dir` (and parents) if needed; throws ConfigError("--out", ...) if impossible.
void prepare_output_dir(const std::string& dir);

/// A file that appears under its final name only on commit(); otherwise its temporary is
/// removed when the object dies.
class AtomicFile {
 public:
  explicit AtomicFile(std::string final_path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const std::string& temporary_path() const { return temporary_; }
  const std::string& final_path() const { return final_; }
  void commit();

 private:
  std::string final_;
  std::string temporary_;
  bool committed_ = false;
};

/// Writes a text file atomically.
void write_text_file(const std::string& path, const std::string& text);
/// Writes a JSON document (indented) atomically.
void write_json_file(const std::string& path, const nlohmann::json& document);

/// A measured number (such as a wave speed) kept in a small JSON cache under `key`:
/// $RINGFRAG_CACHE_DIR/wave_speed.json, else $XDG_CACHE_HOME/ringfrag/, else ~/.cache/ringfrag/.
/// Returns the cached value, or calls `measure` and stores its result. An unreadable cache is
/// measured again and rewritten; one that cannot be written is silently skipped (the value is
/// then measured next time). *from_cache tells which happened.
double cached_value(const std::string& key, const std::function<double()>& measure,
                    bool* from_cache = nullptr);

/// The same for a JSON document under `key` in the cache file `file` (e.g. calibration.json):
/// cached_value is this with file wave_speed.json and a number.
nlohmann::json cached_document(const std::string& file, const std::string& key,
                               const std::function<nlohmann::json()>& measure,
                               bool* from_cache = nullptr);
/// Puts `document` under `key` into the cache file `file` (replacing an entry there).
void store_cached_document(const std::string& file, const std::string& key,
                           const nlohmann::json& document);

}  // namespace ringfrag
