// SPDX-License-Identifier: GPL-3.0-or-later
// The checkpoint of a single run (DIR/checkpoint.h5, docs/output.md): the whole state of a run
// at a step boundary as named arrays of numbers, with the resolved configuration it belongs to.
// The solver, its time series and snapshots, the schedule and the loop each list their part in
// one function taking a StateArchive, used both to save and to restore, so that the two lists
// cannot drift apart; a continuation from a checkpoint is then bit-identical to the run that was
// not interrupted (tests/cli/test_restart.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"

namespace ringfrag {

/// Named arrays of a run's state. Integers of every width are kept as int64 (an unsigned 64-bit
/// value by its bits), numbers with a fractional part as doubles: exact either way.
struct RunState {
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::int64_t>> integers;

  /// Every array of `part` under "prefix/name".
  void merge(const std::string& prefix, const RunState& part);
  /// The arrays under "prefix/", without the prefix.
  RunState part(const std::string& prefix) const;
  /// A flat byte image, for sending a state between MPI ranks.
  std::vector<char> pack() const;
  /// The state of a byte image made by pack(); std::runtime_error if it is malformed.
  static RunState unpack(const std::vector<char>& bytes);
};

/// One list of a state's fields, walked to save them into a RunState or to restore them from it.
/// A field that a restored state lacks is a std::runtime_error naming it (a checkpoint of another
/// version).
class StateArchive {
 public:
  static StateArchive saving(RunState& state) { return StateArchive(&state, nullptr, {}); }
  static StateArchive restoring(const RunState& state) { return StateArchive(nullptr, &state, {}); }
  bool is_restoring() const { return in_ != nullptr; }
  /// The same archive with names below "name/".
  StateArchive group(const std::string& name) const {
    return StateArchive(out_, in_, prefix_ + name + "/");
  }

  void field(const std::string& name, std::vector<double>& values);
  void field(const std::string& name, std::vector<std::int64_t>& values);
  void field(const std::string& name, std::vector<std::uint64_t>& values);
  void field(const std::string& name, std::vector<std::int32_t>& values);
  void field(const std::string& name, std::vector<std::uint32_t>& values);
  void field(const std::string& name, std::vector<std::uint8_t>& values);
  void field(const std::string& name, double& value);
  void field(const std::string& name, std::int64_t& value);
  void field(const std::string& name, std::uint64_t& value);
  void field(const std::string& name, bool& value);

 private:
  StateArchive(RunState* out, const RunState* in, std::string prefix)
      : out_(out), in_(in), prefix_(std::move(prefix)) {}
  template <class T>
  void integer_field(const std::string& name, std::vector<T>& values);
  const std::vector<double>& restored_reals(const std::string& name) const;
  const std::vector<std::int64_t>& restored_integers(const std::string& name) const;

  RunState* out_;
  const RunState* in_;
  std::string prefix_;
};

/// The file name of the checkpoint in a run directory.
inline constexpr const char* kCheckpointFile = "checkpoint.h5";

/// What a checkpoint says about the run it belongs to.
struct CheckpointIdentity {
  std::string method;
  /// The value text (Config::value_text) of every parameter of the resolved configuration.
  std::map<std::string, std::string> parameters;
  std::int64_t ranks = 1;  ///< processes the run spans (an MPI FEM run: its ranks)
};

/// The identity of a run of `method` with `config` on `ranks` processes.
CheckpointIdentity checkpoint_identity(const std::string& method, const Config& config,
                                       std::int64_t ranks);

/// Writes `state` and `identity` to `path` atomically (Hdf5File: the file appears complete under
/// its name or not at all; the previous checkpoint stays until then).
void write_checkpoint(const std::string& path, const CheckpointIdentity& identity,
                      const RunState& state);
/// Reads a checkpoint; std::runtime_error naming the file if it is not one.
CheckpointIdentity read_checkpoint_identity(const std::string& path);
RunState read_checkpoint_state(const std::string& path);

/// Refuses to continue `found` as the run `expected`: ConfigError naming the first parameter (in
/// the registry's order) whose value differs, apart from `keys_without_effect`, or "--restart"
/// for another method or number of ranks.
void check_checkpoint_identity(const CheckpointIdentity& found, const CheckpointIdentity& expected,
                               const Config& config,
                               const std::vector<std::string>& keys_without_effect,
                               const std::string& path);

/// The parameters that may differ between a run and its continuation: how often checkpoints and
/// log lines are written (with the method's keys_without_effect, e.g. run.threads).
std::vector<std::string> restart_keys_without_effect();

}  // namespace ringfrag
