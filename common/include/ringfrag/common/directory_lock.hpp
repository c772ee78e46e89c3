// SPDX-License-Identifier: GPL-3.0-or-later
// One writer per output directory (docs/output.md, "One writer per directory"): every command
// that writes a directory — a run, a mesh, a calibration, a campaign, a comparison — holds
// DIR/.ringfrag.lock from before it looks at DIR until its results are published, so that a
// second command started into the same --out is refused instead of mixing its files with the
// first's.
#pragma once

#include <string>

namespace ringfrag {

/// DIR/.ringfrag.lock, held (flock(2)) by the one process that writes DIR; the file holds that
/// process's host name, pid and what it writes, for the message of a second writer. The kernel
/// releases the lock when its owner ends in any way, so a lock file left behind (a kill -9, a
/// node failure) is taken over; on a file system without flock(2) the recorded owner decides (a
/// process of this host that no longer exists has left it).
class DirectoryLock {
 public:
  static constexpr const char* kFileName = ".ringfrag.lock";

  DirectoryLock() = default;  ///< holds nothing
  /// Takes the lock of DIR (which exists) for writing `what` ("a campaign", "a run", …). Throws
  /// ConfigError("--out", "DIR is in use: process N on HOST is writing a campaign into it; …")
  /// while another process holds it, std::runtime_error when the file cannot be opened or
  /// written.
  DirectoryLock(const std::string& dir, const std::string& what);
  ~DirectoryLock();  ///< removes the lock file and releases it
  DirectoryLock(DirectoryLock&& other) noexcept;
  DirectoryLock& operator=(DirectoryLock&& other) noexcept;
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

  bool held() const { return fd_ >= 0; }

 private:
  void release();
  std::string path_;
  int fd_ = -1;
};

}  // namespace ringfrag
