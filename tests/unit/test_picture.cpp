// SPDX-License-Identifier: GPL-3.0-or-later
// fragments.png shows its pieces: the cracks between fragments are drawn dark and thick over the
// cells, so that a ring broken into pieces of one colour does not look whole (docs/output.md).
#include <cairo.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/picture.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/run_output.hpp"

namespace {

using namespace ringfrag;

/// The grey level (0 black … 255 white) of the picture at a point of the mesh [l0], where
/// draw_cells_png puts it (PictureFrame).
struct Picture {
  Picture(const std::string& path, const PictureFrame& where)
      : surface(cairo_image_surface_create_from_png(path.c_str())), frame(where) {}
  ~Picture() { cairo_surface_destroy(surface); }
  Picture(const Picture&) = delete;
  Picture& operator=(const Picture&) = delete;
  int grey(Vec2 p) const {
    const int x = static_cast<int>(frame.cx + frame.scale * p.x);
    const int y = static_cast<int>(frame.cy - frame.scale * p.y);
    const unsigned char* row =
        cairo_image_surface_get_data(surface) + y * cairo_image_surface_get_stride(surface);
    const std::uint32_t pixel = reinterpret_cast<const std::uint32_t*>(row)[x];
    return static_cast<int>(((pixel >> 16 & 0xff) + (pixel >> 8 & 0xff) + (pixel & 0xff)) / 3);
  }
  cairo_surface_t* surface;
  PictureFrame frame;
};

TEST(FragmentsPicture, CracksBetweenPiecesAreDrawnDarkAndNothingElse) {
  MeshParameters p;
  p.outer_radius = 20;
  p.thickness = 0.3;
  const RingMesh mesh = build_ring_mesh(p);
  // Two kinds of links: those crossing the x = 0 line are broken (two half rings), the rest
  // intact.
  std::vector<std::uint8_t> intact(mesh.n_links(), 1);
  std::vector<std::size_t> broken, kept;
  for (std::size_t i = 0; i < mesh.n_links(); ++i) {
    const Link& l = mesh.links[i];
    const bool crosses = (mesh.centroid[l.cell_a].x < 0) != (mesh.centroid[l.cell_b].x < 0);
    intact[i] = crosses ? 0 : 1;
    (crosses ? broken : kept).push_back(i);
  }
  ASSERT_GT(broken.size(), 4u);
  const FragmentAnalysis fragments =
      identify_fragments(mesh, std::vector<double>(mesh.area), intact);
  ASSERT_EQ(fragments.fragments.size(), 2u);

  const std::string path = (std::filesystem::temp_directory_path() /
                            ("ringfrag_test_picture_" + std::to_string(::getpid()) + ".png"))
                               .string();
  draw_fragments_png(path, mesh, fragments, "two halves", FragmentColours::type);
  PictureOptions titled;  // the picture's layout: the default size, with a title
  titled.title = "two halves";
  const Picture picture(path, PictureFrame(mesh, titled));
  std::filesystem::remove(path);
  const auto midpoint = [&](std::size_t i) {
    const Link& l = mesh.links[i];
    return Vec2{(l.edge_begin.x + l.edge_end.x) / 2, (l.edge_begin.y + l.edge_end.y) / 2};
  };
  // Every crack is near black (0.05 of white: 13) at its middle.
  for (const std::size_t i : broken) EXPECT_LE(picture.grey(midpoint(i)), 20) << i;
  // An edge inside a piece is a cell outline (0.15 grey, about 1 px): lighter at its middle,
  // save where it meets a crack; at least 9 in 10 of them.
  std::size_t light = 0;
  for (const std::size_t i : kept) light += picture.grey(midpoint(i)) > 25 ? 1 : 0;
  EXPECT_GE(10 * light, 9 * kept.size()) << light << " of " << kept.size();
}

}  // namespace
