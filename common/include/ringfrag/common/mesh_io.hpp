// SPDX-License-Identifier: GPL-3.0-or-later
// The mesh in HDF5 (layout in docs/output.md) and XDMF companions that let ParaView open
// cell data stored in HDF5.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/ring_mesh.hpp"

namespace ringfrag {

/// Writes the mesh under `group` (e.g. "/mesh"): cells/…, links/…, xdmf/… and attributes.
void write_mesh(Hdf5File& file, const std::string& group, const RingMesh& mesh);

/// The attributes of the mesh group write_mesh writes (radii [l0], thickness, lattice, seed,
/// areas [l0²], counts), in that order: the one list, for the file and for the Python module.
using MeshAttribute = std::pair<std::string, std::variant<double, std::int64_t, std::string>>;
std::vector<MeshAttribute> mesh_attributes(const RingMesh& mesh);

/// A cell- or node-centred array in an HDF5 file, shown by ParaView.
struct XdmfAttribute {
  std::string name;
  std::string dataset;         ///< path inside the HDF5 file
  std::size_t components = 1;  ///< 1 (scalar) or 3 (vector; store 2D vectors with z = 0)
  bool on_cells = true;
  bool integer = false;
};

/// Line cells between points: the links between cells, where the cracks open.
struct XdmfLines {
  std::string name = "links";
  std::string geometry_dataset;  ///< (n_points × 2) doubles
  std::size_t n_points = 0;
  std::string topology_dataset;  ///< (n_lines × 2) integers: the two points of every line
  std::size_t n_lines = 0;
  std::vector<XdmfAttribute> attributes;  ///< on_cells: one value per line, else per point
};

/// One polygon grid (one time step): topology and geometry datasets as written by write_mesh
/// (or a displaced geometry dataset), plus attributes.
struct XdmfGrid {
  std::string name;
  double time = 0.0;
  std::string geometry_dataset;  ///< (n_nodes × 2) doubles
  std::vector<XdmfAttribute> attributes;
  /// The time in R/v_e, written beside `time` (xdmf_normalized_time); < 0: not written.
  double time_normalized = -1.0;
};

/// One time step of line cells.
struct XdmfLineStep {
  double time = 0.0;
  double time_normalized = -1.0;  ///< [R/v_e]; < 0: not written
  XdmfLines lines;
};

/// Writes an XDMF 2 file for polygon cells stored by write_mesh under `mesh_group` in the HDF5
/// file `h5_name` (a path relative to the XDMF file). Several grids become a time series.
/// A non-empty `time_unit` ("R/v_e = 32.4 t") is written as the Domain's Information
/// "time_unit".
void write_xdmf(const std::string& path, const std::string& h5_name, const RingMesh& mesh,
                const std::string& mesh_group, const std::vector<XdmfGrid>& grids,
                const std::string& time_unit = "");

/// Writes an XDMF 2 file of line cells over the HDF5 file `h5_name`: a time series when there
/// are several steps; `time_unit` as for write_xdmf.
void write_lines_xdmf(const std::string& path, const std::string& h5_name,
                      const std::vector<XdmfLineStep>& steps, const std::string& time_unit);

/// The pieces every run.xdmf is made of (the polygon writer above, the FEM's triangles): one
/// attribute over `count` values, with `indent` spaces before each line.
std::string xdmf_attribute(const std::string& h5_name, const XdmfAttribute& attribute,
                           std::size_t count, std::size_t indent);
/// A Uniform grid of line cells, with the step's normalised time if `time_normalized` >= 0.
std::string xdmf_lines_grid(const std::string& h5_name, const XdmfLines& lines,
                            double time_normalized, std::size_t indent);
/// The time of a step in R/v_e, for the inside of a Uniform grid: an Information element and a
/// grid-centred attribute "t_normalized" (ParaView shows it as field data).
std::string xdmf_normalized_time(double time_normalized, std::size_t indent);
/// The Domain's Information "time_unit": what the Time values are measured in.
std::string xdmf_time_unit(const std::string& time_unit, std::size_t indent);

}  // namespace ringfrag
