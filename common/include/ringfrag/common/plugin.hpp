// SPDX-License-Identifier: GPL-3.0-or-later
// Parts of the program that are loaded on first use (docs/architecture.md, "Plugins"). The FEM
// solver (deal.II, gmsh, TBB, Trilinos) and the parallel linear solver (PETSc) are shared
// libraries of their own, libringfrag-NAME.so in the directory of libringfrag-common.so, opened
// when a command first needs them: the commands that do not (--version, config, mesh, dem, a DEM
// sweep) start without loading the ~150 shared libraries behind them, which took most of a
// second before any of our code ran.
//
// A plugin's entry is one extern "C" function returning a struct of function pointers (the
// FEM's fem/fem_solver.hpp, the linear solver's common/sparse_solver.hpp), with an interface
// version that is checked on opening, so that a plugin of another build is refused by name
// rather than called with the wrong layout.
#pragma once

#include <string>

namespace ringfrag {

/// The directory of libringfrag-common.so: build/lib in the build tree, lib/ringfrag where it is
/// installed (what else is installed is found from there, e.g. the figures' Python package).
std::string library_directory();

/// The file of plugin `name`: libringfrag-NAME.so in library_directory().
std::string plugin_path(const std::string& name);

/// The address of `symbol` in plugin `name`, opened on first use (thread-safe; never closed).
/// Throws std::runtime_error naming the file and the loader's reason when the plugin cannot be
/// opened or has no such symbol.
void* plugin_symbol(const std::string& name, const char* symbol);

/// The entry struct that the plugin's `const Entry* symbol()` returns. Entry has
/// `static constexpr int version` and a member `int interface_version`; a plugin whose version
/// differs is refused (std::runtime_error).
template <class Entry>
const Entry& plugin_entry(const std::string& name, const char* symbol);

namespace detail {
[[noreturn]] void plugin_version_mismatch(const std::string& name, int found, int expected);
}

template <class Entry>
const Entry& plugin_entry(const std::string& name, const char* symbol) {
  using Get = const Entry* (*)();
  const auto get = reinterpret_cast<Get>(plugin_symbol(name, symbol));
  const Entry* entry = get();
  if (entry->interface_version != Entry::version)
    detail::plugin_version_mismatch(name, entry->interface_version, Entry::version);
  return *entry;
}

}  // namespace ringfrag
