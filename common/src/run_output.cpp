// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/run_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "ringfrag/common/picture.hpp"

namespace ringfrag {

std::string format_duration(double s) {
  if (s < 60) return fmt::format("{:.0f} s", s);
  if (s < 3600) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f} h {:02.0f} min", std::floor(s / 3600), std::fmod(s / 60, 60));
}

void write_fragment_table(Hdf5File& h5, const FragmentAnalysis& fragments) {
  const std::size_t nf = fragments.fragments.size();
  std::vector<std::int64_t> cell_fragment(fragments.fragment_of_cell.begin(), fragments.fragment_of_cell.end());
  std::vector<double> f_mass(nf), f_com, f_vel;
  std::vector<std::int64_t> f_cells(nf), f_type(nf);
  std::vector<std::uint8_t> f_powder(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const Fragment& fr = fragments.fragments[f];
    f_mass[f] = fr.mass;
    f_cells[f] = static_cast<std::int64_t>(fr.cells.size());
    f_type[f] = static_cast<std::int64_t>(fr.type);
    f_powder[f] = fr.powder;
    f_com.insert(f_com.end(), {fr.center_of_mass.x, fr.center_of_mass.y});
    f_vel.insert(f_vel.end(), {fr.velocity.x, fr.velocity.y});
  }
  h5.write("/fragments/cell_fragment", cell_fragment);
  h5.write("/fragments/mass", f_mass);
  h5.write("/fragments/n_cells", f_cells);
  h5.write("/fragments/type", f_type);
  h5.write("/fragments/powder", f_powder);
  h5.write("/fragments/center_of_mass", f_com, 2);
  h5.write("/fragments/velocity", f_vel, 2);
  h5.set_attribute("/fragments", "type_names", std::string("0 spanning, 1 inner_surface, 2 outer_surface, 3 bulk"));
}

void draw_fragments_png(const std::string& path, const RingMesh& mesh, const FragmentAnalysis& fragments,
                        const std::string& title) {
  std::vector<Rgb> fill(mesh.n_cells());
  const Rgb powder{0.25, 0.25, 0.25};
  for (std::size_t c = 0; c < mesh.n_cells(); ++c) {
    const auto f = static_cast<std::size_t>(fragments.fragment_of_cell[c]);
    fill[c] = fragments.fragments[f].powder ? powder : distinct_color(f);
  }
  PictureOptions picture;
  picture.title = title;
  picture.legend = {{"powder (single cells)", powder}};
  draw_cells_png(path, mesh, fill, picture);
}

}  // namespace ringfrag
