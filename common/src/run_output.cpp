// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/run_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "ringfrag/common/picture.hpp"

namespace ringfrag {

std::string interrupted_message(std::uint64_t step, double t_normalized,
                                const std::string& checkpoint) {
  if (checkpoint.empty())
    return fmt::format("interrupted at step {} (t = {:.3f} R/v_e); no results written", step,
                       t_normalized);
  return fmt::format(
      "interrupted at step {} (t = {:.3f} R/v_e); no results written, checkpoint written to {}: "
      "continue the run with --restart",
      step, t_normalized, checkpoint);
}

std::string format_duration(double s) {
  if (s < 60) return fmt::format("{:.0f} s", s);
  if (s < 3600) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f} h {:02.0f} min", std::floor(s / 3600), std::fmod(s / 60, 60));
}

RunLoading::RunLoading(const Config& config, double outer_radius, double wave_speed)
    : RunLoading(RunParameters::from_config(config), outer_radius, wave_speed) {}

RunLoading::RunLoading(const RunParameters& parameters, double outer_radius, double wave_speed)
    : rate_normalized(parameters.strain_rate),
      strain_rate(rate_normalized * wave_speed / outer_radius),
      time_unit(outer_radius / wave_speed),
      radius(outer_radius),
      homogeneous(parameters.profile == LoadProfile::homogeneous) {}

void RunLoading::describe(RunSummary& s, std::uint64_t n_steps, double t_end,
                          const std::string& end_reason) const {
  s.strain_rate = strain_rate;
  s.strain_rate_normalized = rate_normalized;
  s.load_profile = homogeneous ? "homogeneous" : "uniform";
  s.n_steps = n_steps;
  s.t_end = t_end;
  s.t_end_normalized = t_end / time_unit;
  s.end_reason = end_reason;
}

RunSchedule::RunSchedule(const Config& config, double time_unit)
    : RunSchedule(RunParameters::from_config(config), time_unit) {}

RunSchedule::RunSchedule(const RunParameters& parameters, double time_unit)
    : time_unit_(time_unit),
      t_max_(parameters.t_max * time_unit),
      t_min_(parameters.t_min * time_unit),
      quiet_(parameters.quiet_time * time_unit),
      sample_interval_(parameters.output_interval * time_unit),
      next_sample_(sample_interval_),
      n_snapshots_(static_cast<std::size_t>(parameters.snapshots)),
      written_(n_snapshots_ > 0 ? 1 : 0) {}

bool RunSchedule::sample_due(double t) {
  if (t < next_sample_) return false;
  next_sample_ += sample_interval_;
  return true;
}

bool RunSchedule::snapshot_due(double t, double last_break_time) const {
  // Snapshots 1 … N − 2 lie between the initial and the final state; none before the first
  // break (the ring only expands) and none at the step that ends the run (the final state).
  if (n_snapshots_ < 3 || written_ + 1 >= n_snapshots_ || last_break_time < 0) return false;
  if (!end_reason(t, last_break_time).empty()) return false;
  if (written_ == 1) return true;  // the first break: the first crack
  // Geometric towards the end as known now: the N − 1 − written_ intervals left from the
  // last snapshot to the final state share log(T / t_last) equally.
  const double intervals = static_cast<double>(n_snapshots_ - written_);
  const double due = last_snapshot_time_ *
                     std::pow(earliest_end(last_break_time) / last_snapshot_time_, 1.0 / intervals);
  return t >= due;
}

std::string RunSchedule::end_reason(double t, double last_break_time) const {
  if (t >= t_max_) return "t_max";
  if (t >= t_min_ && t - std::max(last_break_time, 0.0) >= quiet_) return "quiet";
  return {};
}

double RunSchedule::earliest_end(double last_break_time) const {
  return std::min(t_max_, std::max(t_min_, std::max(last_break_time, 0.0) + quiet_));
}

void RunSchedule::archive(StateArchive archive) {
  archive.field("next_sample", next_sample_);
  std::uint64_t written = written_;
  archive.field("snapshots_written", written);
  written_ = static_cast<std::size_t>(written);
  archive.field("last_snapshot_time", last_snapshot_time_);
}

void archive_time_series(StateArchive archive, RunTimeSeries& series) {
  archive.field("time", series.time);
  for (EnergySeries& e : series.energies) archive.field("energy/" + e.name, e.values);
  archive.field("links_broken", series.links_broken);
}

void archive_wave_speed(StateArchive archive, RunSummary& summary) {
  double wave_speed = summary.wave_speed;
  auto source = static_cast<std::int64_t>(summary.wave_speed_source);
  archive.field("wave_speed", wave_speed);
  archive.field("wave_speed_source", source);
  if (!archive.is_restoring()) return;
  // The same bits, not only an equal value: a continuation is bit for bit from the same speed.
  const auto bits = [](double v) {
    std::uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  if (bits(wave_speed) != bits(summary.wave_speed))
    throw std::runtime_error(fmt::format(
        "the wave speed is {:.17g} now and {:.17g} in the checkpoint: the run cannot continue "
        "bit for bit (set dem.wave_speed or fem.wave_speed to the checkpoint's)",
        summary.wave_speed, wave_speed));
  summary.wave_speed_source = static_cast<WaveSpeedSource>(source);
}

ProgressLine::ProgressLine(Mode mode, double log_interval_s, double t_start)
    : mode_(mode),
      interval_s_(mode == Mode::log ? log_interval_s : 0.5),
      t_start_(t_start),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

bool ProgressLine::due(std::uint64_t step) {
  if (mode_ == Mode::off || (step & 63) != 0) return false;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() < interval_s_) return false;
  last_ = now;
  return true;
}

void ProgressLine::show(std::uint64_t step, double t, const RunSchedule& schedule,
                        double last_break_time, const std::string& detail) {
  const double elapsed = std::chrono::duration<double>(last_ - start_).count();
  // The run ends between two bounds that hold whatever comes: the earliest end given the breaks
  // so far (a later break only moves it later) and t_max. The wall times to them are estimates
  // at the present pace (which slows while pieces are in contact): said as such, never as
  // bounds.
  const double earliest = schedule.earliest_end(last_break_time), latest = schedule.t_max();
  const double pace = t > t_start_ ? elapsed / (t - t_start_) : 0.0;  // wall s per unit of t
  const std::string soonest = format_duration(pace * std::max(0.0, earliest - t));
  const std::string longest = format_duration(pace * std::max(0.0, latest - t));
  const double unit = schedule.time_unit();
  if (mode_ == Mode::terminal) {
    std::fprintf(stderr,
                 "\r  t = %.2f R/v_e  step %llu  %s  ends at t = %.2f to %.0f, in %s to %s at "
                 "this pace   ",
                 t / unit, static_cast<unsigned long long>(step), detail.c_str(), earliest / unit,
                 latest / unit, soonest.c_str(), longest.c_str());
  } else {
    std::fprintf(stderr,
                 "progress: t = %.3f R/v_e, step %llu, %s, %s elapsed; the run ends between t = "
                 "%.3f R/v_e (if no link breaks any more: the quiet time after the last break, "
                 "not before t_min) and t = %.3g R/v_e (t_max): in about %s to %s at this pace\n",
                 t / unit, static_cast<unsigned long long>(step), detail.c_str(),
                 format_duration(elapsed).c_str(), earliest / unit, latest / unit, soonest.c_str(),
                 longest.c_str());
  }
  std::fflush(stderr);
}

void ProgressLine::finish() {
  if (mode_ == Mode::terminal) std::fprintf(stderr, "\r%160s\r", "");
}

CellFragmentFields cell_fragment_fields(const FragmentAnalysis& fragments) {
  CellFragmentFields fields;
  for (const int f : fragments.fragment_of_cell) {
    const Fragment& fragment = fragments.fragments[static_cast<std::size_t>(f)];
    fields.fragment.push_back(f);
    fields.type.push_back(static_cast<std::int64_t>(fragment.type));
    fields.powder.push_back(fragment.powder ? 1 : 0);
  }
  return fields;
}

void write_fragment_table(Hdf5File& h5, const FragmentAnalysis& fragments) {
  const std::size_t nf = fragments.fragments.size();
  const CellFragmentFields cells = cell_fragment_fields(fragments);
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
  h5.write("/fragments/cell_fragment", cells.fragment, "1");
  h5.write("/fragments/cell_type", cells.type, "1");
  h5.write("/fragments/cell_powder", cells.powder, "1");
  h5.write("/fragments/mass", f_mass, "rho*l0^2");
  h5.write("/fragments/n_cells", f_cells, "1");
  h5.write("/fragments/type", f_type, "1");
  h5.write("/fragments/powder", f_powder, "1");
  h5.write("/fragments/center_of_mass", f_com, "l0", 2);
  h5.write("/fragments/velocity", f_vel, "l0/t", 2);
  h5.set_attribute("/fragments", "type_names",
                   std::string("0 spanning, 1 inner_surface, 2 outer_surface, 3 bulk"));
}

FragmentColours fragment_colours_from_config(const Config& config) {
  return RunParameters::from_config(config).fragment_colours == "fragment"
             ? FragmentColours::fragment
             : FragmentColours::type;
}

namespace {

/// The colours of the fragment types and of powder, the same as the figures'
/// (python/ringfrag/figures.py TYPE_COLORS, Okabe–Ito colours that stay apart for colour-blind
/// readers).
Rgb hex_colour(unsigned rgb) {
  return {((rgb >> 16) & 0xff) / 255.0, ((rgb >> 8) & 0xff) / 255.0, (rgb & 0xff) / 255.0};
}
Rgb type_colour(FragmentType type) {
  switch (type) {
    case FragmentType::spanning:
      return hex_colour(0x0072B2);
    case FragmentType::bulk:
      return hex_colour(0x009E73);
    case FragmentType::inner_surface:
      return hex_colour(0xE69F00);
    case FragmentType::outer_surface:
      return hex_colour(0xD55E00);
  }
  return {};
}
const Rgb kPowderColour = hex_colour(0x555555);

/// Fragment `k`'s shade of `base`: lighter or darker by up to ±18 % (more mixes orange and
/// vermilion), neighbours in id apart (the golden-ratio sequence), so that two touching fragments
/// of one type are told apart.
Rgb shade(const Rgb& base, std::size_t k) {
  const double u = std::fmod(0.6180339887498949 * static_cast<double>(k), 1.0);  // in [0, 1)
  const double f = 0.82 + 0.36 * u;
  const auto scale = [f](double c) { return f <= 1 ? c * f : c + (1 - c) * (f - 1); };
  return {scale(base.r), scale(base.g), scale(base.b)};
}

}  // namespace

void draw_fragments_png(const std::string& path, const RingMesh& mesh,
                        const FragmentAnalysis& fragments, const std::string& title,
                        FragmentColours colours) {
  std::vector<Rgb> fill(mesh.n_cells());
  for (std::size_t c = 0; c < mesh.n_cells(); ++c) {
    const auto f = static_cast<std::size_t>(fragments.fragment_of_cell[c]);
    const Fragment& fragment = fragments.fragments[f];
    if (fragment.powder)
      fill[c] = kPowderColour;
    else if (colours == FragmentColours::type)
      fill[c] = shade(type_colour(fragment.type), f);
    else
      fill[c] = distinct_color(f);
  }
  PictureOptions picture;
  picture.title = title;
  picture.region = fragments.fragment_of_cell;  // the cracks between the pieces
  if (colours == FragmentColours::type)
    for (const FragmentType t : {FragmentType::spanning, FragmentType::bulk,
                                 FragmentType::inner_surface, FragmentType::outer_surface}) {
      std::string label = to_string(t);  // "inner_surface" → "inner surface"
      std::replace(label.begin(), label.end(), '_', ' ');
      picture.legend.push_back({label, type_colour(t)});
    }
  picture.legend.push_back({"powder (single cells)", kPowderColour});
  draw_cells_png(path, mesh, fill, picture);
}

LoopOutcome run_time_loop(RunStepper& solver, RunSchedule& schedule, const RunControl& control) {
  const RunCheckpoints& checkpoints = control.checkpoints;
  double seconds_before = 0;  // loop time of the run before its restart
  const auto archive_all = [&](const StateArchive& archive) {
    schedule.archive(archive.group("schedule"));
    archive.group("loop").field("seconds", seconds_before);
    solver.archive(archive);
  };
  if (checkpoints.restart) {
    archive_all(StateArchive::restoring(*checkpoints.restart));
  } else {
    solver.sample();
    solver.snapshot(0);
  }
  const bool shown = control.show_progress_here;
  ProgressLine progress(!shown                       ? ProgressLine::Mode::off
                        : control.progress           ? ProgressLine::Mode::terminal
                        : control.log_interval_s > 0 ? ProgressLine::Mode::log
                                                     : ProgressLine::Mode::off,
                        control.log_interval_s, solver.time());
  const auto start = std::chrono::steady_clock::now();
  const auto loop_seconds = [&] {
    return seconds_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  auto last_checkpoint = start;
  const auto write_checkpoint_now = [&] {
    FinishingWrite writing;  // the interruption thread waits for it (within reason)
    RunState state;
    const double before = seconds_before;
    seconds_before = loop_seconds();
    archive_all(StateArchive::saving(state));
    seconds_before = before;
    if (solver.collect_state(state))
      write_checkpoint(checkpoints.path, checkpoints.identity, state);
    last_checkpoint = std::chrono::steady_clock::now();
  };
  LoopOutcome outcome;
  while (true) {
    solver.step();
    const double t = solver.time();
    if (schedule.sample_due(t)) solver.sample();
    if (schedule.snapshot_due(t, solver.last_break_time()))
      solver.snapshot(schedule.next_snapshot(t));
    outcome.end_reason = schedule.end_reason(t, solver.last_break_time());
    if (!outcome.end_reason.empty()) break;
    // A step boundary: what a checkpoint holds, where a restart continues.
    const std::uint64_t step = solver.n_steps();
    const bool forced = checkpoints.stop_at_step != 0 && step == checkpoints.stop_at_step;
    if (solver.stop_agreed(control.stop_requested && *control.stop_requested) || forced) {
      progress.finish();
      if (checkpoints.path.empty())
        throw RunInterrupted(interrupted_message(step, t / schedule.time_unit()));
      write_checkpoint_now();
      throw RunInterrupted(interrupted_message(step, t / schedule.time_unit(), checkpoints.path));
    }
    if (!checkpoints.path.empty() && checkpoints.interval_s > 0 && (step & 63) == 0 &&
        solver.checkpoint_agreed(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint)
                .count() >= checkpoints.interval_s))
      write_checkpoint_now();
    if (progress.due(step))
      progress.show(step, t, schedule, solver.last_break_time(), solver.progress_detail());
  }
  progress.finish();
  outcome.loop_seconds = loop_seconds();
  if (solver.last_sample_time() < solver.time()) solver.sample();
  if (schedule.final_snapshot_due()) solver.snapshot(schedule.next_snapshot(solver.time()));
  return outcome;
}

}  // namespace ringfrag
