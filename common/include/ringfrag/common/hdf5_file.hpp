// SPDX-License-Identifier: GPL-3.0-or-later
// A thin RAII layer over the HDF5 C API: datasets of numbers (1D or 2D), string and number
// attributes, groups created on demand. Kept small on purpose: it is all ringfrag needs, and
// the HDF5 C++ bindings are not built for every Debian HDF5 flavour.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ringfrag {

/// Mode::create builds the file in memory and writes it on close(), as AtomicFile does.
class Hdf5File {
 public:
  enum class Mode { create, read };
  Hdf5File(const std::string& path, Mode mode);
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;

  /// Datasets: `name` is a path like "cells/area"; missing groups are created. `units` becomes
  /// the dataset's string attribute "units" (project units: "l0", "l0^2", "l0/t", "1/t", "t",
  /// "rad", "rho*l0^2" for masses, "E*l0^2" for energies, "1" for pure numbers, counts, flags and
  /// indices; docs/output.md). `columns` > 1 gives a 2D dataset of shape (size / columns,
  /// columns).
  void write(const std::string& name, const std::vector<double>& data, const std::string& units,
             std::size_t columns = 1);
  void write(const std::string& name, const std::vector<std::int32_t>& data,
             const std::string& units, std::size_t columns = 1);
  void write(const std::string& name, const std::vector<std::int64_t>& data,
             const std::string& units, std::size_t columns = 1);
  void write(const std::string& name, const std::vector<std::uint8_t>& data,
             const std::string& units, std::size_t columns = 1);

  /// Attributes on an existing object ("/" for the file root).
  void set_attribute(const std::string& object, const std::string& name, double value);
  void set_attribute(const std::string& object, const std::string& name, std::int64_t value);
  void set_attribute(const std::string& object, const std::string& name, const std::string& value);

  std::vector<double> read_doubles(const std::string& name) const;
  std::vector<std::int64_t> read_integers(const std::string& name) const;
  std::string read_string_attribute(const std::string& object, const std::string& name) const;
  /// A number attribute (integer or real, converted to double).
  double read_number_attribute(const std::string& object, const std::string& name) const;
  /// Text of any length (e.g. JSON) as a uint8 dataset; attributes are limited to 64 KiB.
  void write_text(const std::string& name, const std::string& text);
  std::string read_text(const std::string& name) const;
  bool exists(const std::string& name) const;
  /// The paths of every dataset in the file ("/a/b"), in HDF5's name order.
  std::vector<std::string> dataset_names() const;

  /// For a file opened with Mode::create: writes it, atomically (the file appears under its
  /// name, complete, only here; a failure throws std::runtime_error naming the file and the
  /// reason). A file destroyed without close() — an exception on its way — is not written.
  void close();

 private:
  template <typename T>
  void write_typed(const std::string& name, const std::vector<T>& data, const std::string& units,
                   std::size_t columns, std::int64_t memory_type);
  std::int64_t file_ = -1;
  std::string path_;
  bool creating_ = false;
};

}  // namespace ringfrag
