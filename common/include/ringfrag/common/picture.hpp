// SPDX-License-Identifier: GPL-3.0-or-later
// PNG pictures of cells (cairo): the mesh with its surface cells, fragments coloured in their
// original positions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ringfrag/common/ring_mesh.hpp"

struct _cairo_surface;  // cairo_surface_t

namespace ringfrag {

/// Encodes `surface` as PNG in memory (cairo's status checked) and writes it with write_file:
/// atomically, every write checked; failures throw std::runtime_error naming `path`.
void write_png_file(const std::string& path, _cairo_surface* surface);

struct Rgb {
  double r = 0, g = 0, b = 0;  ///< in [0, 1]
};

struct LegendEntry {
  std::string label;
  Rgb color;
};

struct PictureOptions {
  int size_px = 1400;      ///< width and height of the square picture
  bool draw_edges = true;  ///< outline every cell (skipped automatically when cells are tiny)
  std::string title;
  std::vector<LegendEntry> legend;
  /// Optional, one per cell: cells of one region (a fragment) share a number, and the edges
  /// between two regions (the cracks) are drawn dark and thick over the cells, at any scale.
  std::vector<int> region;
};

/// Where draw_cells_png puts a point (x, y) of the mesh [l0]: at pixel (cx + scale·x,
/// cy − scale·y), the ring's diameter × 1.02 across the picture below its title band.
struct PictureFrame {
  PictureFrame(const RingMesh& mesh, const PictureOptions& options);
  double header;  ///< height of the title band [px] (0 without a title)
  double margin;  ///< [px]
  double scale;   ///< [px / l0]
  double cx, cy;  ///< the mesh's origin [px]
};

/// Draws each cell of `mesh` filled with `fill[c]` and writes the PNG atomically.
void draw_cells_png(const std::string& path, const RingMesh& mesh, const std::vector<Rgb>& fill,
                    const PictureOptions& options);

/// A colour for item `k` that differs visibly from its neighbours k±1 (golden-ratio hues).
Rgb distinct_color(std::size_t k);

/// The mesh picture: bulk cells grey, outer-surface cells orange, inner-surface cells blue.
void draw_mesh_png(const std::string& path, const RingMesh& mesh);

}  // namespace ringfrag
