// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/checkpoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "ringfrag/common/checksum.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/provenance.hpp"

namespace ringfrag {

namespace {

/// The layout version of checkpoint.h5; a file of another version is refused.
constexpr std::int64_t kCheckpointFormat = 1;

std::string join_lines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string::npos) break;
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

template <class T>
void put_bytes(std::vector<char>& out, const T* data, std::size_t n) {
  const auto* bytes = reinterpret_cast<const char*>(data);
  out.insert(out.end(), bytes, bytes + n * sizeof(T));
}

/// Reads from a byte image, checking every length against what is left.
class ByteReader {
 public:
  explicit ByteReader(const std::vector<char>& bytes) : bytes_(bytes) {}
  template <class T>
  void read(T* out, std::size_t n) {
    if (n > (bytes_.size() - at_) / sizeof(T))
      throw std::runtime_error("malformed run state (truncated image)");
    std::memcpy(out, bytes_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
  }
  std::uint64_t count() {
    std::uint64_t n = 0;
    read(&n, 1);
    return n;
  }
  std::string text() {
    std::string s(count(), '\0');
    read(s.data(), s.size());
    return s;
  }

 private:
  const std::vector<char>& bytes_;
  std::size_t at_ = 0;
};

template <class T>
void put_arrays(std::vector<char>& out, const std::map<std::string, std::vector<T>>& arrays) {
  const std::uint64_t n = arrays.size();
  put_bytes(out, &n, 1);
  for (const auto& [name, values] : arrays) {
    const std::uint64_t name_size = name.size(), size = values.size();
    put_bytes(out, &name_size, 1);
    put_bytes(out, name.data(), name.size());
    put_bytes(out, &size, 1);
    put_bytes(out, values.data(), values.size());
  }
}

template <class T>
void get_arrays(ByteReader& in, std::map<std::string, std::vector<T>>& arrays) {
  const std::uint64_t n = in.count();
  for (std::uint64_t k = 0; k < n; ++k) {
    std::string name = in.text();
    std::vector<T> values(in.count());
    in.read(values.data(), values.size());
    arrays[std::move(name)] = std::move(values);
  }
}

}  // namespace

void RunState::merge(const std::string& prefix, const RunState& part) {
  for (const auto& [name, values] : part.reals) reals[prefix + "/" + name] = values;
  for (const auto& [name, values] : part.integers) integers[prefix + "/" + name] = values;
}

RunState RunState::part(const std::string& prefix) const {
  const std::string head = prefix + "/";
  RunState s;
  for (const auto& [name, values] : reals)
    if (name.rfind(head, 0) == 0) s.reals[name.substr(head.size())] = values;
  for (const auto& [name, values] : integers)
    if (name.rfind(head, 0) == 0) s.integers[name.substr(head.size())] = values;
  return s;
}

std::vector<char> RunState::pack() const {
  std::vector<char> out;
  put_arrays(out, reals);
  put_arrays(out, integers);
  return out;
}

RunState RunState::unpack(const std::vector<char>& bytes) {
  ByteReader in(bytes);
  RunState s;
  get_arrays(in, s.reals);
  get_arrays(in, s.integers);
  return s;
}

const std::vector<double>& StateArchive::restored_reals(const std::string& name) const {
  const auto it = in_->reals.find(prefix_ + name);
  if (it == in_->reals.end())
    throw std::runtime_error("the checkpoint lacks the state " + prefix_ + name);
  return it->second;
}

const std::vector<std::int64_t>& StateArchive::restored_integers(const std::string& name) const {
  const auto it = in_->integers.find(prefix_ + name);
  if (it == in_->integers.end())
    throw std::runtime_error("the checkpoint lacks the state " + prefix_ + name);
  return it->second;
}

void StateArchive::field(const std::string& name, std::vector<double>& values) {
  if (in_)
    values = restored_reals(name);
  else
    out_->reals[prefix_ + name] = values;
}

template <class T>
void StateArchive::integer_field(const std::string& name, std::vector<T>& values) {
  if (in_) {
    const std::vector<std::int64_t>& stored = restored_integers(name);
    values.resize(stored.size());
    for (std::size_t k = 0; k < stored.size(); ++k) values[k] = static_cast<T>(stored[k]);
  } else {
    std::vector<std::int64_t>& stored = out_->integers[prefix_ + name];
    stored.resize(values.size());
    for (std::size_t k = 0; k < values.size(); ++k)
      stored[k] = static_cast<std::int64_t>(values[k]);
  }
}

void StateArchive::field(const std::string& name, std::vector<std::int64_t>& values) {
  integer_field(name, values);
}
void StateArchive::field(const std::string& name, std::vector<std::uint64_t>& values) {
  integer_field(name, values);
}
void StateArchive::field(const std::string& name, std::vector<std::int32_t>& values) {
  integer_field(name, values);
}
void StateArchive::field(const std::string& name, std::vector<std::uint32_t>& values) {
  integer_field(name, values);
}
void StateArchive::field(const std::string& name, std::vector<std::uint8_t>& values) {
  integer_field(name, values);
}

void StateArchive::field(const std::string& name, double& value) {
  std::vector<double> v{value};
  field(name, v);
  if (in_) {
    if (v.size() != 1)
      throw std::runtime_error("the checkpoint's " + prefix_ + name + " is no scalar");
    value = v[0];
  }
}

void StateArchive::field(const std::string& name, std::int64_t& value) {
  std::vector<std::int64_t> v{value};
  field(name, v);
  if (in_) {
    if (v.size() != 1)
      throw std::runtime_error("the checkpoint's " + prefix_ + name + " is no scalar");
    value = v[0];
  }
}

void StateArchive::field(const std::string& name, std::uint64_t& value) {
  auto v = static_cast<std::int64_t>(value);
  field(name, v);
  value = static_cast<std::uint64_t>(v);
}

void StateArchive::field(const std::string& name, bool& value) {
  std::int64_t v = value ? 1 : 0;
  field(name, v);
  value = v != 0;
}

CheckpointIdentity checkpoint_identity(const std::string& method, const Config& config,
                                       std::int64_t ranks) {
  CheckpointIdentity identity;
  identity.method = method;
  identity.ranks = ranks;
  for (const ParameterSpec& spec : config.registry().specs())
    identity.parameters[spec.name] = config.value_text(spec.name);
  return identity;
}

namespace {

/// The check of a checkpoint: the CRC-32 of its configuration, method, rank count and state.
std::string checkpoint_checksum(const std::string& configuration, const std::string& method,
                                std::int64_t ranks, const RunState& state) {
  const std::vector<char> bytes = state.pack();
  return text_checksum(configuration + '\n' + method + '\n' + std::to_string(ranks) + '\n' +
                       std::string(bytes.begin(), bytes.end()));
}

}  // namespace

void write_checkpoint(const std::string& path, const CheckpointIdentity& identity,
                      const RunState& state) {
  Hdf5File h5(path, Hdf5File::Mode::create);
  const std::string configuration = nlohmann::json(identity.parameters).dump(1);
  h5.write_text("/checkpoint/configuration", configuration);
  h5.write_text("/checkpoint/checksum",
                checkpoint_checksum(configuration, identity.method, identity.ranks, state));
  std::vector<std::string> real_names, integer_names;
  for (const auto& [name, values] : state.reals) {
    h5.write("/state/" + name, values, "internal");
    real_names.push_back(name);
  }
  for (const auto& [name, values] : state.integers) {
    h5.write("/state/" + name, values, "internal");
    integer_names.push_back(name);
  }
  // Hdf5File lists no groups: the names of the arrays are kept beside them.
  h5.write_text("/checkpoint/real_arrays", join_lines(real_names));
  h5.write_text("/checkpoint/integer_arrays", join_lines(integer_names));
  h5.write("/checkpoint/format_version", std::vector<std::int64_t>{kCheckpointFormat}, "1");
  h5.write_text("/checkpoint/method", identity.method);
  h5.write("/checkpoint/ranks", std::vector<std::int64_t>{identity.ranks}, "1");
  write_provenance(h5, current_provenance());
  h5.close();
}

namespace {

void check_format(const Hdf5File& h5, const std::string& path) {
  if (!h5.exists("/checkpoint/configuration"))
    throw std::runtime_error(path + " is no ringfrag checkpoint");
  const std::vector<std::int64_t> format = h5.read_integers("/checkpoint/format_version");
  if (format.size() != 1 || format[0] != kCheckpointFormat)
    throw std::runtime_error(fmt::format("{} has checkpoint format {}, this ringfrag reads {}",
                                         path, format.empty() ? -1 : format[0], kCheckpointFormat));
}

}  // namespace

CheckpointIdentity read_checkpoint_identity(const std::string& path) {
  const Hdf5File h5(path, Hdf5File::Mode::read);
  check_format(h5, path);
  CheckpointIdentity identity;
  identity.method = h5.read_text("/checkpoint/method");
  identity.ranks = h5.read_integers("/checkpoint/ranks").at(0);
  const auto parameters = nlohmann::json::parse(h5.read_text("/checkpoint/configuration"));
  identity.parameters = parameters.get<std::map<std::string, std::string>>();
  return identity;
}

RunState read_checkpoint_state(const std::string& path) {
  const Hdf5File h5(path, Hdf5File::Mode::read);
  check_format(h5, path);
  RunState state;
  for (const std::string& name : split_lines(h5.read_text("/checkpoint/real_arrays")))
    state.reals[name] = h5.read_doubles("/state/" + name);
  for (const std::string& name : split_lines(h5.read_text("/checkpoint/integer_arrays")))
    state.integers[name] = h5.read_integers("/state/" + name);
  // A checkpoint written before checkpoints had a checksum is read as it is.
  if (h5.exists("/checkpoint/checksum") &&
      h5.read_text("/checkpoint/checksum") !=
          checkpoint_checksum(h5.read_text("/checkpoint/configuration"),
                              h5.read_text("/checkpoint/method"),
                              h5.read_integers("/checkpoint/ranks").at(0), state))
    throw ConfigError("--restart", fmt::format("{} is corrupt: its checksum does not match its "
                                               "contents; start the run without --restart",
                                               path));
  return state;
}

void check_checkpoint_identity(const CheckpointIdentity& found, const CheckpointIdentity& expected,
                               const Config& config,
                               const std::vector<std::string>& keys_without_effect,
                               const std::string& path) {
  if (found.method != expected.method)
    throw ConfigError("--restart", fmt::format("{} is a checkpoint of a `ringfrag {}` run, not of "
                                               "`ringfrag {}`",
                                               path, found.method, expected.method));
  if (found.ranks != expected.ranks)
    throw ConfigError("--restart",
                      fmt::format("{} was written by a run on {} MPI rank(s); continue it on as "
                                  "many (this run has {})",
                                  path, found.ranks, expected.ranks));
  for (const ParameterSpec& spec : config.registry().specs()) {
    if (std::find(keys_without_effect.begin(), keys_without_effect.end(), spec.name) !=
        keys_without_effect.end())
      continue;
    const auto there = found.parameters.find(spec.name);
    const std::string& here = expected.parameters.at(spec.name);
    if (there == found.parameters.end() || there->second != here)
      throw ConfigError(
          spec.name,
          fmt::format("{} belongs to a run with another configuration ({} = {} there, {} here); "
                      "restart with the configuration of that run, or start afresh without "
                      "--restart",
                      path, spec.name,
                      there == found.parameters.end() ? std::string("(absent)") : there->second,
                      here));
  }
}

std::vector<std::string> restart_keys_without_effect() {
  // run.fragment_colours: how fragments.png is coloured, no result (nor in a campaign's identity).
  return {"run.checkpoint_interval", "run.log_interval", "run.fragment_colours"};
}

}  // namespace ringfrag
