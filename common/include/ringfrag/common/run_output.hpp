// SPDX-License-Identifier: GPL-3.0-or-later
// What every solver's run driver shares: the errors a run ends with, the progress line's
// duration format, and the fragment products (the /fragments table of run.h5 and
// fragments.png), so that DEM and FEM results read the same.
#pragma once

#include <stdexcept>
#include <string>

#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag {

/// The run was stopped on request (Ctrl-C): nothing was written under the final names.
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// NaN or blow-up, with the step and the body or node.
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "42 s", "3 min 07 s", "2 h 05 min".
std::string format_duration(double seconds);

/// The fragment table under /fragments: cell_fragment, mass, n_cells, type, powder,
/// center_of_mass, velocity (layout in docs/output.md).
void write_fragment_table(Hdf5File& file, const FragmentAnalysis& fragments);

/// The final state as people look at it: every cell at its original position, coloured by
/// fragment, powder dark grey.
void draw_fragments_png(const std::string& path, const RingMesh& mesh, const FragmentAnalysis& fragments,
                        const std::string& title);

}  // namespace ringfrag
