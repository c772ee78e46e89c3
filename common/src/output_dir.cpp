// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/output_dir.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <system_error>

#include "ringfrag/common/checksum.hpp"
#include "ringfrag/common/config.hpp"
#include "ringfrag/common/interruption.hpp"

namespace ringfrag {

void prepare_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw ConfigError("--out", "cannot create the output directory '" + dir + "'" +
                                   (ec ? ": " + ec.message() : std::string()));
  // A directory the user may not write (its permissions, a read-only filesystem) is input to fix,
  // said before any work; a disk that fills up later is a failure of the run (status 1).
  if (::access(dir.c_str(), W_OK | X_OK) != 0 && (errno == EACCES || errno == EROFS))
    throw ConfigError("--out", fmt::format("the output directory '{}' cannot be written: {}", dir,
                                           std::strerror(errno)));
}

namespace {

namespace fs = std::filesystem;

constexpr const char* kMarker = ".ringfrag";
/// The staging directory of an OutputStage, inside the directory it publishes to.
constexpr const char* kStage = ".stage.tmp";

/// The name a file will have once published: a file written into a stage is reported under
/// the name the user will look for.
std::string published_name(const std::string& path) {
  const std::string stage = std::string("/") + kStage + "/";
  const auto at = path.find(stage);
  return at == std::string::npos ? path : path.substr(0, at) + "/" + path.substr(at + stage.size());
}

[[noreturn]] void throw_write_error(const std::string& path, int error) {
  throw std::runtime_error("cannot write " + published_name(path) + ": " + std::strerror(error));
}

/// The test hook: RINGFRAG_FAIL_WRITE=<substring> fails every file whose name contains it.
bool write_fault_injected(const std::string& path) {
  const char* pattern = std::getenv("RINGFRAG_FAIL_WRITE");
  return pattern && *pattern && published_name(path).find(pattern) != std::string::npos;
}

/// fsync of a file or directory; returns 0 or the errno.
int sync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return errno;
  int error = ::fsync(fd) == 0 ? 0 : errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  return error;
}

void sync_directory_of(const std::string& path) {
  // The rename is durable once the directory is synced; a file system that cannot sync a
  // directory (EINVAL) still has the file complete under its final name.
  const fs::path parent = fs::path(path).parent_path();
  sync_path(parent.empty() ? "." : parent.string(), O_RDONLY | O_DIRECTORY);
}

}  // namespace

AtomicFile::AtomicFile(std::string final_path)
    : final_(std::move(final_path)), temporary_(final_ + ".tmp") {
  register_temporary_file(temporary_);  // removed if an interruption must end the process now
}

AtomicFile::~AtomicFile() {
  unregister_temporary_file(temporary_);
  if (!committed_) std::remove(temporary_.c_str());
}

void AtomicFile::commit() {
  if (write_fault_injected(final_)) {
    std::remove(temporary_.c_str());
    throw_write_error(final_, ENOSPC);
  }
  if (const int error = sync_path(temporary_, O_RDONLY)) {
    std::remove(temporary_.c_str());
    throw_write_error(final_, error);
  }
  std::error_code ec;
  fs::rename(temporary_, final_, ec);
  if (ec) {
    std::remove(temporary_.c_str());
    throw std::runtime_error("cannot move " + temporary_ + " into place: " + ec.message());
  }
  committed_ = true;
  sync_directory_of(final_);
}

int write_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  std::size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? errno : EIO;
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return 0;
}

void write_file(const std::string& path, const void* data, std::size_t size) {
  AtomicFile file(path);
  const int fd =
      ::open(file.temporary_path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw_write_error(path, errno);
  if (const int error = write_all(fd, data, size)) {
    ::close(fd);
    throw_write_error(path, error);
  }
  if (::close(fd) != 0) throw_write_error(path, errno);
  file.commit();
}

void write_text_file(const std::string& path, const std::string& text) {
  write_file(path, text.data(), text.size());
}

void write_json_file(const std::string& path, const nlohmann::json& document) {
  write_text_file(path, document.dump(2) + "\n");
}

// --- output directories

std::string output_kind_name(OutputKind kind) {
  switch (kind) {
    case OutputKind::run:
      return "run";
    case OutputKind::campaign:
      return "campaign";
    case OutputKind::comparison:
      return "comparison";
    case OutputKind::calibration:
      return "calibration";
    case OutputKind::mesh:
      return "mesh";
  }
  return "?";
}

namespace {

/// What `dir` holds, and the file that tells; nothing for an empty or unknown directory.
std::optional<std::pair<OutputKind, std::string>> held_kind(const fs::path& dir) {
  std::error_code ec;
  if (std::ifstream in(dir / kMarker); in) {
    std::string name;
    std::getline(in, name);
    for (OutputKind k : {OutputKind::run, OutputKind::campaign, OutputKind::comparison,
                         OutputKind::calibration, OutputKind::mesh})
      if (name == output_kind_name(k)) return std::pair{k, std::string(kMarker)};
  }
  // Directories written before the marker existed.
  if (fs::exists(dir / "sweep.toml", ec)) return std::pair{OutputKind::campaign, "sweep.toml"};
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("journal.", 0) == 0 && entry.path().extension() == ".jsonl")
      return std::pair{OutputKind::campaign, name};
  }
  for (const auto& [file, kind] : std::vector<std::pair<std::string, OutputKind>>{
           {"compare.toml", OutputKind::comparison},
           {"calibration.json", OutputKind::calibration},
           {"mesh.h5", OutputKind::mesh},
           {"run.h5", OutputKind::run},
           {"summary.json", OutputKind::run}})
    if (fs::exists(dir / file, ec)) return std::pair{kind, file};
  return std::nullopt;
}

}  // namespace

std::optional<std::pair<OutputKind, std::string>> output_dir_kind(const std::string& dir) {
  return held_kind(dir);
}

DirectoryLock claim_output_dir(const std::string& dir, OutputKind kind) {
  prepare_output_dir(dir);
  DirectoryLock lock(dir, "a " + output_kind_name(kind));
  const auto held = held_kind(dir);
  if (held && held->first != kind)
    throw ConfigError("--out", fmt::format("{} holds a {} ({}); use another --out directory", dir,
                                           output_kind_name(held->first), held->second));
  if (!held || held->second != kMarker)
    write_text_file((fs::path(dir) / kMarker).string(), output_kind_name(kind) + "\n");
  return lock;
}

// --- stages

OutputStage::OutputStage(std::string dir, std::vector<std::string> owned_names)
    : dir_(std::move(dir)),
      stage_((fs::path(dir_) / kStage).string()),
      owned_names_(std::move(owned_names)) {
  std::error_code ec;
  fs::remove_all(stage_, ec);  // left by a process that was killed
  fs::create_directories(stage_, ec);
  if (ec) throw std::runtime_error("cannot create " + stage_ + ": " + ec.message());
  register_temporary_file(stage_);
}

OutputStage::~OutputStage() {
  unregister_temporary_file(stage_);
  std::error_code ec;
  fs::remove_all(stage_, ec);
}

void OutputStage::publish() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(stage_))
    names.push_back(entry.path().filename().string());
  // summary.json last: a directory that has it has the rest of the result.
  std::sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    return std::pair(a == "summary.json", a) < std::pair(b == "summary.json", b);
  });
  for (const std::string& name : names) {
    std::error_code ec;
    fs::rename(fs::path(stage_) / name, fs::path(dir_) / name, ec);
    if (ec)
      throw std::runtime_error("cannot move " + (fs::path(dir_) / name).string() +
                               " into place: " + ec.message());
  }
  for (const std::string& name : owned_names_) {
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    std::error_code ec;
    fs::remove(fs::path(dir_) / name, ec);  // a file of the previous result this one lacks
  }
  sync_path(dir_, O_RDONLY | O_DIRECTORY);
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

/// The cache file's entry that holds the checksum of every other entry.
constexpr const char* kChecksums = "checksums";

/// What an entry's checksum is: of its key and its document as written.
std::string entry_checksum(const std::string& key, const nlohmann::json& document) {
  return text_checksum(key + '\n' + document.dump());
}

void check_cache_key(const std::string& key) {
  if (key == kChecksums)
    throw std::logic_error(std::string("\"") + kChecksums + "\" is the cache's own entry");
}

}  // namespace

void store_cached_document(const std::string& file, const std::string& key,
                           const nlohmann::json& document) {
  check_cache_key(key);
  const auto path = cache_file(file);
  if (path.empty()) return;
  try {
    std::filesystem::create_directories(path.parent_path());
    // Two processes storing at once would each rewrite the file from what they read, and one
    // entry would be lost: the read-modify-write holds FILE.lock (flock, waited for).
    const std::string lock_path = path.string() + ".lock";
    const int lock = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock < 0) throw std::runtime_error(std::strerror(errno));
    struct Unlock {
      int fd;
      ~Unlock() { ::close(fd); }  // closing releases the flock
    } unlock{lock};
    while (::flock(lock, LOCK_EX) != 0 && errno == EINTR) {
    }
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
    if (!cache[kChecksums].is_object()) cache[kChecksums] = nlohmann::json::object();
    cache[kChecksums][key] = entry_checksum(key, document);
    write_json_file(path.string(), cache);
  } catch (const std::exception& e) {
    // A read-only or full cache is no reason to fail a run: the value is measured again next
    // time. Said once per process and file, so that the cost of it is no mystery.
    static std::mutex said_mutex;
    static std::set<std::string> said;
    std::lock_guard<std::mutex> guard(said_mutex);
    if (said.insert(path.string()).second)
      std::fprintf(stderr,
                   "ringfrag: warning: cannot write the cache %s (%s): what it would keep is "
                   "measured again next time\n",
                   path.string().c_str(), e.what());
  }
}

nlohmann::json cached_document(const std::string& file, const std::string& key,
                               const std::function<nlohmann::json()>& measure, bool* from_cache) {
  check_cache_key(key);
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
      // An entry is used only as it was stored: one that was edited or damaged since (or written
      // before entries had checksums) is measured again, said on one line, and replaced.
      const nlohmann::json* checksums = cache.contains(kChecksums) && cache[kChecksums].is_object()
                                            ? &cache[kChecksums]
                                            : nullptr;
      if (checksums && checksums->contains(key) && (*checksums)[key].is_string() &&
          (*checksums)[key].get<std::string>() == entry_checksum(key, cache[key])) {
        if (from_cache) *from_cache = true;
        return cache[key];
      }
      std::fprintf(stderr,
                   "ringfrag: the cached entry of %s does not match its checksum (edited, damaged "
                   "or of an older ringfrag): measuring again\n",
                   path.string().c_str());
    }
  }
  nlohmann::json v = measure();
  if (from_cache) *from_cache = false;
  store_cached_document(file, key, v);
  return v;
}

double cached_value(const std::string& key, const std::function<double()>& measure,
                    bool* from_cache) {
  bool cached = false;
  const nlohmann::json v = cached_document(
      "wave_speed.json", key, [&] { return nlohmann::json(measure()); }, &cached);
  // A measured value here is a wave speed, a scale of the material in [1e-12, 1e12] (the range
  // of the wave-speed keys): an entry that is not one — truncated, negative, infinite, 1e308 —
  // is measured again, said once, and replaced.
  const Range range = material_scale();
  if (v.is_number() && range.contains(v.get<double>())) {
    if (from_cache) *from_cache = cached;
    return v.get<double>();
  }
  if (from_cache) *from_cache = false;
  // Measured just now and not positive: returned as it is, for the caller's check to name.
  if (!cached) return v.is_number() ? v.get<double>() : measure();
  std::fprintf(stderr,
               "ringfrag: the cached value in wave_speed.json is not a wave speed in %s (%s): "
               "measuring again\n",
               range.describe().c_str(), v.dump().substr(0, 40).c_str());
  const double measured = measure();
  store_cached_document("wave_speed.json", key, nlohmann::json(measured));
  return measured;
}

}  // namespace ringfrag
