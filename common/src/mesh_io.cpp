// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/mesh_io.hpp"

#include <fmt/format.h>

#include <sstream>

#include "ringfrag/common/output_dir.hpp"

namespace ringfrag {

namespace {

std::vector<double> flatten(const std::vector<Vec2>& points) {
  std::vector<double> out;
  out.reserve(2 * points.size());
  for (const Vec2& p : points) {
    out.push_back(p.x);
    out.push_back(p.y);
  }
  return out;
}

/// XDMF "Mixed" topology: for each cell, the polygon type id 3, its vertex count, its vertex
/// indices into the node array.
std::vector<std::int64_t> mixed_topology(const RingMesh& mesh) {
  std::vector<std::int64_t> topo;
  topo.reserve(2 * mesh.n_cells() + mesh.vertices.size());
  for (std::size_t c = 0; c < mesh.n_cells(); ++c) {
    topo.push_back(3);
    topo.push_back(static_cast<std::int64_t>(mesh.vertex_count(c)));
    for (std::size_t k = mesh.vertex_offset[c]; k < mesh.vertex_offset[c + 1]; ++k)
      topo.push_back(static_cast<std::int64_t>(k));
  }
  return topo;
}

}  // namespace

void write_mesh(Hdf5File& file, const std::string& group, const RingMesh& mesh) {
  const std::string g = group.empty() || group.back() != '/' ? group + "/" : group;
  std::vector<std::int64_t> offsets(mesh.vertex_offset.begin(), mesh.vertex_offset.end());
  file.write(g + "cells/vertex_offset", offsets, "1");
  file.write(g + "cells/vertices", flatten(mesh.vertices), "l0", 2);
  file.write(g + "cells/area", mesh.area, "l0^2");
  file.write(g + "cells/centroid", flatten(mesh.centroid), "l0", 2);
  file.write(g + "cells/polar_moment", mesh.polar_moment, "l0^4");
  file.write(g + "cells/on_inner_surface", mesh.on_inner_surface, "1");
  file.write(g + "cells/on_outer_surface", mesh.on_outer_surface, "1");
  file.write(g + "cells/generator", flatten(mesh.generator), "l0", 2);
  std::vector<std::int32_t> link_cells;
  std::vector<double> link_edge, link_length;
  for (const Link& l : mesh.links) {
    link_cells.insert(link_cells.end(), {l.cell_a, l.cell_b});
    link_edge.insert(link_edge.end(), {l.edge_begin.x, l.edge_begin.y, l.edge_end.x, l.edge_end.y});
    link_length.push_back(l.length);
  }
  file.write(g + "links/cells", link_cells, "1", 2);
  file.write(g + "links/edge", link_edge, "l0", 4);
  file.write(g + "links/length", link_length, "l0");
  file.write(g + "xdmf/topology", mixed_topology(mesh), "1");
  std::vector<std::int64_t> cell_id(mesh.n_cells());
  for (std::size_t c = 0; c < cell_id.size(); ++c) cell_id[c] = static_cast<std::int64_t>(c);
  file.write(g + "cells/id", cell_id, "1");

  const std::string obj = g.substr(0, g.size() - 1);
  for (const MeshAttribute& attribute : mesh_attributes(mesh))
    std::visit([&](const auto& value) { file.set_attribute(obj, attribute.first, value); },
               attribute.second);
}

std::vector<MeshAttribute> mesh_attributes(const RingMesh& mesh) {
  const MeshParameters& p = mesh.parameters;
  return {
      {"outer_radius", mesh.outer_radius},
      {"inner_radius", mesh.inner_radius},
      {"thickness", p.thickness},
      {"lattice", std::string(p.lattice == LatticeType::poisson ? "poisson" : "vectorizable")},
      {"disorder", p.disorder},
      {"seed", static_cast<std::int64_t>(p.seed)},
      {"min_area", p.min_area},
      {"area_ring", mesh.area_ring},
      {"area_clipped", mesh.area_clipped},
      {"area_kept", mesh.area_kept},
      {"area_dropped", mesh.area_dropped},
      {"n_dropped", static_cast<std::int64_t>(mesh.n_dropped)},
      {"sliver_rule", std::string(p.sliver_rule == SliverRule::merge ? "merge" : "drop")},
      {"area_merged", mesh.area_merged},
      {"n_merged", static_cast<std::int64_t>(mesh.n_merged)},
      {"n_cells", static_cast<std::int64_t>(mesh.n_cells())},
      {"n_links", static_cast<std::int64_t>(mesh.n_links())},
  };
}

std::string xdmf_attribute(const std::string& h5_name, const XdmfAttribute& a, std::size_t n,
                           std::size_t indent) {
  const std::string pad(indent, ' ');
  const std::string dims =
      a.components == 1 ? fmt::format("{}", n) : fmt::format("{} {}", n, a.components);
  // Integer datasets of any width (uint8 flags, int32, int64) are read as 8-byte integers:
  // HDF5 converts them on reading.
  const char* number =
      a.integer ? "NumberType=\"Int\" Precision=\"8\"" : "NumberType=\"Float\" Precision=\"8\"";
  return fmt::format(
      "{0}<Attribute Name=\"{1}\" AttributeType=\"{2}\" Center=\"{3}\">\n"
      "{0} <DataItem Dimensions=\"{4}\" {5} Format=\"HDF\">{6}:{7}</DataItem>\n"
      "{0}</Attribute>\n",
      pad, a.name, a.components == 1 ? "Scalar" : "Vector", a.on_cells ? "Cell" : "Node", dims,
      number, h5_name, a.dataset);
}

std::string xdmf_normalized_time(double time_normalized, std::size_t indent) {
  const std::string pad(indent, ' ');
  const std::string value = fmt::format("{:.9g}", time_normalized);
  return fmt::format(
      "{0}<Information Name=\"t_normalized\" Value=\"{1}\"/>\n"
      "{0}<Attribute Name=\"t_normalized\" AttributeType=\"Scalar\" Center=\"Grid\">\n"
      "{0} <DataItem Dimensions=\"1\" NumberType=\"Float\" Precision=\"8\" "
      "Format=\"XML\">{1}</DataItem>\n"
      "{0}</Attribute>\n",
      pad, value);
}

std::string xdmf_time_unit(const std::string& time_unit, std::size_t indent) {
  return fmt::format("{}<Information Name=\"time_unit\" Value=\"{}\"/>\n", std::string(indent, ' '),
                     time_unit);
}

std::string xdmf_lines_grid(const std::string& h5_name, const XdmfLines& lines,
                            double time_normalized, std::size_t indent) {
  const std::string pad(indent, ' ');
  std::string x = fmt::format(
      "{0}<Grid Name=\"{1}\" GridType=\"Uniform\">\n"
      "{0} <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"{2}\">\n"
      "{0}  <DataItem Dimensions=\"{2} 2\" NumberType=\"Int\" Precision=\"8\" "
      "Format=\"HDF\">{3}:{4}</DataItem>\n"
      "{0} </Topology>\n"
      "{0} <Geometry GeometryType=\"XY\">\n"
      "{0}  <DataItem Dimensions=\"{5} 2\" NumberType=\"Float\" Precision=\"8\" "
      "Format=\"HDF\">{3}:{6}</DataItem>\n"
      "{0} </Geometry>\n",
      pad, lines.name, lines.n_lines, h5_name, lines.topology_dataset, lines.n_points,
      lines.geometry_dataset);
  for (const XdmfAttribute& a : lines.attributes)
    x += xdmf_attribute(h5_name, a, a.on_cells ? lines.n_lines : lines.n_points, indent + 1);
  if (time_normalized >= 0) x += xdmf_normalized_time(time_normalized, indent + 1);
  return x + pad + "</Grid>\n";
}

void write_xdmf(const std::string& path, const std::string& h5_name, const RingMesh& mesh,
                const std::string& mesh_group, const std::vector<XdmfGrid>& grids,
                const std::string& time_unit) {
  const std::string g =
      mesh_group.empty() || mesh_group.back() != '/' ? mesh_group + "/" : mesh_group;
  const std::size_t n_cells = mesh.n_cells();
  const std::size_t n_nodes = mesh.vertices.size();
  const std::size_t topo_size = 2 * n_cells + n_nodes;
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"2.0\">\n <Domain>\n";
  if (!time_unit.empty()) x << xdmf_time_unit(time_unit, 2);
  const bool series = grids.size() > 1;
  if (series) x << "  <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const XdmfGrid& grid : grids) {
    x << "  <Grid Name=\"" << grid.name << "\" GridType=\"Uniform\">\n";
    if (series) x << "   <Time Value=\"" << fmt::format("{:.9g}", grid.time) << "\"/>\n";
    x << "   <Topology TopologyType=\"Mixed\" NumberOfElements=\"" << n_cells << "\">\n"
      << "    <DataItem Dimensions=\"" << topo_size
      << "\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << h5_name << ":" << g
      << "xdmf/topology</DataItem>\n   </Topology>\n";
    x << "   <Geometry GeometryType=\"XY\">\n    <DataItem Dimensions=\"" << n_nodes
      << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5_name << ":"
      << (grid.geometry_dataset.empty() ? g + "cells/vertices" : grid.geometry_dataset)
      << "</DataItem>\n   </Geometry>\n";
    for (const XdmfAttribute& a : grid.attributes)
      x << xdmf_attribute(h5_name, a, a.on_cells ? n_cells : n_nodes, 3);
    if (grid.time_normalized >= 0) x << xdmf_normalized_time(grid.time_normalized, 3);
    x << "  </Grid>\n";
  }
  if (series) x << "  </Grid>\n";
  x << " </Domain>\n</Xdmf>\n";
  write_text_file(path, x.str());
}

void write_lines_xdmf(const std::string& path, const std::string& h5_name,
                      const std::vector<XdmfLineStep>& steps, const std::string& time_unit) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"2.0\">\n <Domain>\n";
  if (!time_unit.empty()) x << xdmf_time_unit(time_unit, 2);
  const bool series = steps.size() > 1;
  if (series) x << "  <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const XdmfLineStep& step : steps) {
    std::string grid = xdmf_lines_grid(h5_name, step.lines, step.time_normalized, 3);
    // The time goes inside the grid, after its opening line.
    if (series)
      grid.insert(grid.find('\n') + 1, fmt::format("    <Time Value=\"{:.9g}\"/>\n", step.time));
    x << grid;
  }
  if (series) x << "  </Grid>\n";
  x << " </Domain>\n</Xdmf>\n";
  write_text_file(path, x.str());
}

}  // namespace ringfrag
