// SPDX-License-Identifier: GPL-3.0-or-later
// The lock of an output directory (DIR/.ringfrag.lock): flock(2) on the file, so that the kernel
// releases it when its owner ends in any way (a kill -9 or a node failure included) and a lock
// left behind is simply taken over. The file holds the owner's host, pid and what it writes, for
// the message.
#include "ringfrag/common/directory_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "ringfrag/common/errors.hpp"

namespace ringfrag {

namespace {

std::string host_name() {
  std::array<char, 256> name{};
  if (::gethostname(name.data(), name.size() - 1) != 0) return "an unknown host";
  return name.data();
}

struct LockOwner {
  std::string host;
  long pid = 0;
  std::string what;  ///< what it writes ("a campaign"); empty when the file does not say
};

/// The owner written in the lock file; pid 0 when the file holds none (it is being written).
LockOwner read_owner(int fd) {
  std::string text(4096, '\0');
  const ssize_t n = ::pread(fd, text.data(), text.size(), 0);
  text.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  LockOwner owner;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    owner.host = j.at("host").get<std::string>();
    owner.pid = j.at("pid").get<long>();
    owner.what = j.value("writes", std::string());
  } catch (const std::exception&) {
    owner = {};
  }
  return owner;
}

/// Whether a file system without flock(2) left the owner alive: only a process on this host
/// can be seen to be gone.
bool owner_alive(const LockOwner& owner) {
  if (owner.pid <= 0) return false;
  if (owner.host != host_name()) return true;
  return ::kill(static_cast<pid_t>(owner.pid), 0) == 0 || errno == EPERM;
}

ConfigError held_by(const std::string& dir, const LockOwner& owner) {
  const std::string who =
      owner.pid > 0 ? fmt::format("process {} on {}", owner.pid, owner.host) : "another process";
  const std::string what = owner.what.empty() ? "its results" : owner.what;
  return ConfigError("--out", fmt::format("{} is in use: {} is writing {} into it; wait for it to "
                                          "end or use another --out directory",
                                          dir, who, what));
}

}  // namespace

DirectoryLock::DirectoryLock(const std::string& dir, const std::string& what)
    : path_(dir + "/" + kFileName) {
  // A lock file removed by its owner between our open and our flock is no lock any more: then
  // open it again (the owner removes it only while holding it).
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw std::runtime_error(
          fmt::format("cannot open the lock {}: {}", path_, std::strerror(errno)));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      const LockOwner owner = read_owner(fd);
      // EWOULDBLOCK: held. A file system without flock: the recorded owner decides.
      if (error == EWOULDBLOCK || owner_alive(owner)) {
        ::close(fd);
        throw held_by(dir, owner);
      }
      if (error != ENOLCK && error != EOPNOTSUPP && error != ENOSYS && error != EINVAL) {
        ::close(fd);
        throw std::runtime_error(
            fmt::format("cannot lock the lock {}: {}", path_, std::strerror(error)));
      }
    }
    struct stat locked {
    }, named{};
    if (::fstat(fd, &locked) != 0 || ::stat(path_.c_str(), &named) != 0 ||
        locked.st_ino != named.st_ino || locked.st_dev != named.st_dev) {
      ::close(fd);
      continue;
    }
    const std::string owner =
        nlohmann::json{
            {"host", host_name()}, {"pid", static_cast<long>(::getpid())}, {"writes", what}}
            .dump() +
        "\n";
    if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, owner.data(), owner.size(), 0) != static_cast<ssize_t>(owner.size())) {
      const int error = errno;
      ::close(fd);
      throw std::runtime_error(
          fmt::format("cannot write the lock {}: {}", path_, std::strerror(error)));
    }
    fd_ = fd;
    return;
  }
  throw std::runtime_error("cannot take the lock " + path_ + ": it keeps being replaced");
}

DirectoryLock::~DirectoryLock() {
  release();
}

DirectoryLock::DirectoryLock(DirectoryLock&& other) noexcept
    : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)) {}

DirectoryLock& DirectoryLock::operator=(DirectoryLock&& other) noexcept {
  if (this != &other) {
    release();
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

void DirectoryLock::release() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while holding it: a process waiting on this file opens it again
  ::close(fd_);
  fd_ = -1;
}

}  // namespace ringfrag
