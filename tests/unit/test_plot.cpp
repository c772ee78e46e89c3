// SPDX-License-Identifier: GPL-3.0-or-later
// The XY chart module: data → pixel mapping, nice ticks, automatic ranges, the skipping of data
// an axis cannot show, the pictures themselves (read back and inspected pixel by pixel), the
// errors for inconsistent input, and one example of each campaign plot.
#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "ringfrag/compare/plot.hpp"

namespace {

namespace fs = std::filesystem;
using ringfrag::Axis;
using ringfrag::AxisTicks;
using ringfrag::Chart;
using ringfrag::ChartLayout;
using ringfrag::Rgb;
using ringfrag::Series;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

/// A fresh, empty directory for one test.
fs::path scratch_dir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("ringfrag_plot_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Pixel {
  int r = 0, g = 0, b = 0;
};

/// A PNG read back with cairo.
class Image {
 public:
  explicit Image(const fs::path& path) {
    cairo_surface_t* surface = cairo_image_surface_create_from_png(path.c_str());
    status_ = cairo_surface_status(surface);
    if (status_ == CAIRO_STATUS_SUCCESS) {
      cairo_surface_flush(surface);
      width_ = cairo_image_surface_get_width(surface);
      height_ = cairo_image_surface_get_height(surface);
      const int stride = cairo_image_surface_get_stride(surface);
      const unsigned char* data = cairo_image_surface_get_data(surface);
      pixels_.resize(static_cast<std::size_t>(width_) * height_);
      for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x)
          pixels_[static_cast<std::size_t>(y) * width_ + x] =
              *reinterpret_cast<const std::uint32_t*>(data +
                                                      static_cast<std::ptrdiff_t>(y) * stride +
                                                      4 * static_cast<std::ptrdiff_t>(x));
    }
    cairo_surface_destroy(surface);
  }
  bool ok() const { return status_ == CAIRO_STATUS_SUCCESS; }
  int width() const { return width_; }
  int height() const { return height_; }
  /// The pixel containing the image point (x, y) (cairo coordinates).
  Pixel at(double x, double y) const {
    const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
    if (i < 0 || j < 0 || i >= width_ || j >= height_) return {-1000, -1000, -1000};
    const std::uint32_t v = pixels_[static_cast<std::size_t>(j) * width_ + i];  // xRGB
    return {static_cast<int>((v >> 16) & 0xFF), static_cast<int>((v >> 8) & 0xFF),
            static_cast<int>(v & 0xFF)};
  }

 private:
  cairo_status_t status_ = CAIRO_STATUS_NULL_POINTER;
  int width_ = 0, height_ = 0;
  std::vector<std::uint32_t> pixels_;
};

/// Largest channel difference between a pixel and a colour, in 8-bit units.
int distance(const Pixel& p, const Rgb& c) {
  return std::max({std::abs(p.r - static_cast<int>(std::lround(255 * c.r))),
                   std::abs(p.g - static_cast<int>(std::lround(255 * c.g))),
                   std::abs(p.b - static_cast<int>(std::lround(255 * c.b)))});
}

/// The smallest distance to `c` among the 3 × 3 pixels around (x, y): a line or bar about two
/// pixels wide fully covers at least one of them, wherever it falls relative to the pixel grid.
int nearest_distance(const Image& image, double x, double y, const Rgb& c) {
  int best = 1000;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy) best = std::min(best, distance(image.at(x + dx, y + dy), c));
  return best;
}

Series series(std::vector<double> x, std::vector<double> y, std::string label = "") {
  Series s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

bool is_one_two_five(double step) {
  const double decade = std::pow(10.0, std::floor(std::log10(step) + 1e-12));
  const double m = step / decade;
  return std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9;
}

/// The 1-2-5 step after `step`: 1 → 2, 2 → 5, 5 → 10.
double next_step(double step) {
  const double decade = std::pow(10.0, std::floor(std::log10(step) + 1e-12));
  return std::abs(step / decade - 2) < 1e-9 ? 2.5 * step : 2 * step;
}

std::vector<std::string> plain_labels(const AxisTicks& ticks) {
  std::vector<std::string> labels;
  for (const auto& label : ticks.labels) labels.push_back(label.plain());
  return labels;
}

// ---------------------------------------------------------------------------------------------
// Files.

TEST(Plot, WritesPngOfRequestedSizeAtomically) {
  const fs::path dir = scratch_dir("size");
  Chart chart;
  chart.title = "size";
  chart.width_px = 640;
  chart.height_px = 480;
  chart.series.push_back(series({1, 2, 3}, {3, 1, 2}, "a"));
  const fs::path path = dir / "chart.png";
  ringfrag::draw_chart_png(path.string(), chart);
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".tmp")) << "temporary left behind";
  const Image image(path);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image.width(), 640);
  EXPECT_EQ(image.height(), 480);
  fs::remove_all(dir);
}

TEST(Plot, UnwritablePathThrowsRuntimeError) {
  Chart chart;
  chart.series.push_back(series({1, 2}, {1, 2}));
  EXPECT_THROW(ringfrag::draw_chart_png("/nonexistent_ringfrag_dir/x.png", chart),
               std::runtime_error);
}

// ---------------------------------------------------------------------------------------------
// Data → pixel mapping.

TEST(Plot, LogAxisMapsDecadesToEqualPixelDistances) {
  Chart chart;
  chart.x = {"x", true, 1e-3, 1e3};
  chart.y = {"y", true, 1e-6, 1.0};
  chart.series.push_back(series({1e-2, 1e2}, {1e-4, 1e-1}));
  const ChartLayout layout = ringfrag::layout_chart(chart);
  ASSERT_GT(layout.right - layout.left, 100);
  ASSERT_GT(layout.bottom - layout.top, 100);
  // Tolerance 1e-9 px: the mapping is a few floating-point operations on numbers ~1000.
  EXPECT_NEAR(layout.x_to_pixel(1e-3), layout.left, 1e-9);
  EXPECT_NEAR(layout.x_to_pixel(1e3), layout.right, 1e-9);
  EXPECT_NEAR(layout.y_to_pixel(1e-6), layout.bottom, 1e-9);
  EXPECT_NEAR(layout.y_to_pixel(1.0), layout.top, 1e-9);
  const double x_decade = (layout.right - layout.left) / 6;
  const double y_decade = (layout.bottom - layout.top) / 6;
  for (int k = -3; k < 3; ++k) {
    const double lo = std::pow(10.0, k), hi = std::pow(10.0, k + 1);
    EXPECT_NEAR(layout.x_to_pixel(hi) - layout.x_to_pixel(lo), x_decade, 1e-9) << "decade " << k;
  }
  for (int k = -6; k < 0; ++k) {
    const double lo = std::pow(10.0, k), hi = std::pow(10.0, k + 1);
    EXPECT_NEAR(layout.y_to_pixel(lo) - layout.y_to_pixel(hi), y_decade, 1e-9) << "decade " << k;
  }
  // Equal ratios, equal distances, anywhere: 2 → 6 spans as much as 50 → 150.
  EXPECT_NEAR(layout.x_to_pixel(6) - layout.x_to_pixel(2),
              layout.x_to_pixel(150) - layout.x_to_pixel(50), 1e-9);
  // Values a log axis cannot show map to NaN.
  EXPECT_TRUE(std::isnan(layout.x_to_pixel(0)));
  EXPECT_TRUE(std::isnan(layout.x_to_pixel(-1)));
  EXPECT_TRUE(std::isnan(layout.y_to_pixel(nan)));
}

TEST(Plot, LinearAxisMapsLinearly) {
  Chart chart;
  chart.x.min = -2;
  chart.x.max = 6;
  chart.y.min = 10;
  chart.y.max = 20;
  const ChartLayout layout = ringfrag::layout_chart(chart);
  EXPECT_NEAR(layout.x_to_pixel(2), 0.5 * (layout.left + layout.right), 1e-9);
  EXPECT_NEAR(layout.y_to_pixel(15), 0.5 * (layout.top + layout.bottom), 1e-9);
  EXPECT_NEAR(layout.y_to_pixel(10), layout.bottom, 1e-9);
  const auto p = layout.to_pixel(-2, 20);
  EXPECT_NEAR(p.x, layout.left, 1e-9);
  EXPECT_NEAR(p.y, layout.top, 1e-9);
  // The plot area lies inside the picture with room for labels on the left and below.
  EXPECT_GT(layout.left, 30);
  EXPECT_LT(layout.right, chart.width_px);
  EXPECT_GT(layout.top, 0);
  EXPECT_LT(layout.bottom, chart.height_px - 30);
}

TEST(Plot, AutomaticRangesArePaddedByFivePercent) {
  Chart chart;
  chart.y.log = true;
  // Points the log y axis cannot show, or with a non-finite coordinate, count for neither axis.
  chart.series.push_back(series({0, 4, 10, 7, 8, nan, 9, 6}, {1e-2, 1, 1e2, -5, 0, 1e6, inf, nan}));
  const ChartLayout layout = ringfrag::layout_chart(chart);
  EXPECT_TRUE(layout.has_data);
  // Linear: data [0, 10], 5 % of the span on each side. Tolerance: rounding only.
  EXPECT_NEAR(layout.x_min, -0.5, 1e-12);
  EXPECT_NEAR(layout.x_max, 10.5, 1e-12);
  // Log: data [1e-2, 1e2] = 4 decades, 0.2 decades on each side.
  EXPECT_NEAR(std::log10(layout.y_min), -2.2, 1e-12);
  EXPECT_NEAR(std::log10(layout.y_max), 2.2, 1e-12);
}

TEST(Plot, FixedLimitsAreKeptAndOneSidedLimitsPadTheOtherSide) {
  Chart chart;
  chart.x.min = 0;
  chart.y.max = 1;
  chart.series.push_back(series({1, 3}, {0.2, 0.6}));
  const ChartLayout layout = ringfrag::layout_chart(chart);
  EXPECT_EQ(layout.x_min, 0);
  EXPECT_NEAR(layout.x_max, 3 + 0.05 * 3, 1e-12);  // span measured from the fixed 0
  EXPECT_EQ(layout.y_max, 1);
  EXPECT_NEAR(layout.y_min, 0.2 - 0.05 * 0.8, 1e-12);
}

TEST(Plot, SinglePointGetsANonDegenerateRange) {
  Chart chart;
  chart.x.log = true;
  chart.series.push_back(series({100}, {5}));
  const ChartLayout layout = ringfrag::layout_chart(chart);
  EXPECT_NEAR(std::log10(layout.x_min), 1.5, 1e-12);  // half a decade each side
  EXPECT_NEAR(std::log10(layout.x_max), 2.5, 1e-12);
  EXPECT_NEAR(layout.y_min, 4.5, 1e-12);  // 10 % of the value each side
  EXPECT_NEAR(layout.y_max, 5.5, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Ticks.

TEST(PlotTicks, LinearTicksAreOneTwoFiveStepsCoveringTheRange) {
  const std::vector<std::pair<double, double>> ranges = {
      {0, 1},      {-3.7, 12.2}, {0.00013, 0.00057}, {1e5, 3.2e6}, {-1, -0.5}, {-1e-9, 1e-9},
      {998, 1003}, {0, 7},       {-0.05, 1.05}};
  for (const auto& [lo, hi] : ranges) {
    for (const int max_major : {2, 4, 6, 8, 10}) {
      const AxisTicks ticks = ringfrag::axis_ticks(lo, hi, false, max_major);
      SCOPED_TRACE(::testing::Message() << "[" << lo << ", " << hi << "] max " << max_major);
      EXPECT_FALSE(ticks.decades);
      EXPECT_TRUE(is_one_two_five(ticks.step)) << ticks.step;
      ASSERT_GE(ticks.major.size(), 2u);
      // At most max_major, unless the next larger step would leave fewer than two ticks.
      if (ticks.major.size() > static_cast<std::size_t>(max_major)) {
        EXPECT_EQ(ticks.major.size(), static_cast<std::size_t>(max_major) + 1);
        const double next = next_step(ticks.step);
        EXPECT_LT(std::floor(hi / next) - std::ceil(lo / next) + 1, 2) << "next step " << next;
      }
      EXPECT_EQ(ticks.labels.size(), ticks.major.size());
      const double tol = 1e-9 * (hi - lo);  // tick values are exact decimals, rounded once
      EXPECT_GE(ticks.major.front(), lo - tol);
      EXPECT_LE(ticks.major.back(), hi + tol);
      // Covering: no gap of a whole step at either end.
      EXPECT_LT(ticks.major.front() - lo, ticks.step);
      EXPECT_LT(hi - ticks.major.back(), ticks.step);
      for (std::size_t k = 1; k < ticks.major.size(); ++k)
        EXPECT_NEAR(ticks.major[k] - ticks.major[k - 1], ticks.step, 1e-9 * ticks.step);
      for (const double v : ticks.minor) {
        EXPECT_GE(v, lo - tol);
        EXPECT_LE(v, hi + tol);
      }
    }
  }
}

TEST(PlotTicks, LinearTickValuesAndLabels) {
  AxisTicks ticks = ringfrag::axis_ticks(0, 1, false, 8);
  EXPECT_DOUBLE_EQ(ticks.step, 0.2);
  EXPECT_EQ(plain_labels(ticks),
            (std::vector<std::string>{"0.0", "0.2", "0.4", "0.6", "0.8", "1.0"}));
  EXPECT_EQ(ticks.major[3], 0.6);  // the decimal value itself, not 3 × 0.2 = 0.6000000000000001
  EXPECT_EQ(ticks.minor.size(), 15u);  // a step of 2 splits in four: 21 quarter-steps - 6 majors

  ticks = ringfrag::axis_ticks(-3.7, 12.2, false, 8);
  EXPECT_DOUBLE_EQ(ticks.step, 2);
  EXPECT_EQ(plain_labels(ticks),
            (std::vector<std::string>{"-2", "0", "2", "4", "6", "8", "10", "12"}));
  EXPECT_EQ(ticks.labels[0].text,
            "\xE2\x88\x92"
            "2");  // a real minus sign, U+2212

  ticks = ringfrag::axis_ticks(1e5, 3.2e6, false, 8);
  EXPECT_DOUBLE_EQ(ticks.step, 5e5);
  EXPECT_EQ(plain_labels(ticks), (std::vector<std::string>{"5x10^5", "1x10^6", "1.5x10^6", "2x10^6",
                                                           "2.5x10^6", "3x10^6"}));

  ticks = ringfrag::axis_ticks(0.00013, 0.00057, false, 8);
  EXPECT_DOUBLE_EQ(ticks.step, 1e-4);
  EXPECT_EQ(plain_labels(ticks),
            (std::vector<std::string>{"2x10^-4", "3x10^-4", "4x10^-4", "5x10^-4"}));

  ticks = ringfrag::axis_ticks(-0.05, 1.05, false, 10);
  EXPECT_DOUBLE_EQ(ticks.step, 0.2);               // 0.1 would need 11 ticks
  EXPECT_EQ(ticks.labels.front().plain(), "0.0");  // not "-0.0"
}

TEST(PlotTicks, LogTicksAreDecadesWithMinorTicksTwoToNine) {
  AxisTicks ticks = ringfrag::axis_ticks(1e-3, 1e3, true, 8);
  EXPECT_TRUE(ticks.decades);
  EXPECT_EQ(ticks.step, 1);
  ASSERT_EQ(ticks.major.size(), 7u);
  for (int k = -3; k <= 3; ++k)
    EXPECT_DOUBLE_EQ(ticks.major[static_cast<std::size_t>(k + 3)], std::pow(10.0, k));
  EXPECT_EQ(plain_labels(ticks),
            (std::vector<std::string>{"10^-3", "10^-2", "10^-1", "10^0", "10^1", "10^2", "10^3"}));
  EXPECT_EQ(ticks.labels[0].text, "10");
  EXPECT_EQ(ticks.labels[0].superscript,
            "\xE2\x88\x92"
            "3");
  // 2…9 in each of the six decades.
  ASSERT_EQ(ticks.minor.size(), 48u);
  EXPECT_DOUBLE_EQ(ticks.minor.front(), 2e-3);
  EXPECT_DOUBLE_EQ(ticks.minor.back(), 900);

  // Seventeen decades: every third decade labelled, the others as minor ticks.
  ticks = ringfrag::axis_ticks(1e-8, 1e8, true, 8);
  EXPECT_TRUE(ticks.decades);
  EXPECT_EQ(ticks.step, 3);
  EXPECT_EQ(plain_labels(ticks),
            (std::vector<std::string>{"10^-6", "10^-3", "10^0", "10^3", "10^6"}));
  EXPECT_EQ(ticks.minor.size(), 12u);

  // A range not starting on a decade: decades inside only.
  ticks = ringfrag::axis_ticks(3e-5, 7e-1, true, 10);
  EXPECT_EQ(plain_labels(ticks), (std::vector<std::string>{"10^-4", "10^-3", "10^-2", "10^-1"}));
  for (const double v : ticks.minor) {
    EXPECT_GE(v, 3e-5 * (1 - 1e-12));
    EXPECT_LE(v, 7e-1 * (1 + 1e-12));
  }
}

TEST(PlotTicks, NarrowLogRangesLabelOneTwoFiveThenLinear) {
  AxisTicks ticks = ringfrag::axis_ticks(2, 30, true, 8);
  EXPECT_FALSE(ticks.decades);
  EXPECT_EQ(plain_labels(ticks), (std::vector<std::string>{"2", "5", "10", "20"}));
  for (const double v : {3.0, 4.0, 6.0, 7.0, 8.0, 9.0, 30.0})
    EXPECT_NE(std::find(ticks.minor.begin(), ticks.minor.end(), v), ticks.minor.end()) << v;

  ticks = ringfrag::axis_ticks(3e-7, 2e-6, true, 8);
  EXPECT_EQ(plain_labels(ticks), (std::vector<std::string>{"5x10^-7", "10^-6", "2x10^-6"}));

  ticks = ringfrag::axis_ticks(1.1, 1.9, true, 8);  // less than a factor 2: linear steps
  EXPECT_FALSE(ticks.decades);
  EXPECT_DOUBLE_EQ(ticks.step, 0.2);
  EXPECT_EQ(plain_labels(ticks), (std::vector<std::string>{"1.2", "1.4", "1.6", "1.8"}));
}

TEST(PlotTicks, BadRangesThrow) {
  EXPECT_THROW(ringfrag::axis_ticks(1, 1, false), std::invalid_argument);
  EXPECT_THROW(ringfrag::axis_ticks(2, 1, false), std::invalid_argument);
  EXPECT_THROW(ringfrag::axis_ticks(nan, 1, false), std::invalid_argument);
  EXPECT_THROW(ringfrag::axis_ticks(0, 1, true), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Pixels.

TEST(Plot, MarkersShowTheSeriesColourWhereTheMappingPutsThem) {
  const fs::path dir = scratch_dir("colour");
  Chart chart;
  chart.title = "markers";
  chart.x = {"x", false, 0.0, 4.0};
  chart.y = {"y", true, 1.0, 1000.0};
  Series a = series({1, 2, 3}, {10, 200, 30}, "palette colour 1");
  a.line = false;
  a.color = 1;
  Series b = series({0.5, 3.5}, {500, 2}, "explicit colour");
  b.line = false;
  b.rgb = Rgb{0.2, 0.6, 0.1};
  b.marker = ringfrag::MarkerShape::square;
  chart.series = {a, b};
  const fs::path path = dir / "colour.png";
  ringfrag::draw_chart_png(path.string(), chart);
  const Image image(path);
  ASSERT_TRUE(image.ok());
  const ChartLayout layout = ringfrag::layout_chart(chart);
  const Rgb vermillion = ringfrag::plot_palette(1);
  // Tolerance 2 of 255: 8-bit quantisation of the colour; the pixel under a marker's centre is
  // fully inside the marker, so antialiasing does not enter.
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    const auto p = layout.to_pixel(a.x[i], a.y[i]);
    EXPECT_LE(distance(image.at(p.x, p.y), vermillion), 2) << "point " << i;
  }
  for (std::size_t i = 0; i < b.x.size(); ++i) {
    const auto p = layout.to_pixel(b.x[i], b.y[i]);
    EXPECT_LE(distance(image.at(p.x, p.y), *b.rgb), 2) << "point " << i;
  }
  // Away from the markers (30 px below the first), the background.
  const auto p = layout.to_pixel(a.x[0], a.y[0]);
  EXPECT_GT(distance(image.at(p.x + 0.5, p.y + 30), vermillion), 100);
  fs::remove_all(dir);
}

TEST(Plot, NaNBreaksTheLine) {
  const fs::path dir = scratch_dir("gap");
  Chart chart;
  chart.x = {"x", false, 0.0, 4.0};
  chart.y = {"y", false, 0.0, 4.0};
  Series whole = series({1, 2, 3}, {1, 1, 1});
  Series broken = series({1, 2, 3}, {3, nan, 3});
  whole.markers = broken.markers = false;
  whole.color = broken.color = 0;
  chart.series = {whole, broken};
  chart.legend_position = "none";
  const fs::path path = dir / "gap.png";
  ringfrag::draw_chart_png(path.string(), chart);
  const Image image(path);
  ASSERT_TRUE(image.ok());
  const ChartLayout layout = ringfrag::layout_chart(chart);
  const Rgb blue = ringfrag::plot_palette(0);
  // Between x = 1 and 3: the whole line is there, the broken one is not. Tolerance 12: the
  // 1.8 px line fully covers at least one of three pixels across it, within quantisation.
  for (const double x : {1.5, 2.0, 2.5}) {
    const auto on = layout.to_pixel(x, 1), off = layout.to_pixel(x, 3);
    EXPECT_LE(nearest_distance(image, on.x, on.y, blue), 12) << "x " << x;
    EXPECT_GT(nearest_distance(image, off.x, off.y, blue), 100) << "x " << x;
  }
  fs::remove_all(dir);
}

TEST(Plot, ErrorBarsOnLogAxisAreClippedAtTheAxisMinimum) {
  const fs::path dir = scratch_dir("errors");
  Chart chart;
  chart.width_px = 2000;  // at this size the bars are 2.6 px wide: whole pixels to look at
  chart.height_px = 1400;
  chart.x = {"x", false, 0.0, 3.0};
  chart.y.log = true;
  // x off the (major and minor) tick marks, which are drawn over the data near the frame.
  Series s = series({1.15, 2.15}, {1, 10});
  s.y_error = {2, 1};  // the first bar reaches below zero, the second from 9 to 11
  s.line = false;
  s.markers = false;
  s.color = 2;
  chart.series = {s};
  const ChartLayout layout = ringfrag::layout_chart(chart);
  // The range: 1 … 11 (the lower end 1 − 2 < 0 cannot be shown and does not count).
  const double decades = std::log10(11.0);
  EXPECT_NEAR(std::log10(layout.y_min), -0.05 * decades, 1e-12);
  EXPECT_NEAR(std::log10(layout.y_max), decades * 1.05, 1e-12);
  const fs::path path = dir / "errors.png";
  ringfrag::draw_chart_png(path.string(), chart);
  const Image image(path);
  ASSERT_TRUE(image.ok());
  const Rgb green = ringfrag::plot_palette(2);
  const double x1 = layout.x_to_pixel(1.15), x2 = layout.x_to_pixel(2.15);
  // Bar 1 runs down to the frame (whose line is 2.2 px wide at this size).
  EXPECT_LE(nearest_distance(image, x1, layout.bottom - 4, green), 2);
  EXPECT_LE(nearest_distance(image, x1, layout.y_to_pixel(2.5), green), 2);
  // Bar 2 covers 9 … 11, nothing at 8 or 12.
  EXPECT_LE(nearest_distance(image, x2, layout.y_to_pixel(10), green), 2);
  EXPECT_GT(nearest_distance(image, x2, layout.y_to_pixel(8), green), 100);
  EXPECT_GT(nearest_distance(image, x2, layout.y_to_pixel(12.5), green), 100);
  fs::remove_all(dir);
}

TEST(Plot, NonPositiveAndNonFiniteValuesAreSkipped) {
  const fs::path dir = scratch_dir("skip");
  Chart chart;
  chart.x.log = true;
  chart.y.log = true;
  Series s = series({-1, 0, 1, 10, nan, inf, 100, 1e3}, {1, 2, -3, 4, 5, 6, 0, 1e-2});
  s.y_error = {0.1, nan, 1, -2, inf, 0.5, 1, 0.02};
  chart.series = {s, series({nan}, {nan}, "only NaN")};
  ChartLayout layout;
  ASSERT_NO_THROW(layout = ringfrag::layout_chart(chart));
  // Shown points: (10, 4 ± 2) and (1e3, 1e-2 ± 0.02, lower end < 0).
  EXPECT_TRUE(layout.has_data);
  EXPECT_NEAR(std::log10(layout.x_min), 1 - 0.1, 1e-12);
  EXPECT_NEAR(std::log10(layout.x_max), 3 + 0.1, 1e-12);
  const double lo = std::log10(1e-2), hi = std::log10(6.0);
  EXPECT_NEAR(std::log10(layout.y_min), lo - 0.05 * (hi - lo), 1e-12);
  EXPECT_NEAR(std::log10(layout.y_max), hi + 0.05 * (hi - lo), 1e-12);
  EXPECT_NO_THROW(ringfrag::draw_chart_png((dir / "skip.png").string(), chart));
  EXPECT_TRUE(Image(dir / "skip.png").ok());
  fs::remove_all(dir);
}

TEST(Plot, ChartWithoutDataShowsEmptyAxes) {
  const fs::path dir = scratch_dir("empty");
  for (const bool log : {false, true}) {
    Chart chart;
    chart.title = "nothing to show";
    chart.x.log = log;
    chart.y.log = log;
    chart.series = {Series{}, series({nan, 1}, {2, log ? -1.0 : nan}, "no points")};
    const ChartLayout layout = ringfrag::layout_chart(chart);
    EXPECT_FALSE(layout.has_data);
    EXPECT_EQ(layout.x_min, log ? 1.0 : 0.0);
    EXPECT_EQ(layout.x_max, log ? 10.0 : 1.0);
    const fs::path path = dir / (log ? "log.png" : "linear.png");
    EXPECT_NO_THROW(ringfrag::draw_chart_png(path.string(), chart));
    EXPECT_TRUE(Image(path).ok());
  }
  Chart bare;  // no series at all
  EXPECT_NO_THROW(ringfrag::draw_chart_png((dir / "bare.png").string(), bare));
  fs::remove_all(dir);
}

TEST(Plot, InvalidUtf8TextStillDraws) {
  const fs::path dir = scratch_dir("utf8");
  Chart chart;
  chart.title = "bad \xFF\xFE bytes";
  chart.x.label = "\xC3";  // a truncated sequence
  chart.series.push_back(series({1, 2}, {1, 2}, "\xE2\x88"));
  chart.series[0].color = 0;
  const fs::path path = dir / "utf8.png";
  ASSERT_NO_THROW(ringfrag::draw_chart_png(path.string(), chart));
  // Drawing went through (an invalid string would have blanked everything after it).
  const Image image(path);
  const ChartLayout layout = ringfrag::layout_chart(chart);
  const auto p = layout.to_pixel(2, 2);
  EXPECT_LE(distance(image.at(p.x, p.y), ringfrag::plot_palette(0)), 2);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Legend.

TEST(Plot, BestLegendAvoidsTheData) {
  Chart chart;
  chart.x = {"x", false, 0.0, 1.0};
  chart.y = {"y", false, 0.0, 1.0};
  std::vector<double> x, y;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      x.push_back(0.6 + 0.04 * i);  // a cloud in the upper right
      y.push_back(0.6 + 0.04 * j);
    }
  Series cloud = series(x, y, "cloud");
  cloud.line = false;
  chart.series = {cloud};
  const ChartLayout layout = ringfrag::layout_chart(chart);
  ASSERT_FALSE(layout.legend_placement.empty());
  EXPECT_NE(layout.legend_placement, "upper right");
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto p = layout.to_pixel(x[i], y[i]);
    const auto& box = layout.legend_box;
    EXPECT_FALSE(p.x >= box.x && p.x <= box.x + box.width && p.y >= box.y &&
                 p.y <= box.y + box.height)
        << "point " << i << " under the legend";
  }
  EXPECT_GE(layout.legend_box.x, layout.left);
  EXPECT_LE(layout.legend_box.x + layout.legend_box.width, layout.right);

  chart.legend_position = "outside right";
  const ChartLayout outside = ringfrag::layout_chart(chart);
  EXPECT_EQ(outside.legend_placement, "outside right");
  EXPECT_GT(outside.legend_box.x, outside.right);
  EXPECT_LE(outside.legend_box.x + outside.legend_box.width, chart.width_px);
  EXPECT_LT(outside.right, layout.right);

  chart.legend_position = "none";
  EXPECT_TRUE(ringfrag::layout_chart(chart).legend_placement.empty());
  chart.legend_position = "lower left";
  EXPECT_EQ(ringfrag::layout_chart(chart).legend_placement, "lower left");
  chart.legend_position = "best";
  chart.series[0].label.clear();  // nothing to list
  EXPECT_TRUE(ringfrag::layout_chart(chart).legend_placement.empty());
}

TEST(Plot, PaletteAndMarkersAreDistinct) {
  const Rgb blue = ringfrag::plot_palette(0);
  EXPECT_NEAR(blue.r, 0.0, 1e-12);
  EXPECT_NEAR(blue.g, 114 / 255.0, 1e-12);
  EXPECT_NEAR(blue.b, 178 / 255.0, 1e-12);
  EXPECT_NEAR(ringfrag::plot_palette(8).b, blue.b, 1e-12);  // cycles
  EXPECT_NEAR(ringfrag::plot_palette(-8).b, blue.b, 1e-12);
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j) {
      EXPECT_NE(ringfrag::plot_marker(i), ringfrag::plot_marker(j));
      const Rgb a = ringfrag::plot_palette(i), b = ringfrag::plot_palette(j);
      EXPECT_GT(std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b), 0.2);
    }
  // Series k and k + 8 share a colour but not a shape.
  EXPECT_NE(ringfrag::plot_marker(0), ringfrag::plot_marker(8));
}

// ---------------------------------------------------------------------------------------------
// Errors.

TEST(Plot, InconsistentInputThrowsInvalidArgument) {
  const fs::path dir = scratch_dir("errors_input");
  const std::string path = (dir / "bad.png").string();
  auto expect_invalid = [&](const Chart& chart, const std::string& fragment) {
    try {
      ringfrag::draw_chart_png(path, chart);
      ADD_FAILURE() << "no exception for: " << fragment;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
    EXPECT_THROW(ringfrag::layout_chart(chart), std::invalid_argument);
    EXPECT_FALSE(fs::exists(path));
    EXPECT_FALSE(fs::exists(path + ".tmp"));
  };
  Chart chart;
  chart.series.push_back(series({1, 2, 3}, {1, 2}, "short"));
  expect_invalid(chart, "series 0 ('short') has 3 x values but 2 y values");

  chart.series[0] = series({1, 2}, {1, 2}, "errors");
  chart.series[0].y_error = {0.1};
  expect_invalid(chart, "1 y errors for 2 points");

  chart.series[0].y_error.clear();
  chart.legend_position = "top";
  expect_invalid(chart, "unknown legend position 'top'");

  chart.legend_position = "best";
  chart.x.min = 2;
  chart.x.max = 1;
  expect_invalid(chart, "x axis min 2 is not below its max 1");

  chart.x = Axis{};
  chart.y.log = true;
  chart.y.min = 0;
  expect_invalid(chart, "y axis is logarithmic but its min is 0");

  chart.y = Axis{};
  chart.width_px = 0;
  expect_invalid(chart, "picture size 0 x 700");

  EXPECT_THROW(ringfrag::draw_charts_png(path, {}, 2), std::invalid_argument);
  EXPECT_THROW(ringfrag::draw_charts_png(path, {Chart{}}, 0), std::invalid_argument);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Panels.

TEST(Plot, GridOfPanels) {
  const fs::path dir = scratch_dir("grid");
  std::vector<Chart> charts(3);
  for (std::size_t k = 0; k < charts.size(); ++k) {
    charts[k].width_px = 500;
    charts[k].height_px = 400;
    charts[k].title = "panel " + std::to_string(k);
    charts[k].series.push_back(series({0, 1, 2}, {0, 1, 4}, "data"));
    charts[k].series[0].color = static_cast<int>(k);
    charts[k].series[0].line = false;
  }
  const fs::path path = dir / "grid.png";
  ringfrag::draw_charts_png(path.string(), charts, 2);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  const Image image(path);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(image.width(), 1000);
  EXPECT_EQ(image.height(), 800);
  // A panel is the chart laid out alone, shifted to its cell.
  const ChartLayout layout = ringfrag::layout_chart(charts[1]);
  const auto p = layout.to_pixel(1, 1);
  EXPECT_LE(distance(image.at(p.x + 500, p.y), ringfrag::plot_palette(1)), 2);
  const auto q = ringfrag::layout_chart(charts[2]).to_pixel(2, 4);
  EXPECT_LE(distance(image.at(q.x, q.y + 400), ringfrag::plot_palette(2)), 2);
  // The empty fourth cell stays white.
  EXPECT_EQ(distance(image.at(750, 600), Rgb{1, 1, 1}), 0);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// One example of each campaign plot, from synthetic data. Written to $RINGFRAG_PLOT_EXAMPLES
// when set (to look at them), otherwise to a scratch directory that is removed.

std::vector<double> geometric(double from, double to, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(from * std::pow(to / from, i / (n - 1.0)));
  return v;
}

TEST(PlotExamples, CampaignPlotsRender) {
  const char* env = std::getenv("RINGFRAG_PLOT_EXAMPLES");
  const bool keep = env != nullptr && *env != '\0';
  const fs::path dir = keep ? fs::path(env) : scratch_dir("examples");
  fs::create_directories(dir);
  std::vector<fs::path> written;

  {  // Phase diagram: four characteristic strain rates against relative thickness.
    Chart chart;
    chart.title = "Fragmentation regimes";
    chart.x.label = "relative thickness h/R";
    chart.y = {"strain rate ε̇ [1/s]", true, {}, {}};
    const std::vector<double> h = {0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5};
    const char* names[] = {"first crack", "first fragment", "fragmentation", "complete shattering"};
    const double base[] = {3e2, 1.2e3, 6e3, 4e4};
    for (int k = 0; k < 4; ++k) {
      Series s;
      s.label = names[k];
      for (const double t : h) {
        s.x.push_back(t);
        s.y.push_back(base[k] * std::pow(t / 0.1, -0.6 - 0.15 * k));
        s.y_error.push_back(0.12 * s.y.back());
      }
      chart.series.push_back(s);
    }
    written.push_back(dir / "phase_diagram.png");
    ringfrag::draw_chart_png(written.back().string(), chart);
  }
  {  // Fraction and mean mass of each fragment type against strain rate: two panels.
    const std::vector<double> rate = geometric(1e2, 1e6, 13);
    const char* types[] = {"single cells", "small fragments", "large fragments", "hinge pieces"};
    Chart fraction, mass;
    fraction.title = "Fragment types";
    fraction.x = {"strain rate ε̇ [1/s]", true, {}, {}};
    fraction.y = {"number fraction", false, 0.0, 1.0};
    mass.title = "Mean fragment mass";
    mass.x = fraction.x;
    mass.y = {"mean mass / ring mass", true, {}, {}};
    for (int k = 0; k < 4; ++k) {
      Series f, m;
      f.label = m.label = types[k];
      for (const double r : rate) {
        const double u = std::log10(r) - 2;  // 0 … 4
        const double w[] = {std::exp(u - 4), std::exp(-(u - 2.5) * (u - 2.5)),
                            std::exp(-(u - 1) * (u - 1)), std::exp(-u)};
        f.x.push_back(r);
        f.y.push_back(w[k] / (w[0] + w[1] + w[2] + w[3]));
        m.x.push_back(r);
        m.y.push_back(std::pow(10.0, -1 - k - 0.5 * u));
      }
      fraction.series.push_back(f);
      mass.series.push_back(m);
    }
    fraction.width_px = mass.width_px = 800;
    fraction.height_px = mass.height_px = 600;
    written.push_back(dir / "fragment_types.png");
    ringfrag::draw_charts_png(written.back().string(), {fraction, mass}, 2);
  }
  {  // Fragment-mass distributions p(m), one curve per strain rate.
    Chart chart;
    chart.title = "Fragment-mass distributions";
    chart.x = {"fragment mass m / ring mass", true, {}, {}};
    chart.y = {"p(m)", true, {}, {}};
    chart.legend_position = "lower left";
    const double rates[] = {1e3, 3e3, 1e4, 3e4, 1e5};
    for (int k = 0; k < 5; ++k) {
      Series s;
      s.label = "ε̇ = " + std::to_string(static_cast<int>(rates[k])) + " 1/s";
      const double cutoff = 3e-2 / std::pow(rates[k] / 1e3, 0.7);
      for (const double m : geometric(1e-5, 0.5, 22)) {
        s.x.push_back(m);
        const double p = std::pow(m, -1.6) * std::exp(-m / cutoff);
        s.y.push_back(p < 1e-3 ? 0.0 : p);  // empty bins: p = 0, skipped on the log axis
      }
      chart.series.push_back(s);
    }
    written.push_back(dir / "mass_distribution.png");
    ringfrag::draw_chart_png(written.back().string(), chart);
  }
  {  // Exponent τ against strain rate, one curve per thickness, with error bars.
    Chart chart;
    chart.title = "Power-law exponent of the mass distribution";
    chart.x = {"strain rate ε̇ [1/s]", true, {}, {}};
    chart.y = {"τ", false, {}, {}};
    const double thickness[] = {0.1, 0.2, 0.4};
    for (int k = 0; k < 3; ++k) {
      Series s;
      s.label = "h/R = " + std::to_string(thickness[k]).substr(0, 3);
      for (const double r : geometric(3e2 * (1 + k), 3e5, 9)) {
        s.x.push_back(r);
        s.y.push_back(1.2 + 0.5 / (1 + std::pow(r / (2e3 * (1 + k)), -1.0)) + 0.05 * k);
        s.y_error.push_back(0.04 + 0.03 * std::sin(r));
      }
      chart.series.push_back(s);
    }
    written.push_back(dir / "tau_vs_rate.png");
    ringfrag::draw_chart_png(written.back().string(), chart);
  }
  {  // Data collapse: S against the rescaled rate, several sizes.
    Chart chart;
    chart.title = "Data collapse";
    chart.x = {"(ε̇ / ε̇c − 1) L^(1/ν)", false, {}, {}};
    chart.y = {"S L^(−γ/ν)", false, {}, {}};
    const int sizes[] = {32, 64, 128, 256};
    for (int k = 0; k < 4; ++k) {
      Series s;
      s.label = "L = " + std::to_string(sizes[k]);
      for (int i = 0; i < 15; ++i) {
        const double u = -3 + 6.0 * i / 14 + 0.07 * k;
        s.x.push_back(u);
        s.y.push_back(1 / (1 + std::exp(1.5 * u)) + 0.02 * std::sin(5.0 * i + k));
      }
      chart.series.push_back(s);
    }
    written.push_back(dir / "collapse.png");
    ringfrag::draw_chart_png(written.back().string(), chart);
  }
  for (const fs::path& path : written) {
    const Image image(path);
    EXPECT_TRUE(image.ok()) << path;
    EXPECT_GT(image.width(), 0) << path;
  }
  if (!keep) fs::remove_all(dir);
}

}  // namespace
