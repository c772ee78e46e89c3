// SPDX-License-Identifier: GPL-3.0-or-later
// Results are written so that a failed or interrupted command never leaves a corrupt file: each
// file is written to "<name>.tmp", every write checked, synced, and renamed into place only when
// complete (rename is atomic on POSIX). A failed write removes its temporary and throws
// std::runtime_error naming the file and the reason. Commands whose files belong together (a run,
// a mesh, a calibration) write them into an OutputStage and publish them together at the end, so
// that a failure leaves their directory as it was. Each output directory is marked with the kind
// of result it holds (.ringfrag), so that one command never overwrites another's files.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ringfrag/common/directory_lock.hpp"

namespace ringfrag {

/// Creates `dir` (and parents) if needed; throws ConfigError("--out", ...) if impossible.
void prepare_output_dir(const std::string& dir);

/// What an output directory holds; its name is the one line of the marker file DIR/.ringfrag.
enum class OutputKind { run, campaign, comparison, calibration, mesh };
std::string output_kind_name(OutputKind kind);

/// What `dir` holds (by its marker, or by its files as claim_output_dir reads them) and the file
/// that tells; nothing for an empty, unknown or missing directory.
std::optional<std::pair<OutputKind, std::string>> output_dir_kind(const std::string& dir);

/// Creates `dir` if needed, takes its lock (DirectoryLock: refused with ConfigError("--out", "DIR
/// is in use: …") while another process writes it) and marks it as holding `kind`. A directory
/// that holds another kind (by its marker or, written before markers existed, by its files:
/// sweep.toml or journals, a campaign; compare.toml, a comparison; calibration.json, a
/// calibration; mesh.h5, a mesh; run.h5 or summary.json, a run) is refused with
/// ConfigError("--out", …). The caller holds the returned lock until its results are published.
[[nodiscard]] DirectoryLock claim_output_dir(const std::string& dir, OutputKind kind);

/// A file that appears under its final name only on commit(); otherwise its temporary is
/// removed when the object dies. commit() syncs the temporary and renames it; it is also where
/// the test hook RINGFRAG_FAIL_WRITE=<substring> makes the write of every file whose final name
/// contains the substring fail as on a full disk (docs/output.md).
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

/// Writes all `size` bytes to the open file `fd` (retrying short and interrupted writes); returns
/// 0, or the errno of the write that failed (EIO for one that wrote nothing).
int write_all(int fd, const void* data, std::size_t size);
/// Writes `size` bytes as the file `path`, atomically (through AtomicFile), every write checked.
void write_file(const std::string& path, const void* data, std::size_t size);
/// Writes a text file atomically.
void write_text_file(const std::string& path, const std::string& text);
/// Writes a JSON document (indented) atomically.
void write_json_file(const std::string& path, const nlohmann::json& document);

/// The files of one result (a run, a mesh, a calibration) written together: they are written
/// into path() (a staging directory inside `dir`) and moved into `dir` only by publish(), which
/// also removes those of `owned_names` (the files such a result can have) that this one did not
/// write. Without publish() — a failure or an interruption — the stage is removed and `dir`
/// keeps its previous contents.
class OutputStage {
 public:
  OutputStage(std::string dir, std::vector<std::string> owned_names);
  ~OutputStage();
  OutputStage(const OutputStage&) = delete;
  OutputStage& operator=(const OutputStage&) = delete;
  const std::string& path() const { return stage_; }
  void publish();

 private:
  std::string dir_;
  std::string stage_;
  std::vector<std::string> owned_names_;
};

/// A measured number (such as a wave speed) kept in a small JSON cache under `key`:
/// $RINGFRAG_CACHE_DIR/wave_speed.json, else $XDG_CACHE_HOME/ringfrag/, else ~/.cache/ringfrag/.
/// Returns the cached value, or calls `measure` and stores its result. Every entry is stored with
/// a checksum of its key and value (the file's "checksums" entry): an entry that does not match
/// it — edited by hand, damaged, or written before entries had checksums — is measured again
/// with one line on stderr, and replaced; so is an unreadable cache, and an entry that is not a
/// positive finite number; a cache that cannot be written is skipped with
/// one warning line per process and file (store_cached_document; the value is then measured
/// next time). *from_cache tells which happened.
double cached_value(const std::string& key, const std::function<double()>& measure,
                    bool* from_cache = nullptr);

/// The same for a JSON document under `key` in the cache file `file` (e.g. calibration.json):
/// cached_value is this with file wave_speed.json and a number.
nlohmann::json cached_document(const std::string& file, const std::string& key,
                               const std::function<nlohmann::json()>& measure,
                               bool* from_cache = nullptr);
/// Puts `document` under `key` into the cache file `file` (replacing an entry there), holding
/// FILE.lock (flock) for the read-modify-write so that concurrent stores lose no entry. A cache
/// that cannot be written stops nothing: one warning line per process and file says so.
void store_cached_document(const std::string& file, const std::string& key,
                           const nlohmann::json& document);

}  // namespace ringfrag
