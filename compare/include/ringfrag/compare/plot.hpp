// SPDX-License-Identifier: GPL-3.0-or-later
// XY charts as PNG pictures (cairo) for the scientific plots of a fragmentation campaign: phase
// diagrams, fractions and masses of fragment types against strain rate, fragment-mass
// distributions, time scales with error bars, data collapses.
//
// A chart is plain data (Chart: axes, series, size); layout_chart() turns it into pixel
// geometry (plot area, axis ranges, ticks, legend box) without drawing, so that the mapping from
// data to pixels can be tested on its own, and draw_chart_png() paints exactly that layout.
//
// Data that an axis cannot show — NaN, ±inf, and values <= 0 on a logarithmic axis — is
// skipped point by point (a line is broken there), never an error. Inconsistent input that is
// a programmer error (x, y and y_error of different sizes, an impossible fixed axis range, an
// unknown legend position, a non-positive picture size) throws std::invalid_argument.
//
// Used only by the campaign analysis, hence in compare/; the namespace is plain `ringfrag`
// because nothing here knows about campaigns (it draws any XY data).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/picture.hpp"  // Rgb

namespace ringfrag {

/// Marker shapes; `automatic` picks plot_marker(series index).
enum class MarkerShape {
  automatic,
  circle,
  square,
  triangle_up,
  diamond,
  triangle_down,
  pentagon,
  hexagon,
  cross,
};

struct Series {
  std::string label;            ///< legend text; an empty label keeps the series out of the legend
  std::vector<double> x, y;     ///< same size
  std::vector<double> y_error;  ///< empty, or one symmetric error (±) per point; NaN: no bar
  bool line = true;             ///< join consecutive drawable points
  bool markers = true;
  int color = -1;          ///< index into plot_palette(); -1: the series' own index
  std::optional<Rgb> rgb;  ///< an explicit colour; overrides `color`
  MarkerShape marker = MarkerShape::automatic;
};

struct Axis {
  std::string label;
  bool log = false;                ///< base-10 logarithmic
  std::optional<double> min, max;  ///< fixed limits; unset: from the data with 5 % padding
};

struct Chart {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  int width_px = 1000, height_px = 700;
  /// "best" (inside the plot, where it covers the fewest data), "upper right", "upper left",
  /// "lower left", "lower right", "center right", "center left", "upper center",
  /// "lower center", "outside right" (right of the plot area, which shrinks) or "none".
  std::string legend_position = "best";
};

/// Colour `index` of the Okabe–Ito palette (colour-blind safe), cycling after 8; the
/// palette's yellow comes last because it is faint on white.
Rgb plot_palette(int index);
/// Marker shape `index` (circle, square, triangle up, diamond, ...), cycling after 8.
MarkerShape plot_marker(int index);

/// A tick label: `text` followed by `superscript` set raised and smaller, as in "10" "−3".
/// Both use U+2212 for minus signs and U+00D7 for "×".
struct TickLabel {
  std::string text;
  std::string superscript;
  /// ASCII form for logs and tests: "0.5", "10^-3", "2x10^5".
  std::string plain() const;
};

struct AxisTicks {
  std::vector<double> major;      ///< labelled ticks, increasing, inside [lo, hi]
  std::vector<TickLabel> labels;  ///< one per major tick
  std::vector<double> minor;      ///< unlabelled ticks, increasing, inside [lo, hi]
  /// Linear steps (also a log axis narrower than a factor ~3): the spacing, 1, 2 or 5 × 10^k.
  /// Log axes labelled at decades: the number of decades between labels (1, 2, 3, 5, 10, ...).
  /// Log axes labelled at 1-2-5 (or 1…9) × 10^k: 0.
  double step = 0;
  bool decades = false;  ///< log axis labelled at powers of ten
};

/// "Nice" ticks for the range [lo, hi] (lo < hi, both finite; both > 0 when `log`) with at most
/// `max_major` labelled ticks (>= 2) where the range allows. Linear: 1-2-5 steps, minor ticks
/// splitting each step in 4 or 5. Log: decades (every n-th decade when they are too many) with
/// minor ticks at 2…9 × 10^k; a range of less than two decades: labels at 1-2-5 × 10^k (or
/// 1-3, or 1…9 × 10^k, whichever first gives 3 labels), and linear steps when none gives two.
AxisTicks axis_ticks(double lo, double hi, bool log, int max_major = 8);

struct PixelPoint {
  double x = 0, y = 0;
};
struct PixelRect {
  double x = 0, y = 0, width = 0, height = 0;  ///< top-left corner and size
};

/// Where a chart's parts go, in cairo image coordinates: pixel (i, j) is the unit square
/// [i, i+1) × [j, j+1), y grows downwards.
struct ChartLayout {
  double left = 0, top = 0, right = 0, bottom = 0;    ///< the plot area (inside the frame)
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;  ///< the data range shown
  bool x_log = false, y_log = false;
  AxisTicks x_ticks, y_ticks;
  bool has_data = false;         ///< at least one drawable point
  std::string legend_placement;  ///< the resolved position ("upper left", ...); empty: none
  PixelRect legend_box;          ///< valid when legend_placement is not empty

  /// Data → pixel; NaN for a value the axis cannot show (<= 0 on a log axis, non-finite).
  /// Values outside the range map outside the plot area (drawing clips them).
  double x_to_pixel(double x) const;
  double y_to_pixel(double y) const;
  PixelPoint to_pixel(double x, double y) const { return {x_to_pixel(x), y_to_pixel(y)}; }
};

/// The layout of `chart` on a chart.width_px × chart.height_px picture; validates the chart.
ChartLayout layout_chart(const Chart& chart);

/// Draws `chart` and writes it as a PNG, atomically (the file appears complete or not at all).
void draw_chart_png(const std::string& path, const Chart& chart);

/// Draws `charts` as panels of one PNG, row by row with `columns` panels per row. Every panel
/// is laid out in a cell as large as the largest chart (max width_px × max height_px).
void draw_charts_png(const std::string& path, const std::vector<Chart>& charts, int columns);

}  // namespace ringfrag
