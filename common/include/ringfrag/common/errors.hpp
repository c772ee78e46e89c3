// SPDX-License-Identifier: GPL-3.0-or-later
// The errors a run or a command ends with, one vocabulary for every layer: exit_status maps each
// to the command's exit status (ConfigError 2, RunInterrupted 130, ExitStatus its own, anything
// else 1), for main and for the ranks of an MPI launch alike.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>

namespace ringfrag {

/// A user error in the input: `key()` names the parameter (or the file), `what()` is the one
/// line printed to the user, "key: reason".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& key, const std::string& reason)
      : std::runtime_error(key + ": " + reason), key_(key), reason_(reason) {}
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }  ///< what() without "key: "

 private:
  std::string key_, reason_;
};

/// The run was stopped on request (Ctrl-C, SIGTERM): nothing was written under the final names.
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Under MPI: the command failed on every rank, and rank 0 has said why (one line for the whole
/// launch); the other ranks end with the same exit status, silently.
class FailedOnAnotherRank : public std::runtime_error {
 public:
  explicit FailedOnAnotherRank(int status)
      : std::runtime_error("failed; the reason is printed by rank 0"), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

/// NaN or blow-up of a solver, with the step and the body or node where it showed.
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A command that ends with a status of its own, whatever there was to say printed already
/// (`compare --check`: 3 when a verdict is "disagree"; the figures of a sweep that failed).
class ExitStatus : public std::exception {
 public:
  explicit ExitStatus(int status) : status_(status) {}
  int status() const { return status_; }
  const char* what() const noexcept override { return "exit status"; }

 private:
  int status_;
};

/// The exit status a command ends with for `failure` (not null): ConfigError 2, RunInterrupted
/// 130, FailedOnAnotherRank and ExitStatus their status, anything else 1. The one mapping, for
/// main's exit and for the ranks of an MPI launch to share an error by.
int exit_status(const std::exception_ptr& failure);

}  // namespace ringfrag
