// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/picture.hpp"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ringfrag/common/output_dir.hpp"

namespace ringfrag {

namespace {

Rgb hsv(double h, double s, double v) {
  const double i = std::floor(h * 6.0), f = h * 6.0 - i;
  const double p = v * (1 - s), q = v * (1 - f * s), t = v * (1 - (1 - f) * s);
  switch (static_cast<int>(i) % 6) {
    case 0:
      return {v, t, p};
    case 1:
      return {q, v, p};
    case 2:
      return {p, v, t};
    case 3:
      return {p, q, v};
    case 4:
      return {t, p, v};
    default:
      return {v, p, q};
  }
}

}  // namespace

Rgb distinct_color(std::size_t k) {
  const double golden = 0.618033988749895;
  const double h = std::fmod(0.11 + golden * static_cast<double>(k), 1.0);
  const double s = 0.55 + 0.35 * static_cast<double>((k / 3) % 2);
  const double v = 0.75 + 0.2 * static_cast<double>((k / 2) % 2);
  return hsv(h, s, v);
}

PictureFrame::PictureFrame(const RingMesh& mesh, const PictureOptions& options)
    : header(options.title.empty() ? 0.0 : 40.0), margin(20.0) {
  const double size = options.size_px;
  scale = (size - 2 * margin - header) / (2.0 * mesh.outer_radius * 1.02);
  cx = size / 2.0;
  cy = header + (size - header) / 2.0;
}

void draw_cells_png(const std::string& path, const RingMesh& mesh, const std::vector<Rgb>& fill,
                    const PictureOptions& options) {
  if (fill.size() != mesh.n_cells()) throw std::invalid_argument("draw_cells_png: fill size");
  const int size = options.size_px;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, size, size);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  const PictureFrame frame(mesh, options);
  const double header = frame.header, margin = frame.margin, scale = frame.scale;
  const double cx = frame.cx, cy = frame.cy;
  const bool edges = options.draw_edges && scale > 3.0;

  for (std::size_t c = 0; c < mesh.n_cells(); ++c) {
    const Vec2* v = mesh.cell_vertices(c);
    const std::size_t n = mesh.vertex_count(c);
    cairo_move_to(cr, cx + scale * v[0].x, cy - scale * v[0].y);
    for (std::size_t k = 1; k < n; ++k) cairo_line_to(cr, cx + scale * v[k].x, cy - scale * v[k].y);
    cairo_close_path(cr);
    cairo_set_source_rgb(cr, fill[c].r, fill[c].g, fill[c].b);
    if (edges) {
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
      cairo_set_line_width(cr, std::min(1.0, 0.06 * scale));
      cairo_stroke(cr);
    } else {
      // Fill and stroke with the same colour so that tiny cells leave no hairline gaps.
      cairo_fill_preserve(cr);
      cairo_set_line_width(cr, 0.5);
      cairo_stroke(cr);
    }
  }

  if (!options.region.empty()) {
    if (options.region.size() != mesh.n_cells())
      throw std::invalid_argument("draw_cells_png: region size");
    // A crack is the shared edge of a link whose two cells lie in different regions: thicker
    // than a cell's outline, so that pieces of one colour read as pieces.
    cairo_set_source_rgb(cr, 0.05, 0.05, 0.05);
    cairo_set_line_width(cr, std::max(1.5, 0.15 * scale));
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    for (const Link& link : mesh.links) {
      if (options.region[static_cast<std::size_t>(link.cell_a)] ==
          options.region[static_cast<std::size_t>(link.cell_b)])
        continue;
      cairo_move_to(cr, cx + scale * link.edge_begin.x, cy - scale * link.edge_begin.y);
      cairo_line_to(cr, cx + scale * link.edge_end.x, cy - scale * link.edge_end.y);
    }
    cairo_stroke(cr);
  }

  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  if (!options.title.empty()) {
    cairo_set_font_size(cr, 20);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, margin, 28);
    cairo_show_text(cr, options.title.c_str());
  }
  double y = header + 24;
  cairo_set_font_size(cr, 16);
  for (const LegendEntry& entry : options.legend) {
    cairo_rectangle(cr, margin, y - 12, 14, 14);
    cairo_set_source_rgb(cr, entry.color.r, entry.color.g, entry.color.b);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, margin + 20, y);
    cairo_show_text(cr, entry.label.c_str());
    y += 22;
  }

  cairo_surface_flush(surface);
  cairo_destroy(cr);
  try {
    write_png_file(path, surface);
  } catch (...) {
    cairo_surface_destroy(surface);
    throw;
  }
  cairo_surface_destroy(surface);
}

void write_png_file(const std::string& path, cairo_surface_t* surface) {
  std::string png;
  const cairo_status_t status = cairo_surface_write_to_png_stream(
      surface,
      [](void* closure, const unsigned char* data, unsigned int length) {
        static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
        return CAIRO_STATUS_SUCCESS;
      },
      &png);
  if (status != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("cannot write " + path + ": " + cairo_status_to_string(status));
  write_file(path, png.data(), png.size());
}

void draw_mesh_png(const std::string& path, const RingMesh& mesh) {
  const Rgb bulk{0.82, 0.82, 0.82}, outer{0.95, 0.55, 0.15}, inner{0.25, 0.5, 0.9};
  std::vector<Rgb> fill(mesh.n_cells(), bulk);
  for (std::size_t c = 0; c < mesh.n_cells(); ++c) {
    if (mesh.on_outer_surface[c]) fill[c] = outer;
    if (mesh.on_inner_surface[c]) fill[c] = inner;
  }
  PictureOptions options;
  options.title = fmt::format(
      "ringfrag mesh: R = {} l0, thickness = {}, {} cells, {} links, seed {}", mesh.outer_radius,
      mesh.parameters.thickness, mesh.n_cells(), mesh.n_links(), mesh.parameters.seed);
  options.legend = {{"outer surface", outer}, {"inner surface", inner}, {"bulk", bulk}};
  draw_cells_png(path, mesh, fill, options);
}

}  // namespace ringfrag
