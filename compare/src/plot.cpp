// SPDX-License-Identifier: GPL-3.0-or-later
// The XY charts of plot.hpp drawn with cairo: layout (ranges, ticks, legend placement), series
// with markers and error bars, panels, and the atomic PNG output.
#include "ringfrag/compare/plot.hpp"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "ringfrag/common/output_dir.hpp"

namespace ringfrag {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const std::string kMinus = "\xE2\x88\x92";  // U+2212 MINUS SIGN
const std::string kTimes = "\xC3\x97";      // U+00D7 MULTIPLICATION SIGN

// ---------------------------------------------------------------------------------------------
// cairo objects owned by unique_ptr, so that an exception never leaks a surface.

struct SurfaceDeleter {
  void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};
struct ContextDeleter {
  void operator()(cairo_t* cr) const { cairo_destroy(cr); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using ContextPtr = std::unique_ptr<cairo_t, ContextDeleter>;

// ---------------------------------------------------------------------------------------------
// Text. The toy text API finds fonts through fontconfig; on a machine without any font cairo
// may fall back to its built-in stroke font or put the context into an error state, which would
// silently blank the whole picture. So the fonts are probed once: without usable text the
// charts are drawn without text (sizes estimated), and typographic signs the font lacks are
// replaced by ASCII.

struct FontSupport {
  bool text = false;   ///< text can be drawn at all
  bool minus = false;  ///< U+2212 has a glyph
  bool times = false;  ///< U+00D7 has a glyph
};

bool has_glyph(cairo_t* cr, const std::string& utf8) {
  cairo_glyph_t* glyphs = nullptr;
  int n = 0;
  const cairo_status_t status = cairo_scaled_font_text_to_glyphs(
      cairo_get_scaled_font(cr), 0, 0, utf8.c_str(), static_cast<int>(utf8.size()), &glyphs, &n,
      nullptr, nullptr, nullptr);
  const bool ok = status == CAIRO_STATUS_SUCCESS && n == 1 && glyphs[0].index != 0;
  cairo_glyph_free(glyphs);
  return ok;
}

FontSupport probe_fonts() {
  FontSupport support;
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 8, 8));
  ContextPtr cr(cairo_create(surface.get()));
  cairo_select_font_face(cr.get(), "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr.get(), 12);
  cairo_text_extents_t extents;
  cairo_text_extents(cr.get(), "10", &extents);
  if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS || !(extents.x_advance > 0)) return support;
  support.minus = has_glyph(cr.get(), kMinus);
  support.times = has_glyph(cr.get(), kTimes);
  cairo_move_to(cr.get(), 1, 7);
  cairo_show_text(cr.get(), "10");
  support.text = cairo_status(cr.get()) == CAIRO_STATUS_SUCCESS;
  return support;
}

const FontSupport& fonts() {
  static const FontSupport support = probe_fonts();
  return support;
}

/// Valid UTF-8 for cairo (an invalid string puts the context into an error state): each
/// malformed byte becomes '?'; signs the font lacks become ASCII.
std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    const auto byte = static_cast<unsigned char>(text[i]);
    std::size_t length = 0;
    std::uint32_t code = 0;
    if (byte < 0x80) {
      length = 1;
      code = byte;
    } else if ((byte & 0xE0) == 0xC0) {
      length = 2;
      code = byte & 0x1Fu;
    } else if ((byte & 0xF0) == 0xE0) {
      length = 3;
      code = byte & 0x0Fu;
    } else if ((byte & 0xF8) == 0xF0) {
      length = 4;
      code = byte & 0x07u;
    }
    bool valid = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; valid && k < length; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      valid = (next & 0xC0) == 0x80;
      code = (code << 6) | (next & 0x3Fu);
    }
    static constexpr std::uint32_t smallest[5] = {0, 0, 0x80, 0x800, 0x10000};
    valid = valid && code >= smallest[length] && code <= 0x10FFFF &&
            !(code >= 0xD800 && code <= 0xDFFF) && code != 0;
    if (!valid) {
      out += '?';
      ++i;
      continue;
    }
    const std::string character = text.substr(i, length);
    if (character == kMinus && !fonts().minus)
      out += '-';
    else if (character == kTimes && !fonts().times)
      out += 'x';
    else
      out += character;
    i += length;
  }
  return out;
}

std::size_t code_points(const std::string& text) {
  std::size_t n = 0;
  for (const char c : text) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return n;
}

struct Font {
  double size = 12;
  bool bold = false;
  bool italic = false;
};

void set_font(cairo_t* cr, const Font& font) {
  cairo_select_font_face(cr, "sans-serif",
                         font.italic ? CAIRO_FONT_SLANT_ITALIC : CAIRO_FONT_SLANT_NORMAL,
                         font.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, font.size);
}

/// Advance width [px] of `text` in `font`.
double text_width(cairo_t* cr, const Font& font, const std::string& text) {
  if (text.empty()) return 0;
  if (!fonts().text) return 0.58 * font.size * static_cast<double>(code_points(text));
  set_font(cr, font);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, printable(text).c_str(), &extents);
  return extents.x_advance;
}

/// Height [px] of a digit above the baseline: what centres a label on a tick.
double digit_height(cairo_t* cr, const Font& font) {
  if (!fonts().text) return 0.73 * font.size;
  set_font(cr, font);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, "0", &extents);
  return -extents.y_bearing;
}

/// Draws `text` with its baseline starting at (x, y).
void show_text(cairo_t* cr, const Font& font, double x, double y, const std::string& text) {
  if (text.empty() || !fonts().text) return;
  set_font(cr, font);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, printable(text).c_str());
  cairo_new_path(cr);
}

// Superscripts: 70 % of the size, raised by 42 % of the size (a little more than the usual
// 1/3 so that the exponent clears the top of the digits).
constexpr double kSuperscriptSize = 0.7;
constexpr double kSuperscriptRaise = 0.42;

double label_width(cairo_t* cr, const Font& font, const TickLabel& label) {
  Font small = font;
  small.size *= kSuperscriptSize;
  return text_width(cr, font, label.text) + text_width(cr, small, label.superscript);
}

void show_label(cairo_t* cr, const Font& font, double x, double y, const TickLabel& label) {
  show_text(cr, font, x, y, label.text);
  if (label.superscript.empty()) return;
  Font small = font;
  small.size *= kSuperscriptSize;
  show_text(cr, small, x + text_width(cr, font, label.text), y - kSuperscriptRaise * font.size,
            label.superscript);
}

// ---------------------------------------------------------------------------------------------
// Sizes. Everything scales with the picture (s = 1 for 1000 × 700 px) so that a larger picture
// is the same chart at a higher resolution, within limits that keep small panels legible.

struct Style {
  double s = 1;
  Font title, label, tick, legend, note;
  double pad = 0;        ///< blank border of the picture
  double tick_gap = 0;   ///< frame to tick label
  double label_gap = 0;  ///< tick labels to axis label, title to plot
  double major_tick = 0, minor_tick = 0;
  double line_width = 0, marker_radius = 0, frame_width = 0, grid_width = 0, error_width = 0;
};

Style style_for(double width, double height) {
  Style st;
  st.s = std::clamp(std::sqrt(width * height / (1000.0 * 700.0)), 0.75, 2.5);
  const double s = st.s;
  st.title = {19 * s, true, false};
  st.label = {17 * s, false, false};
  st.tick = {14.5 * s, false, false};
  st.legend = {14 * s, false, false};
  st.note = {18 * s, false, true};
  st.pad = 12 * s;
  st.tick_gap = 7 * s;
  st.label_gap = 9 * s;
  st.major_tick = 7 * s;
  st.minor_tick = 4 * s;
  st.line_width = 1.8 * s;
  st.marker_radius = 4.6 * s;
  st.frame_width = 1.1 * s;
  st.grid_width = 1.0 * s;
  st.error_width = 1.3 * s;
  return st;
}

// ---------------------------------------------------------------------------------------------
// Tick generation.

/// 10^k, correctly rounded (std::pow need not be for negative k).
double exp10i(long k) {
  return std::strtod(fmt::format("1e{}", k).c_str(), nullptr);
}

/// m × 10^e computed as one correctly rounded operation on exact integers, so that ticks land
/// on the decimal values they stand for (0.3, not 0.30000000000000004).
double scaled(long long m, long e) {
  return e >= 0 ? static_cast<double>(m) * exp10i(e) : static_cast<double>(m) / exp10i(-e);
}

std::string with_minus(std::string text) {
  if (!text.empty() && text[0] == '-') text = kMinus + text.substr(1);
  return text;
}

std::string trim_zeros(std::string text) {
  if (text.find('.') == std::string::npos) return text;
  while (!text.empty() && text.back() == '0') text.pop_back();
  if (!text.empty() && text.back() == '.') text.pop_back();
  return text;
}

/// A decimal label with `decimals` digits after the point; "-0.0" becomes "0.0".
std::string fixed(double value, int decimals) {
  std::string text = fmt::format("{:.{}f}", value, std::max(0, decimals));
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return with_minus(text);
}

/// m × 10^k as "m×10" with superscript k; "10" alone when m is "1" and `bare_power`.
TickLabel power_label(const std::string& mantissa, long exponent, bool bare_power) {
  TickLabel label;
  label.text = (mantissa == "1" && bare_power) ? "10" : with_minus(mantissa) + kTimes + "10";
  label.superscript = with_minus(std::to_string(exponent));
  return label;
}

long floor_div(long a, long b) {
  return a / b - ((a % b != 0) && ((a < 0) != (b < 0)));
}
long ceil_div(long a, long b) {
  return -floor_div(-a, b);
}

AxisTicks linear_ticks(double lo, double hi, int max_major) {
  AxisTicks ticks;
  const double span = hi - lo;
  const double tol = 1e-9 * span;
  // A range too narrow for its magnitude to be split in decimal steps: label the two ends.
  if (!(span > 0) || (std::abs(lo) + std::abs(hi)) > 1e12 * span) {
    ticks.major = {lo, hi};
    ticks.labels = {{fmt::format("{:.6g}", lo), ""}, {fmt::format("{:.6g}", hi), ""}};
    for (TickLabel& label : ticks.labels) label.text = with_minus(label.text);
    ticks.step = span;
    return ticks;
  }
  // The smallest step m × 10^exponent (m = 1, 2, 5) that gives at most max_major ticks,
  // searching upwards from a step certainly too small; if that step leaves fewer than two
  // ticks in the range, the step before it (one tick too many is better than a lone tick).
  struct Candidate {
    long long mantissa = 1;
    long exponent = 0;
    long long first = 0, last = 0;
  };
  Candidate chosen, previous;
  bool found = false;
  long trial = static_cast<long>(std::floor(std::log10(span / max_major))) - 1;
  for (int attempt = 0; attempt < 60 && !found; ++attempt, ++trial) {
    for (const long long m : {1LL, 2LL, 5LL}) {
      const double candidate = scaled(m, trial);
      const Candidate c{m, trial, static_cast<long long>(std::ceil((lo - tol) / candidate)),
                        static_cast<long long>(std::floor((hi + tol) / candidate))};
      if (c.last - c.first + 1 <= max_major) {
        chosen = (c.last - c.first + 1 < 2 && attempt > 0) ? previous : c;
        found = true;
        break;
      }
      previous = c;
    }
  }
  const long long mantissa = chosen.mantissa, first = chosen.first, last = chosen.last;
  const long exponent = chosen.exponent;
  const double step = scaled(mantissa, exponent);
  ticks.step = step;
  for (long long i = first; i <= last; ++i) ticks.major.push_back(scaled(i * mantissa, exponent));

  // Minor ticks split a step of 1 or 5 in five, a step of 2 in four.
  const long long parts = mantissa == 2 ? 4 : 5;
  const double minor_step = step / static_cast<double>(parts);
  const long long minor_first = static_cast<long long>(std::ceil((lo - tol) / minor_step));
  const long long minor_last = static_cast<long long>(std::floor((hi + tol) / minor_step));
  for (long long j = minor_first; j <= minor_last && ticks.minor.size() < 1000; ++j) {
    if (j % parts == 0) continue;
    // j × step / parts = j × mantissa × 10^exponent / parts, exact in the integers when
    // mantissa × 10 / parts is an integer (2 for 1 and 5 with parts 5, 5 for 2 with parts 4).
    ticks.minor.push_back(scaled(j * mantissa * 10 / parts, exponent - 1));
  }

  // Labels: decimals from the step; × 10^k notation for very large or very small numbers.
  double largest = 0;
  for (const double v : ticks.major) largest = std::max(largest, std::abs(v));
  const bool scientific = largest >= 1e5 || largest < 1e-3;
  for (const double v : ticks.major) {
    if (!scientific) {
      ticks.labels.push_back({fixed(v, static_cast<int>(-exponent)), ""});
    } else if (std::abs(v) < 1e-6 * step) {
      ticks.labels.push_back({"0", ""});
    } else {
      long e = static_cast<long>(std::floor(std::log10(std::abs(v)) + 1e-12));
      std::string m = fmt::format("{:.{}f}", v / exp10i(e), std::max(0L, e - exponent));
      if (std::abs(std::stod(m)) >= 10) {  // rounding carried into the next decade
        ++e;
        m = fmt::format("{:.{}f}", v / exp10i(e), std::max(0L, e - exponent));
      }
      ticks.labels.push_back(power_label(trim_zeros(m), e, false));
    }
  }
  return ticks;
}

AxisTicks log_ticks(double lo, double hi, int max_major) {
  const double a = std::log10(lo), b = std::log10(hi);
  const double tol = 1e-9 * std::max(1.0, b - a);
  const auto d0 = static_cast<long>(std::ceil(a - tol));
  const auto d1 = static_cast<long>(std::floor(b + tol));
  const long n_decades = d1 - d0 + 1;  // powers of ten inside the range
  const double lo_tol = lo * (1 - 1e-9), hi_tol = hi * (1 + 1e-9);
  AxisTicks ticks;

  if (n_decades >= 3 || (n_decades == 2 && b - a >= 2)) {
    // Labels at every n-th decade, the smallest n that keeps them within max_major.
    static constexpr std::array<long, 16> steps = {1,  2,   3,   4,   5,   10,   20,   25,
                                                   50, 100, 200, 250, 500, 1000, 2000, 5000};
    long step = steps[0];
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const long count = floor_div(d1, steps[k]) - ceil_div(d0, steps[k]) + 1;
      if (count <= max_major) {
        // Fewer than two labels would say nothing about the scale: keep the denser step then.
        step = (count < 2 && k > 0) ? steps[k - 1] : steps[k];
        break;
      }
      step = steps[k];
    }
    ticks.decades = true;
    ticks.step = static_cast<double>(step);
    for (long k = d0; k <= d1; ++k) {
      if (floor_div(k, step) * step == k) {
        ticks.major.push_back(exp10i(k));
        ticks.labels.push_back(power_label("1", k, true));
      } else {
        ticks.minor.push_back(exp10i(k));
      }
    }
    if (step == 1) {
      ticks.minor.clear();
      for (long k = d0 - 1; k <= d1; ++k)
        for (long long m = 2; m <= 9; ++m) {
          const double v = scaled(m, k);
          if (v >= lo_tol && v <= hi_tol) ticks.minor.push_back(v);
        }
    }
    return ticks;
  }

  // Less than two decades: label some of the mantissas of each decade.
  const auto k0 = static_cast<long>(std::floor(a)) - 1, k1 = static_cast<long>(std::ceil(b));
  auto values = [&](const std::vector<long long>& mantissas) {
    std::vector<std::pair<long long, long>> found;  // (mantissa, exponent)
    for (long k = k0; k <= k1; ++k)
      for (const long long m : mantissas) {
        const double v = scaled(m, k);
        if (v >= lo_tol && v <= hi_tol) found.emplace_back(m, k);
      }
    return found;
  };
  const std::vector<std::vector<long long>> sets = {{1, 2, 5}, {1, 3}, {1, 2, 3, 4, 5, 6, 7, 8, 9}};
  std::vector<std::pair<long long, long>> chosen;
  for (const int wanted : {3, 2}) {
    for (const auto& set : sets) {
      const auto found = values(set);
      const auto count = static_cast<long>(found.size());
      if (count >= wanted && count <= max_major) {
        chosen = found;
        break;
      }
    }
    if (!chosen.empty()) break;
  }
  if (chosen.empty()) {
    // Narrower than about a factor 3: plain linear steps, placed on the log scale.
    ticks = linear_ticks(lo, hi, max_major);
    ticks.minor.erase(
        std::remove_if(ticks.minor.begin(), ticks.minor.end(), [](double v) { return !(v > 0); }),
        ticks.minor.end());
    return ticks;
  }
  bool plain = true;
  for (const auto& [m, k] : chosen) {
    const double v = scaled(m, k);
    plain = plain && v >= 1e-3 * (1 - 1e-9) && v <= 1e4 * (1 + 1e-9);
  }
  for (const auto& [m, k] : chosen) {
    ticks.major.push_back(scaled(m, k));
    ticks.labels.push_back(plain ? TickLabel{fixed(scaled(m, k), static_cast<int>(-k)), ""}
                                 : power_label(std::to_string(m), k, true));
  }
  for (const auto& [m, k] : values({1, 2, 3, 4, 5, 6, 7, 8, 9})) {
    const double v = scaled(m, k);
    if (std::find(ticks.major.begin(), ticks.major.end(), v) == ticks.major.end())
      ticks.minor.push_back(v);
  }
  return ticks;
}

// ---------------------------------------------------------------------------------------------
// Validation and data ranges.

const std::array<const char*, 11> kLegendPositions = {
    "best",        "upper right",  "upper left",   "lower left",    "lower right", "center right",
    "center left", "upper center", "lower center", "outside right", "none"};

void validate_axis(const Axis& axis, const char* name, const std::string& who) {
  for (const auto& [limit, value] : {std::pair{"min", axis.min}, std::pair{"max", axis.max}}) {
    if (!value) continue;
    if (!std::isfinite(*value))
      throw std::invalid_argument(fmt::format("{}: {} axis {} is not finite", who, name, limit));
    if (axis.log && !(*value > 0))
      throw std::invalid_argument(fmt::format("{}: {} axis is logarithmic but its {} is {} (<= 0)",
                                              who, name, limit, *value));
  }
  if (axis.min && axis.max && !(*axis.min < *axis.max))
    throw std::invalid_argument(
        fmt::format("{}: {} axis min {} is not below its max {}", who, name, *axis.min, *axis.max));
}

void validate(const Chart& chart, const std::string& who) {
  if (chart.width_px < 100 || chart.height_px < 100 || chart.width_px > 16000 ||
      chart.height_px > 16000)
    throw std::invalid_argument(fmt::format("{}: picture size {} x {} px is outside [100, 16000]",
                                            who, chart.width_px, chart.height_px));
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& series = chart.series[i];
    if (series.x.size() != series.y.size())
      throw std::invalid_argument(
          fmt::format("{}: series {} ('{}') has {} x values but {} y values", who, i, series.label,
                      series.x.size(), series.y.size()));
    if (!series.y_error.empty() && series.y_error.size() != series.y.size())
      throw std::invalid_argument(
          fmt::format("{}: series {} ('{}') has {} y errors for {} points (give none or one each)",
                      who, i, series.label, series.y_error.size(), series.y.size()));
  }
  validate_axis(chart.x, "x", who);
  validate_axis(chart.y, "y", who);
  if (std::find(kLegendPositions.begin(), kLegendPositions.end(), chart.legend_position) ==
      kLegendPositions.end()) {
    std::string known;
    for (const char* p : kLegendPositions) known += std::string(known.empty() ? "" : ", ") + p;
    throw std::invalid_argument(fmt::format("{}: unknown legend position '{}' (known: {})", who,
                                            chart.legend_position, known));
  }
}

bool shown(double v, bool log) {
  return std::isfinite(v) && (!log || v > 0);
}
double axis_coordinate(double v, bool log) {
  return log ? std::log10(v) : v;
}

/// |error| of point i, NaN when there is none.
double error_of(const Series& series, std::size_t i) {
  if (series.y_error.empty()) return kNaN;
  const double e = std::abs(series.y_error[i]);
  return std::isfinite(e) ? e : kNaN;
}

struct Extent {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

/// The shown range [min, max] in data units: fixed limits, otherwise the data's extent padded
/// by 5 % of the span on each side (in decades on a log axis).
std::pair<double, double> resolve_range(const Axis& axis, Extent data) {
  const bool log = axis.log;
  double lo = 0, hi = 1;  // in axis coordinates (log10 for a log axis); no data: [0, 1] or [1, 10]
  if (!data.empty()) {
    lo = axis_coordinate(data.lo, log);
    hi = axis_coordinate(data.hi, log);
  }
  if (axis.min) lo = axis_coordinate(*axis.min, log);
  if (axis.max) hi = axis_coordinate(*axis.max, log);
  if (!data.empty()) {
    const double span = hi - lo;
    const double pad = span > 0 ? 0.05 * span : (log ? 0.5 : (lo != 0 ? 0.1 * std::abs(lo) : 1.0));
    if (!axis.min) lo -= pad;
    if (!axis.max) hi += pad;
  }
  if (!(hi > lo)) {  // one fixed limit beyond all the data
    const double width = log ? 1.0 : (axis.min ? std::abs(lo) : std::abs(hi)) * 0.1 + 1.0;
    if (axis.min)
      hi = lo + width;
    else
      lo = hi - width;
  }
  if (log) return {std::pow(10.0, lo), std::pow(10.0, hi)};
  return {lo, hi};
}

// ---------------------------------------------------------------------------------------------
// Geometry helpers.

/// Clips the segment p–q to the rectangle [x0, x1] × [y0, y1] (Liang–Barsky); false when
/// nothing of it is inside.
bool clip_segment(PixelPoint& p, PixelPoint& q, double x0, double y0, double x1, double y1) {
  const double dx = q.x - p.x, dy = q.y - p.y;
  double t0 = 0, t1 = 1;
  auto edge = [&](double direction, double distance) {
    if (direction == 0) return distance >= 0;
    const double t = distance / direction;
    if (direction < 0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
    return true;
  };
  if (!edge(-dx, p.x - x0) || !edge(dx, x1 - p.x) || !edge(-dy, p.y - y0) || !edge(dy, y1 - p.y))
    return false;
  const PixelPoint start{p.x + t0 * dx, p.y + t0 * dy};
  q = {p.x + t1 * dx, p.y + t1 * dy};
  p = start;
  return true;
}

bool finite(const PixelPoint& p) {
  return std::isfinite(p.x) && std::isfinite(p.y);
}

bool inside(const PixelRect& r, const PixelPoint& p, double margin) {
  return p.x >= r.x - margin && p.x <= r.x + r.width + margin && p.y >= r.y - margin &&
         p.y <= r.y + r.height + margin;
}

/// A series with neither lines, markers nor error bars would be invisible: it gets markers.
bool draws_markers(const Series& series) {
  return series.markers || (!series.line && series.y_error.empty());
}

Rgb series_color(const Series& series, std::size_t index) {
  if (series.rgb) return *series.rgb;
  return plot_palette(series.color >= 0 ? series.color : static_cast<int>(index));
}

MarkerShape series_marker(const Series& series, std::size_t index) {
  return series.marker != MarkerShape::automatic ? series.marker
                                                 : plot_marker(static_cast<int>(index));
}

/// Visits the visible pieces of an error bar: (bottom, top, whether the bottom end is real —
/// false when it was clipped at the axis minimum of a log axis).
template <class Visit>
void for_each_error_bar(const Series& series, const ChartLayout& layout, Visit&& visit) {
  if (series.y_error.empty()) return;
  for (std::size_t i = 0; i < series.y.size(); ++i) {
    const double x = series.x[i], y = series.y[i], e = error_of(series, i);
    if (!shown(x, layout.x_log) || !shown(y, layout.y_log) || !std::isfinite(e) || e == 0) continue;
    const double px = layout.x_to_pixel(x);
    const double top = layout.y_to_pixel(y + e);
    const bool bottom_real = shown(y - e, layout.y_log);
    const double bottom = bottom_real ? layout.y_to_pixel(y - e) : layout.bottom;
    if (!std::isfinite(px) || !std::isfinite(top) || !std::isfinite(bottom)) continue;
    visit(PixelPoint{px, bottom}, PixelPoint{px, top}, bottom_real);
  }
}

/// Visits the line segments of a series between consecutive shown points (a point the axes
/// cannot show breaks the line).
template <class Visit>
void for_each_segment(const Series& series, const ChartLayout& layout, Visit&& visit) {
  bool have_previous = false;
  PixelPoint previous;
  for (std::size_t i = 0; i < series.x.size(); ++i) {
    const bool ok = shown(series.x[i], layout.x_log) && shown(series.y[i], layout.y_log);
    const PixelPoint p = ok ? layout.to_pixel(series.x[i], series.y[i]) : PixelPoint{kNaN, kNaN};
    if (!finite(p)) {
      have_previous = false;
      continue;
    }
    if (have_previous) visit(previous, p);
    previous = p;
    have_previous = true;
  }
}

template <class Visit>
void for_each_point(const Series& series, const ChartLayout& layout, Visit&& visit) {
  for (std::size_t i = 0; i < series.x.size(); ++i) {
    if (!shown(series.x[i], layout.x_log) || !shown(series.y[i], layout.y_log)) continue;
    const PixelPoint p = layout.to_pixel(series.x[i], series.y[i]);
    if (finite(p)) visit(p);
  }
}

// ---------------------------------------------------------------------------------------------
// Layout.

struct LegendGeometry {
  std::vector<std::size_t> entries;  ///< series shown in the legend
  double width = 0, height = 0, row_height = 0, sample_width = 0, inner_pad = 0;
};

LegendGeometry measure_legend(cairo_t* cr, const Chart& chart, const Style& st) {
  LegendGeometry legend;
  if (chart.legend_position == "none") return legend;
  for (std::size_t i = 0; i < chart.series.size(); ++i)
    if (!chart.series[i].label.empty()) legend.entries.push_back(i);
  if (legend.entries.empty()) return legend;
  legend.inner_pad = 8 * st.s;
  legend.sample_width = 30 * st.s;
  legend.row_height = std::max(1.45 * st.legend.size, 2.6 * st.marker_radius);
  double text = 0;
  for (const std::size_t i : legend.entries)
    text = std::max(text, text_width(cr, st.legend, chart.series[i].label));
  legend.width = 2 * legend.inner_pad + legend.sample_width + 0.6 * st.legend.size + text;
  legend.height =
      2 * legend.inner_pad + legend.row_height * static_cast<double>(legend.entries.size());
  return legend;
}

/// How much of the data a legend box at `box` would hide: points, line segments and error bars
/// that touch it.
int legend_cost(const PixelRect& box, const Chart& chart, const ChartLayout& layout,
                const Style& st) {
  int cost = 0;
  const double x0 = box.x - st.marker_radius, y0 = box.y - st.marker_radius;
  const double x1 = box.x + box.width + st.marker_radius;
  const double y1 = box.y + box.height + st.marker_radius;
  for (const Series& series : chart.series) {
    if (draws_markers(series))
      for_each_point(series, layout,
                     [&](PixelPoint p) { cost += inside(box, p, st.marker_radius); });
    if (series.line)
      for_each_segment(series, layout, [&](PixelPoint p, PixelPoint q) {
        cost += clip_segment(p, q, x0, y0, x1, y1);
      });
    for_each_error_bar(series, layout, [&](PixelPoint p, PixelPoint q, bool) {
      cost += clip_segment(p, q, x0, y0, x1, y1);
    });
  }
  return cost;
}

PixelRect legend_box_at(const std::string& where, const ChartLayout& layout,
                        const LegendGeometry& legend, double inset) {
  const double w = legend.width, h = legend.height;
  double x = layout.right - inset - w, y = layout.top + inset;  // upper right
  if (where.find("left") != std::string::npos) x = layout.left + inset;
  if (where == "upper center" || where == "lower center")
    x = 0.5 * (layout.left + layout.right - w);
  if (where.rfind("lower", 0) == 0) y = layout.bottom - inset - h;
  if (where.rfind("center", 0) == 0) y = 0.5 * (layout.top + layout.bottom - h);
  return {x, y, w, h};
}

struct FullLayout {
  ChartLayout layout;
  Style style;
  LegendGeometry legend;
  Font title_font, x_label_font, y_label_font;
  double x_label_baseline = 0, y_label_baseline = 0, title_baseline = 0;
  double x_tick_baseline = 0;
  double ox = 0, oy = 0, width = 0, height = 0;
};

/// The axis ticks with the most labels (at most 10) whose labels do not collide, given where
/// the range starts and ends in pixels and how much room a label needs along the axis.
template <class Room>
AxisTicks fitting_ticks(double lo, double hi, bool log, double pixel_lo, double pixel_hi,
                        Room&& room) {
  const double length = std::abs(pixel_hi - pixel_lo);
  const double t_lo = axis_coordinate(lo, log), t_hi = axis_coordinate(hi, log);
  AxisTicks ticks;
  for (int max_major = 10; max_major >= 2; --max_major) {
    ticks = axis_ticks(lo, hi, log, max_major);
    bool fits = true;
    for (std::size_t k = 1; k < ticks.major.size() && fits; ++k) {
      const double distance =
          length *
          (axis_coordinate(ticks.major[k], log) - axis_coordinate(ticks.major[k - 1], log)) /
          (t_hi - t_lo);
      fits = distance >= 0.5 * (room(ticks.labels[k]) + room(ticks.labels[k - 1]));
    }
    if (fits) break;
  }
  return ticks;
}

FullLayout full_layout(const Chart& chart, double ox, double oy, double width, double height,
                       const std::string& who) {
  validate(chart, who);
  FullLayout full;
  full.ox = ox;
  full.oy = oy;
  full.width = width;
  full.height = height;
  full.style = style_for(width, height);
  const Style& st = full.style;
  ChartLayout& layout = full.layout;
  layout.x_log = chart.x.log;
  layout.y_log = chart.y.log;

  // Data extents over the points both axes can show (and their error bars).
  Extent x_extent, y_extent;
  for (const Series& series : chart.series) {
    for (std::size_t i = 0; i < series.x.size(); ++i) {
      const double x = series.x[i], y = series.y[i];
      if (!shown(x, layout.x_log) || !shown(y, layout.y_log)) continue;
      layout.has_data = true;
      x_extent.add(x);
      y_extent.add(y);
      const double e = error_of(series, i);
      if (std::isfinite(e)) {
        if (shown(y + e, layout.y_log)) y_extent.add(y + e);
        if (shown(y - e, layout.y_log)) y_extent.add(y - e);
      }
    }
  }
  std::tie(layout.x_min, layout.x_max) = resolve_range(chart.x, x_extent);
  std::tie(layout.y_min, layout.y_max) = resolve_range(chart.y, y_extent);

  SurfacePtr scratch_surface(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 8, 8));
  ContextPtr scratch(cairo_create(scratch_surface.get()));
  cairo_t* cr = scratch.get();

  // Vertical: title, plot, tick labels, x label.
  const double tick_digit = digit_height(cr, st.tick);
  full.title_font = st.title;
  const double title_room = width - 2 * st.pad;
  if (const double w = text_width(cr, full.title_font, chart.title); w > title_room)
    full.title_font.size *= std::max(0.55, title_room / w);
  double top = oy + st.pad + 0.5 * tick_digit;
  if (!chart.title.empty()) {
    full.title_baseline = oy + st.pad + digit_height(cr, full.title_font);
    top = full.title_baseline + 0.3 * full.title_font.size + st.label_gap + 0.5 * tick_digit;
  }
  double bottom = oy + height - st.pad;
  full.x_label_font = st.label;
  if (!chart.x.label.empty()) {
    full.x_label_baseline = bottom - 0.25 * st.label.size;  // room for descenders
    bottom = full.x_label_baseline - digit_height(cr, st.label) - st.label_gap;
  }
  // The x tick labels are not known yet (they depend on the width left by the y tick labels):
  // room for exponents is always kept.
  const double superscript_room = 0.3 * st.tick.size;
  bottom -= tick_digit + superscript_room + st.tick_gap;
  layout.top = std::round(top);
  layout.bottom = std::round(bottom);

  // The y ticks depend only on the plot height; labels need 1.6 digit heights each, 2.2 with
  // an exponent.
  layout.y_ticks = fitting_ticks(
      layout.y_min, layout.y_max, layout.y_log, layout.bottom, layout.top,
      [&](const TickLabel& label) { return (label.superscript.empty() ? 1.6 : 2.2) * tick_digit; });
  double y_tick_width = 0;
  for (const TickLabel& label : layout.y_ticks.labels)
    y_tick_width = std::max(y_tick_width, label_width(cr, st.tick, label));

  // Horizontal: y label, y tick labels, plot, legend outside.
  double left = ox + st.pad;
  full.y_label_font = st.label;
  if (!chart.y.label.empty()) {
    const double room = layout.bottom - layout.top;
    if (const double w = text_width(cr, full.y_label_font, chart.y.label); w > room)
      full.y_label_font.size *= std::max(0.55, room / w);
    full.y_label_baseline = left + digit_height(cr, full.y_label_font);
    left = full.y_label_baseline + 0.3 * full.y_label_font.size + st.label_gap;
  }
  left += y_tick_width + st.tick_gap;
  full.legend = measure_legend(cr, chart, st);
  double right_limit = ox + width - st.pad;
  if (chart.legend_position == "outside right" && !full.legend.entries.empty())
    right_limit -= full.legend.width + st.label_gap;
  layout.left = std::round(left);
  layout.right = std::round(right_limit);
  if (!chart.x.label.empty()) {
    const double room = right_limit - left;
    if (const double w = text_width(cr, full.x_label_font, chart.x.label); w > room)
      full.x_label_font.size *= std::max(0.55, room / w);
  }

  // The x ticks: labels need their width plus a gap; the last label may hang over the plot's
  // right edge by half its width, which the right margin must hold (two passes: moving the
  // edge changes the positions a little).
  auto x_room = [&](const TickLabel& label) {
    return label_width(cr, st.tick, label) + 1.2 * st.tick.size;
  };
  for (int pass = 0; pass < 2; ++pass) {
    layout.x_ticks =
        fitting_ticks(layout.x_min, layout.x_max, layout.x_log, layout.left, layout.right, x_room);
    double overhang = 0;
    for (std::size_t k = 0; k < layout.x_ticks.major.size(); ++k) {
      const double edge = layout.x_to_pixel(layout.x_ticks.major[k]) +
                          0.5 * label_width(cr, st.tick, layout.x_ticks.labels[k]);
      overhang = std::max(overhang, edge - right_limit);
    }
    layout.right = std::round(layout.right - overhang);
  }
  bool x_superscripts = false;
  for (const TickLabel& label : layout.x_ticks.labels)
    x_superscripts = x_superscripts || !label.superscript.empty();
  full.x_tick_baseline =
      layout.bottom + st.tick_gap + tick_digit + (x_superscripts ? superscript_room : 0.0);

  // The legend.
  if (!full.legend.entries.empty()) {
    const double inset = 10 * st.s;
    if (chart.legend_position == "outside right") {
      layout.legend_placement = "outside right";
      layout.legend_box = {ox + width - st.pad - full.legend.width, layout.top, full.legend.width,
                           full.legend.height};
    } else if (chart.legend_position == "best") {
      int best_cost = std::numeric_limits<int>::max();
      for (const char* where : {"upper right", "upper left", "lower left", "lower right",
                                "center right", "center left", "upper center", "lower center"}) {
        const PixelRect box = legend_box_at(where, layout, full.legend, inset);
        const int cost = legend_cost(box, chart, layout, st);
        if (cost < best_cost) {
          best_cost = cost;
          layout.legend_placement = where;
          layout.legend_box = box;
        }
      }
    } else {
      layout.legend_placement = chart.legend_position;
      layout.legend_box = legend_box_at(chart.legend_position, layout, full.legend, inset);
    }
  }
  return full;
}

// ---------------------------------------------------------------------------------------------
// Painting.

void set_color(cairo_t* cr, const Rgb& c) {
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
}

void polygon_path(cairo_t* cr, double x, double y, double radius, int corners, double angle0) {
  for (int k = 0; k < corners; ++k) {
    const double angle = angle0 + 2 * kPi * k / corners;
    const double px = x + radius * std::cos(angle), py = y + radius * std::sin(angle);
    if (k == 0)
      cairo_move_to(cr, px, py);
    else
      cairo_line_to(cr, px, py);
  }
  cairo_close_path(cr);
}

/// A filled marker of the given shape centred on (x, y) with a thin white rim that keeps
/// overlapping markers and the line beneath apart; a cross is stroked.
void draw_marker(cairo_t* cr, MarkerShape shape, double x, double y, double r, const Rgb& color,
                 const Style& st) {
  // Radii chosen so that the shapes look about equally heavy.
  switch (shape) {
    case MarkerShape::square:
      cairo_rectangle(cr, x - 0.9 * r, y - 0.9 * r, 1.8 * r, 1.8 * r);
      break;
    case MarkerShape::triangle_up:
      polygon_path(cr, x, y + 0.15 * r, 1.3 * r, 3, -kPi / 2);
      break;
    case MarkerShape::triangle_down:
      polygon_path(cr, x, y - 0.15 * r, 1.3 * r, 3, kPi / 2);
      break;
    case MarkerShape::diamond:
      polygon_path(cr, x, y, 1.25 * r, 4, -kPi / 2);
      break;
    case MarkerShape::pentagon:
      polygon_path(cr, x, y, 1.12 * r, 5, -kPi / 2);
      break;
    case MarkerShape::hexagon:
      polygon_path(cr, x, y, 1.08 * r, 6, 0);
      break;
    case MarkerShape::cross: {
      const double d = 0.95 * r;
      cairo_move_to(cr, x - d, y - d);
      cairo_line_to(cr, x + d, y + d);
      cairo_move_to(cr, x - d, y + d);
      cairo_line_to(cr, x + d, y - d);
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
      cairo_set_source_rgb(cr, 1, 1, 1);
      cairo_set_line_width(cr, 0.55 * r + 1.6 * st.s);
      cairo_stroke_preserve(cr);
      set_color(cr, color);
      cairo_set_line_width(cr, 0.55 * r);
      cairo_stroke(cr);
      return;
    }
    case MarkerShape::automatic:
    case MarkerShape::circle:
    default:
      cairo_new_sub_path(cr);
      cairo_arc(cr, x, y, r, 0, 2 * kPi);
      break;
  }
  set_color(cr, color);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_set_line_width(cr, 0.8 * st.s);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
  cairo_stroke(cr);
}

void draw_series(cairo_t* cr, const Chart& chart, const ChartLayout& layout, const Style& st) {
  // Everything is clipped to the plot area; segments are clipped in pixel space first (to a
  // slightly larger rectangle) so that far-away points never reach cairo's fixed-point range.
  const double margin = 4 * st.line_width;
  const double x0 = layout.left - margin, y0 = layout.top - margin;
  const double x1 = layout.right + margin, y1 = layout.bottom + margin;
  const PixelRect area{layout.left, layout.top, layout.right - layout.left,
                       layout.bottom - layout.top};
  cairo_save(cr);
  cairo_rectangle(cr, area.x, area.y, area.width, area.height);
  cairo_clip(cr);

  // Error bars and lines of all series first, markers on top.
  for (std::size_t s = 0; s < chart.series.size(); ++s) {
    const Series& series = chart.series[s];
    const Rgb color = series_color(series, s);
    set_color(cr, color);
    cairo_set_line_width(cr, st.error_width);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
    const double cap = 3.5 * st.s;
    for_each_error_bar(series, layout, [&](PixelPoint p, PixelPoint q, bool bottom_real) {
      const PixelPoint bottom = p, top = q;
      if (!clip_segment(p, q, x0, y0, x1, y1)) return;
      cairo_move_to(cr, p.x, p.y);
      cairo_line_to(cr, q.x, q.y);
      for (const auto& [end, real] : {std::pair{bottom, bottom_real}, std::pair{top, true}}) {
        if (!real || !inside(area, end, margin)) continue;
        cairo_move_to(cr, end.x - cap, end.y);
        cairo_line_to(cr, end.x + cap, end.y);
      }
    });
    cairo_stroke(cr);

    if (!series.line) continue;
    cairo_set_line_width(cr, st.line_width);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    bool connected = false;
    PixelPoint pen;
    for_each_segment(series, layout, [&](PixelPoint p, PixelPoint q) {
      const PixelPoint original_q = q;
      if (!clip_segment(p, q, x0, y0, x1, y1)) {
        connected = false;
        return;
      }
      if (!connected || p.x != pen.x || p.y != pen.y) cairo_move_to(cr, p.x, p.y);
      cairo_line_to(cr, q.x, q.y);
      pen = q;
      connected = q.x == original_q.x && q.y == original_q.y;
    });
    cairo_stroke(cr);
  }
  for (std::size_t s = 0; s < chart.series.size(); ++s) {
    const Series& series = chart.series[s];
    if (!draws_markers(series)) continue;
    const Rgb color = series_color(series, s);
    const MarkerShape shape = series_marker(series, s);
    for_each_point(series, layout, [&](PixelPoint p) {
      if (inside(area, p, 2 * st.marker_radius))
        draw_marker(cr, shape, p.x, p.y, st.marker_radius, color, st);
    });
  }
  cairo_restore(cr);
}

void draw_axes(cairo_t* cr, const FullLayout& full) {
  const ChartLayout& layout = full.layout;
  const Style& st = full.style;

  // Grid: light grey at the labelled ticks, fainter at the minor ticks of log axes.
  auto grid = [&](const std::vector<double>& xs, const std::vector<double>& ys, double grey,
                  double line_width) {
    cairo_set_source_rgb(cr, grey, grey, grey);
    cairo_set_line_width(cr, line_width);
    for (const double x : xs) {
      const double px = layout.x_to_pixel(x);
      cairo_move_to(cr, px, layout.top);
      cairo_line_to(cr, px, layout.bottom);
    }
    for (const double y : ys) {
      const double py = layout.y_to_pixel(y);
      cairo_move_to(cr, layout.left, py);
      cairo_line_to(cr, layout.right, py);
    }
    cairo_stroke(cr);
  };
  const std::vector<double> none;
  grid(layout.x_log ? layout.x_ticks.minor : none, layout.y_log ? layout.y_ticks.minor : none, 0.94,
       0.8 * st.grid_width);
  grid(layout.x_ticks.major, layout.y_ticks.major, 0.86, st.grid_width);
}

void draw_frame(cairo_t* cr, const FullLayout& full, const Chart& chart) {
  const ChartLayout& layout = full.layout;
  const Style& st = full.style;
  const Rgb ink{0.1, 0.1, 0.1};
  set_color(cr, ink);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  // Ticks point inwards on all four sides.
  auto ticks = [&](const std::vector<double>& xs, const std::vector<double>& ys, double length) {
    for (const double x : xs) {
      const double px = layout.x_to_pixel(x);
      cairo_move_to(cr, px, layout.bottom);
      cairo_line_to(cr, px, layout.bottom - length);
      cairo_move_to(cr, px, layout.top);
      cairo_line_to(cr, px, layout.top + length);
    }
    for (const double y : ys) {
      const double py = layout.y_to_pixel(y);
      cairo_move_to(cr, layout.left, py);
      cairo_line_to(cr, layout.left + length, py);
      cairo_move_to(cr, layout.right, py);
      cairo_line_to(cr, layout.right - length, py);
    }
  };
  cairo_set_line_width(cr, 0.8 * st.frame_width);
  ticks(layout.x_ticks.minor, layout.y_ticks.minor, st.minor_tick);
  cairo_stroke(cr);
  cairo_set_line_width(cr, st.frame_width);
  ticks(layout.x_ticks.major, layout.y_ticks.major, st.major_tick);
  cairo_stroke(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_MITER);
  cairo_rectangle(cr, layout.left, layout.top, layout.right - layout.left,
                  layout.bottom - layout.top);
  cairo_stroke(cr);

  // Tick labels.
  const double tick_digit = digit_height(cr, st.tick);
  for (std::size_t k = 0; k < layout.x_ticks.major.size(); ++k) {
    const TickLabel& label = layout.x_ticks.labels[k];
    const double px = layout.x_to_pixel(layout.x_ticks.major[k]);
    show_label(cr, st.tick, px - 0.5 * label_width(cr, st.tick, label), full.x_tick_baseline,
               label);
  }
  for (std::size_t k = 0; k < layout.y_ticks.major.size(); ++k) {
    const TickLabel& label = layout.y_ticks.labels[k];
    const double py = layout.y_to_pixel(layout.y_ticks.major[k]);
    // A label with an exponent is centred on its whole height, digits and exponent together.
    const double baseline =
        py + 0.5 * tick_digit + (label.superscript.empty() ? 0.0 : 0.15 * st.tick.size);
    show_label(cr, st.tick, layout.left - st.tick_gap - label_width(cr, st.tick, label), baseline,
               label);
  }

  // Axis labels and title, centred on the plot area.
  if (!chart.x.label.empty()) {
    const double w = text_width(cr, full.x_label_font, chart.x.label);
    show_text(cr, full.x_label_font, 0.5 * (layout.left + layout.right - w), full.x_label_baseline,
              chart.x.label);
  }
  if (!chart.y.label.empty() && fonts().text) {
    const double w = text_width(cr, full.y_label_font, chart.y.label);
    cairo_save(cr);
    cairo_translate(cr, full.y_label_baseline, 0.5 * (layout.top + layout.bottom + w));
    cairo_rotate(cr, -kPi / 2);
    show_text(cr, full.y_label_font, 0, 0, chart.y.label);
    cairo_restore(cr);
  }
  if (!chart.title.empty()) {
    const double w = text_width(cr, full.title_font, chart.title);
    const double x = std::clamp(0.5 * (layout.left + layout.right - w), full.ox + st.pad,
                                std::max(full.ox + st.pad, full.ox + full.width - st.pad - w));
    show_text(cr, full.title_font, x, full.title_baseline, chart.title);
  }
  if (!layout.has_data) {
    const std::string note = "no data";
    const double w = text_width(cr, st.note, note);
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
    show_text(cr, st.note, 0.5 * (layout.left + layout.right - w),
              0.5 * (layout.top + layout.bottom + digit_height(cr, st.note)), note);
  }
}

void draw_legend(cairo_t* cr, const FullLayout& full, const Chart& chart) {
  const ChartLayout& layout = full.layout;
  const LegendGeometry& legend = full.legend;
  const Style& st = full.style;
  if (layout.legend_placement.empty()) return;
  const PixelRect& box = layout.legend_box;
  const double radius = 3 * st.s;
  cairo_new_sub_path(cr);
  cairo_arc(cr, box.x + box.width - radius, box.y + radius, radius, -kPi / 2, 0);
  cairo_arc(cr, box.x + box.width - radius, box.y + box.height - radius, radius, 0, kPi / 2);
  cairo_arc(cr, box.x + radius, box.y + box.height - radius, radius, kPi / 2, kPi);
  cairo_arc(cr, box.x + radius, box.y + radius, radius, kPi, 1.5 * kPi);
  cairo_close_path(cr);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.9);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
  cairo_set_line_width(cr, 0.9 * st.s);
  cairo_stroke(cr);

  const double digit = digit_height(cr, st.legend);
  for (std::size_t row = 0; row < legend.entries.size(); ++row) {
    const std::size_t s = legend.entries[row];
    const Series& series = chart.series[s];
    const Rgb color = series_color(series, s);
    const double cy =
        box.y + legend.inner_pad + (static_cast<double>(row) + 0.5) * legend.row_height;
    const double x0 = box.x + legend.inner_pad, x1 = x0 + legend.sample_width;
    const double cx = 0.5 * (x0 + x1);
    set_color(cr, color);
    if (series.line) {
      cairo_set_line_width(cr, st.line_width);
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
      cairo_move_to(cr, x0, cy);
      cairo_line_to(cr, x1, cy);
      cairo_stroke(cr);
    }
    if (!series.y_error.empty()) {
      const double half = 0.42 * legend.row_height, cap = 3.5 * st.s;
      cairo_set_line_width(cr, st.error_width);
      cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
      cairo_move_to(cr, cx, cy - half);
      cairo_line_to(cr, cx, cy + half);
      for (const double y : {cy - half, cy + half}) {
        cairo_move_to(cr, cx - cap, y);
        cairo_line_to(cr, cx + cap, y);
      }
      cairo_stroke(cr);
    }
    if (draws_markers(series))
      draw_marker(cr, series_marker(series, s), cx, cy, st.marker_radius, color, st);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    show_text(cr, st.legend, x1 + 0.6 * st.legend.size, cy + 0.5 * digit, series.label);
  }
}

void paint_chart(cairo_t* cr, const FullLayout& full, const Chart& chart) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_rectangle(cr, full.ox, full.oy, full.width, full.height);
  cairo_fill(cr);
  draw_axes(cr, full);
  draw_series(cr, chart, full.layout, full.style);
  draw_frame(cr, full, chart);
  draw_legend(cr, full, chart);
}

/// Paints with `paint` on a width × height picture and writes it to `path` atomically.
template <class Paint>
void write_png(const std::string& path, int width, int height, const std::string& who,
               Paint&& paint) {
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(
        fmt::format("{}: cannot create a {} x {} picture: {}", who, width, height,
                    cairo_status_to_string(cairo_surface_status(surface.get()))));
  ContextPtr cr(cairo_create(surface.get()));
  paint(cr.get());
  if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(fmt::format("{}: drawing {} failed: {}", who, path,
                                         cairo_status_to_string(cairo_status(cr.get()))));
  cairo_surface_flush(surface.get());
  write_png_file(path, surface.get());
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public functions.

Rgb plot_palette(int index) {
  // Okabe & Ito (2008), "Color Universal Design": blue, vermillion, bluish green, reddish
  // purple, orange, sky blue, black, yellow.
  static constexpr std::array<std::array<int, 3>, 8> colors = {{{0, 114, 178},
                                                                {213, 94, 0},
                                                                {0, 158, 115},
                                                                {204, 121, 167},
                                                                {230, 159, 0},
                                                                {86, 180, 233},
                                                                {0, 0, 0},
                                                                {240, 228, 66}}};
  const auto& c = colors[static_cast<std::size_t>(((index % 8) + 8) % 8)];
  return {c[0] / 255.0, c[1] / 255.0, c[2] / 255.0};
}

MarkerShape plot_marker(int index) {
  static constexpr std::array<MarkerShape, 8> shapes = {
      MarkerShape::circle,  MarkerShape::square,        MarkerShape::triangle_up,
      MarkerShape::diamond, MarkerShape::triangle_down, MarkerShape::pentagon,
      MarkerShape::hexagon, MarkerShape::cross};
  // Seven colours' worth of offset: with 8 colours and 8 shapes cycling together, series k and
  // k + 8 would look alike; shifting the shape by one every cycle keeps 64 series distinct.
  const int cycle = ((index % 64) + 64) % 64;
  return shapes[static_cast<std::size_t>((cycle + cycle / 8) % 8)];
}

std::string TickLabel::plain() const {
  auto ascii = [](std::string s) {
    for (const auto& [from, to] :
         {std::pair{kMinus, std::string("-")}, std::pair{kTimes, std::string("x")}}) {
      for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at))
        s.replace(at, from.size(), to);
    }
    return s;
  };
  return superscript.empty() ? ascii(text) : ascii(text) + "^" + ascii(superscript);
}

AxisTicks axis_ticks(double lo, double hi, bool log, int max_major) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
    throw std::invalid_argument(fmt::format("axis_ticks: bad range [{}, {}]", lo, hi));
  if (log && !(lo > 0))
    throw std::invalid_argument(fmt::format("axis_ticks: log range [{}, {}] not positive", lo, hi));
  max_major = std::max(2, max_major);
  return log ? log_ticks(lo, hi, max_major) : linear_ticks(lo, hi, max_major);
}

double ChartLayout::x_to_pixel(double x) const {
  if (!shown(x, x_log)) return kNaN;
  const double t = axis_coordinate(x, x_log), t0 = axis_coordinate(x_min, x_log),
               t1 = axis_coordinate(x_max, x_log);
  return left + (t - t0) / (t1 - t0) * (right - left);
}

double ChartLayout::y_to_pixel(double y) const {
  if (!shown(y, y_log)) return kNaN;
  const double t = axis_coordinate(y, y_log), t0 = axis_coordinate(y_min, y_log),
               t1 = axis_coordinate(y_max, y_log);
  return bottom - (t - t0) / (t1 - t0) * (bottom - top);
}

ChartLayout layout_chart(const Chart& chart) {
  return full_layout(chart, 0, 0, chart.width_px, chart.height_px, "layout_chart").layout;
}

void draw_chart_png(const std::string& path, const Chart& chart) {
  const FullLayout full =
      full_layout(chart, 0, 0, chart.width_px, chart.height_px, "draw_chart_png");
  write_png(path, chart.width_px, chart.height_px, "draw_chart_png",
            [&](cairo_t* cr) { paint_chart(cr, full, chart); });
}

void draw_charts_png(const std::string& path, const std::vector<Chart>& charts, int columns) {
  const std::string who = "draw_charts_png";
  if (charts.empty()) throw std::invalid_argument(who + ": no charts");
  if (columns < 1) throw std::invalid_argument(fmt::format("{}: {} columns", who, columns));
  const std::size_t n_columns = std::min(charts.size(), static_cast<std::size_t>(columns));
  const std::size_t n_rows = (charts.size() + n_columns - 1) / n_columns;
  int cell_width = 0, cell_height = 0;
  for (const Chart& chart : charts) {
    cell_width = std::max(cell_width, chart.width_px);
    cell_height = std::max(cell_height, chart.height_px);
  }
  const std::size_t width = n_columns * static_cast<std::size_t>(std::max(cell_width, 0));
  const std::size_t height = n_rows * static_cast<std::size_t>(std::max(cell_height, 0));
  if (width > 32000 || height > 32000)
    throw std::invalid_argument(fmt::format(
        "{}: the grid would be {} x {} px (cairo's limit is 32767)", who, width, height));
  std::vector<FullLayout> layouts;
  for (std::size_t k = 0; k < charts.size(); ++k) {
    Chart cell = charts[k];  // validated at its own size, laid out at the cell's
    validate(cell, fmt::format("{}: chart {}", who, k));
    cell.width_px = cell_width;
    cell.height_px = cell_height;
    layouts.push_back(full_layout(cell, static_cast<double>((k % n_columns) * cell_width),
                                  static_cast<double>((k / n_columns) * cell_height), cell_width,
                                  cell_height, fmt::format("{}: chart {}", who, k)));
  }
  write_png(path, static_cast<int>(width), static_cast<int>(height), who, [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    for (std::size_t k = 0; k < charts.size(); ++k) paint_chart(cr, layouts[k], charts[k]);
  });
}

}  // namespace ringfrag
