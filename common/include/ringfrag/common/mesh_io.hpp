// SPDX-License-Identifier: GPL-3.0-or-later
// The mesh in HDF5 (layout in docs/output.md) and XDMF companions that let ParaView open
// cell data stored in HDF5.
#pragma once

#include <string>
#include <vector>

#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag {

/// Writes the mesh under `group` (e.g. "/mesh"): cells/…, links/…, xdmf/… and attributes.
void write_mesh(Hdf5File& file, const std::string& group, const RingMesh& mesh);

/// A cell- or node-centred array in an HDF5 file, shown by ParaView.
struct XdmfAttribute {
  std::string name;
  std::string dataset;         ///< path inside the HDF5 file
  std::size_t components = 1;  ///< 1 (scalar) or 3 (vector; store 2D vectors with z = 0)
  bool on_cells = true;
  bool integer = false;
};

/// One polygon grid (one time step): topology and geometry datasets as written by write_mesh
/// (or a displaced geometry dataset), plus attributes.
struct XdmfGrid {
  std::string name;
  double time = 0.0;
  std::string geometry_dataset;  ///< (n_nodes × 2) doubles
  std::vector<XdmfAttribute> attributes;
};

/// Writes an XDMF 2 file for polygon cells stored by write_mesh under `mesh_group` in the HDF5
/// file `h5_name` (a path relative to the XDMF file). Several grids become a time series.
void write_xdmf(const std::string& path, const std::string& h5_name, const RingMesh& mesh,
                const std::string& mesh_group, const std::vector<XdmfGrid>& grids);

}  // namespace ringfrag
