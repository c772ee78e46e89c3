// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/hdf5_file.hpp"

#include <hdf5.h>

#include <stdexcept>

#include "ringfrag/common/output_dir.hpp"

namespace ringfrag {

namespace {

void check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5: " + what);
}

hid_t link_creation_plist() {
  hid_t plist = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(plist, 1);
  return plist;
}

}  // namespace

Hdf5File::Hdf5File(const std::string& path, Mode mode) : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by exceptions
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  // Closing the file closes whatever is still open in it: no id outlives the file.
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  if (mode == Mode::create) {
    // Built in memory (no backing store): HDF5 never writes to the disk, so a full disk cannot
    // fail inside it (nor later, when the library shuts down); close() writes the image.
    H5Pset_fapl_core(fapl, std::size_t{1} << 20, 0);
    file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  } else {
    file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  }
  H5Pclose(fapl);
  if (file_ < 0) throw std::runtime_error("HDF5: cannot open " + path);
  creating_ = mode == Mode::create;
}

Hdf5File::~Hdf5File() {
  // Not closed by close(): an exception is on its way; nothing is written.
  if (file_ >= 0) H5Fclose(file_);
}

void Hdf5File::close() {
  if (file_ < 0) return;
  const hid_t file = file_;
  file_ = -1;  // closed once, whatever happens below
  if (!creating_) {
    check(H5Fclose(file), "cannot close " + path_);
    return;
  }
  // The image is complete only once the metadata cache is flushed into it.
  const herr_t flushed = H5Fflush(file, H5F_SCOPE_GLOBAL);
  const ssize_t size = flushed < 0 ? -1 : H5Fget_file_image(file, nullptr, 0);
  std::vector<char> image(size > 0 ? static_cast<std::size_t>(size) : 0);
  const ssize_t copied = size > 0 ? H5Fget_file_image(file, image.data(), image.size()) : -1;
  const herr_t closed = H5Fclose(file);
  if (size <= 0 || copied != size || closed < 0)
    throw std::runtime_error("HDF5: cannot complete " + path_);
  write_file(path_, image.data(), image.size());
}

template <typename T>
void Hdf5File::write_typed(const std::string& name, const std::vector<T>& data,
                           const std::string& units, std::size_t columns,
                           std::int64_t memory_type) {
  const hsize_t cols = columns == 0 ? 1 : columns;
  const hsize_t dims[2] = {data.size() / cols, cols};
  const int rank = cols > 1 ? 2 : 1;
  hid_t space = H5Screate_simple(rank, dims, nullptr);
  hid_t lcpl = link_creation_plist();
  hid_t dset = H5Dcreate2(file_, name.c_str(), memory_type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  H5Pclose(lcpl);
  H5Sclose(space);
  if (dset < 0) throw std::runtime_error("HDF5: cannot create dataset " + name + " in " + path_);
  const herr_t status =
      data.empty() ? 0 : H5Dwrite(dset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  H5Dclose(dset);
  check(status, "cannot write dataset " + name);
  set_attribute(name, "units", units);
}

void Hdf5File::write(const std::string& name, const std::vector<double>& data,
                     const std::string& units, std::size_t columns) {
  write_typed(name, data, units, columns, H5T_NATIVE_DOUBLE);
}
void Hdf5File::write(const std::string& name, const std::vector<std::int32_t>& data,
                     const std::string& units, std::size_t columns) {
  write_typed(name, data, units, columns, H5T_NATIVE_INT32);
}
void Hdf5File::write(const std::string& name, const std::vector<std::int64_t>& data,
                     const std::string& units, std::size_t columns) {
  write_typed(name, data, units, columns, H5T_NATIVE_INT64);
}
void Hdf5File::write(const std::string& name, const std::vector<std::uint8_t>& data,
                     const std::string& units, std::size_t columns) {
  write_typed(name, data, units, columns, H5T_NATIVE_UINT8);
}

namespace {

template <typename T>
void write_attribute(hid_t file, const std::string& object, const std::string& name, hid_t type,
                     const T* value) {
  hid_t space = H5Screate(H5S_SCALAR);
  if (H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT);
  hid_t attr = H5Acreate_by_name(file, object.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                                 H5P_DEFAULT, H5P_DEFAULT);
  H5Sclose(space);
  if (attr < 0) throw std::runtime_error("HDF5: cannot create attribute " + object + "@" + name);
  const herr_t status = H5Awrite(attr, type, value);
  H5Aclose(attr);
  check(status, "cannot write attribute " + name);
}

}  // namespace

void Hdf5File::set_attribute(const std::string& object, const std::string& name, double value) {
  write_attribute(file_, object, name, H5T_NATIVE_DOUBLE, &value);
}
void Hdf5File::set_attribute(const std::string& object, const std::string& name,
                             std::int64_t value) {
  write_attribute(file_, object, name, H5T_NATIVE_INT64, &value);
}
void Hdf5File::set_attribute(const std::string& object, const std::string& name,
                             const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  write_attribute(file_, object, name, type, value.c_str());
  H5Tclose(type);
}

bool Hdf5File::exists(const std::string& name) const {
  // Check each level of the path: H5Lexists fails on a missing intermediate group.
  std::size_t pos = 0;
  while ((pos = name.find('/', pos + 1)) != std::string::npos) {
    if (H5Lexists(file_, name.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return H5Lexists(file_, name.c_str(), H5P_DEFAULT) > 0;
}

namespace {

template <typename T>
std::vector<T> read_dataset(hid_t file, const std::string& name, hid_t type) {
  hid_t dset = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (dset < 0) throw std::runtime_error("HDF5: no dataset " + name);
  hid_t space = H5Dget_space(dset);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  H5Sclose(space);
  std::vector<T> data(static_cast<std::size_t>(n));
  const herr_t status = n > 0 ? H5Dread(dset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) : 0;
  H5Dclose(dset);
  check(status, "cannot read dataset " + name);
  return data;
}

}  // namespace

std::string Hdf5File::read_string_attribute(const std::string& object,
                                            const std::string& name) const {
  hid_t attr = H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) throw std::runtime_error("HDF5: no attribute " + object + "@" + name);
  hid_t type = H5Aget_type(attr);
  const std::size_t size = H5Tget_size(type);
  std::string value(size, '\0');
  const herr_t status = H5Aread(attr, type, value.data());
  H5Tclose(type);
  H5Aclose(attr);
  check(status, "cannot read attribute " + name);
  const auto end = value.find('\0');
  if (end != std::string::npos) value.resize(end);
  return value;
}

double Hdf5File::read_number_attribute(const std::string& object, const std::string& name) const {
  hid_t attr = H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  if (attr < 0) throw std::runtime_error("HDF5: no attribute " + object + "@" + name);
  double value = 0;
  const herr_t status = H5Aread(attr, H5T_NATIVE_DOUBLE, &value);
  H5Aclose(attr);
  check(status, "cannot read attribute " + name + " as a number");
  return value;
}

void Hdf5File::write_text(const std::string& name, const std::string& text) {
  write(name, std::vector<std::uint8_t>(text.begin(), text.end()), "text");
}

std::string Hdf5File::read_text(const std::string& name) const {
  const auto bytes = read_dataset<std::uint8_t>(file_, name, H5T_NATIVE_UINT8);
  return std::string(bytes.begin(), bytes.end());
}

std::vector<double> Hdf5File::read_doubles(const std::string& name) const {
  return read_dataset<double>(file_, name, H5T_NATIVE_DOUBLE);
}
std::vector<std::int64_t> Hdf5File::read_integers(const std::string& name) const {
  return read_dataset<std::int64_t>(file_, name, H5T_NATIVE_INT64);
}

namespace {

herr_t collect_dataset(hid_t, const char* name, const H5O_info_t* info, void* names) {
  if (info->type == H5O_TYPE_DATASET)
    static_cast<std::vector<std::string>*>(names)->push_back(std::string("/") + name);
  return 0;
}

}  // namespace

std::vector<std::string> Hdf5File::dataset_names() const {
  std::vector<std::string> names;
  // The HDF5 1.10 form (Debian 12); 1.12 adds a fields argument.
  check(H5Ovisit(file_, H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &names),
        "cannot list the datasets");
  return names;
}

}  // namespace ringfrag
