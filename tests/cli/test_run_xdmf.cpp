// SPDX-License-Identifier: GPL-3.0-or-later
// What ParaView reads from a run: the snapshot times of RunSchedule, and, on runs made here
// through the executable, that the last step of run.xdmf carries the fragment arrays of
// /fragments and that the link states of the last snapshot (links.xdmf) are the run's broken
// links — for the DEM and the FEM.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/run_output.hpp"
#include "support/ringfrag_cli.hpp"

namespace {

using ringfrag::Hdf5File;

/// The times at which a schedule writes snapshots (the initial one at 0 included) over a run of
/// step `dt` whose links break at `breaks` (ascending), as run_time_loop drives it.
std::vector<double> snapshot_times(ringfrag::RunSchedule& schedule, double dt,
                                   const std::vector<double>& breaks) {
  std::vector<double> times{0.0};
  double last_break = -1;
  std::size_t next_break = 0;
  for (int step = 1; step < 10000000; ++step) {
    const double t = step * dt;
    while (next_break < breaks.size() && breaks[next_break] <= t) last_break = breaks[next_break++];
    if (schedule.snapshot_due(t, last_break)) {
      schedule.next_snapshot(t);
      times.push_back(t);
    }
    if (!schedule.end_reason(t, last_break).empty()) {
      if (schedule.final_snapshot_due()) {
        schedule.next_snapshot(t);
        times.push_back(t);
      }
      return times;
    }
  }
  ADD_FAILURE() << "the run never ended";
  return times;
}

ringfrag::Config run_config(int snapshots) {
  static const ringfrag::ParameterRegistry registry = [] {
    ringfrag::ParameterRegistry r;
    ringfrag::declare_run_parameters(r);
    return r;
  }();
  ringfrag::Config c(registry);
  c.set("run.t_max", 20.0);
  c.set("run.t_min", 2.0);
  c.set("run.quiet_time", 1.0);
  c.set("run.snapshots", std::int64_t{snapshots});
  return c;
}

}  // namespace

// Breaks from t = 0.5 to 3: the first snapshot after the initial one is the first break, the
// others follow geometrically towards the end known at the time, the last is the end (t = 4,
// quiet 1 after the last break), all ten inside the run.
TEST(RunSchedule, SnapshotsStartAtTheFirstBreakAndSpreadGeometricallyToTheEnd) {
  ringfrag::RunSchedule schedule(run_config(10), 1.0);
  std::vector<double> breaks;
  for (double t = 0.5; t <= 3.0; t += 0.01) breaks.push_back(t);
  const double dt = 1e-3;
  const std::vector<double> t = snapshot_times(schedule, dt, breaks);
  ASSERT_EQ(t.size(), 10u);
  EXPECT_NEAR(t[1], 0.5, dt);                          // the first break, to a step
  EXPECT_NEAR(t.back(), breaks.back() + 1.0, 2 * dt);  // the end, by the quiet rule
  for (std::size_t k = 2; k + 1 < t.size(); ++k) {
    EXPECT_GT(t[k], t[k - 1]);
    // While the breaks go on, the end known is at most 1 after the current time, at least
    // t_min = 2: each snapshot lies where the geometric rule puts it from the previous one, to a
    // step (the end moves by less than a step per step).
    const double ratio = t[k] / t[k - 1];
    EXPECT_GT(ratio, 1.0) << k;
    EXPECT_LT(ratio, std::pow(4.0 / t[k - 1], 1.0 / static_cast<double>(10 - k)) + 2 * dt) << k;
  }
  // Denser early: the intervals between the in-run snapshots grow.
  for (std::size_t k = 3; k + 1 < t.size(); ++k) EXPECT_GT(t[k] - t[k - 1], t[k - 1] - t[k - 2]);
}

// No break, no snapshot between the initial and the final state; one or two snapshots: those.
TEST(RunSchedule, WithoutBreaksOnlyTheInitialAndTheFinalState) {
  ringfrag::RunSchedule quiet(run_config(10), 1.0);
  EXPECT_EQ(snapshot_times(quiet, 1e-3, {}), (std::vector<double>{0.0, 2.0}));
  ringfrag::RunSchedule two(run_config(2), 1.0);
  EXPECT_EQ(snapshot_times(two, 1e-3, {0.5}).size(), 2u);
  ringfrag::RunSchedule one(run_config(1), 1.0);
  EXPECT_EQ(snapshot_times(one, 1e-3, {0.5}), (std::vector<double>{0.0}));
}

// A break at every step until t_max: the end is t_max, reached with every snapshot inside.
TEST(RunSchedule, BreaksUntilTmaxEndWithTheFinalStateAtTmax) {
  ringfrag::RunSchedule schedule(run_config(6), 1.0);
  std::vector<double> breaks;
  for (int k = 1; k <= 200; ++k) breaks.push_back(0.1 * k);
  const std::vector<double> t = snapshot_times(schedule, 0.01, breaks);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_NEAR(t.back(), 20.0, 0.011);
  EXPECT_TRUE(std::is_sorted(t.begin(), t.end()));
  EXPECT_LT(t[t.size() - 2], t.back());  // no two snapshots at the end
}

namespace {

/// The HDF5 dataset of the attribute `name` in the last time step of an XDMF file.
std::string last_step_dataset(const std::string& xdmf, const std::string& name) {
  std::ifstream in(xdmf);
  std::stringstream text;
  text << in.rdbuf();
  const std::string x = text.str();
  const std::size_t last = x.rfind("<Time Value=");
  EXPECT_NE(last, std::string::npos) << xdmf;
  const std::size_t a = x.find("<Attribute Name=\"" + name + "\"", last);
  EXPECT_NE(a, std::string::npos) << name << " in the last step of " << xdmf;
  if (a == std::string::npos) return {};
  const std::size_t begin = x.find("run.h5:", a) + 7;
  return x.substr(begin, x.find('<', begin) - begin);
}

/// The time of the last step of an XDMF file.
double last_step_time(const std::string& xdmf) {
  std::ifstream in(xdmf);
  std::stringstream text;
  text << in.rdbuf();
  const std::string x = text.str();
  const std::size_t last = x.rfind("<Time Value=\"");
  return last == std::string::npos ? -1.0 : std::stod(x.substr(last + 13));
}

/// The link states of snapshot k.
std::string link_states_of_snapshot(std::size_t k) {
  std::string digits = std::to_string(k);
  return "/snapshots/" + std::string(4 - std::min<std::size_t>(4, digits.size()), '0') + digits +
         "/link_intact";
}

std::size_t zeros(const std::vector<std::int64_t>& v) {
  return static_cast<std::size_t>(std::count(v.begin(), v.end(), 0));
}

/// A run of `method` on a small ring that breaks, then the checks of the file comment.
void expect_paraview_arrays_agree(const std::string& method) {
  const std::string dir = ringfrag::testing::scratch_dir("run_xdmf", method);
  const auto r = ringfrag::testing::run_ringfrag_captured(
      method +
      " --set ring.R=12 --set ring.thickness=0.25 --set load.strain_rate=0.05 "
      "--set run.t_max=3 --set run.t_min=0.5 --set run.quiet_time=0.5 --set run.snapshots=6 "
      "--out " +
      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json s;
  std::ifstream(dir + "/summary.json") >> s;
  const auto n_broken = s["n_links_broken"].get<std::size_t>();
  ASSERT_GT(n_broken, 0u) << "the ring should break at this rate";
  Hdf5File h5(dir + "/run.h5", Hdf5File::Mode::read);

  // The fragment arrays of the last step, per cell (DEM) or per triangle (FEM), are those of
  // the fragment table.
  const std::string run_xdmf = dir + "/run.xdmf";
  const auto cell_fragment = h5.read_integers("/fragments/cell_fragment");
  const auto type = h5.read_integers("/fragments/type");
  const auto powder = h5.read_integers("/fragments/powder");
  std::vector<std::int64_t> element_cell(cell_fragment.size());
  for (std::size_t c = 0; c < element_cell.size(); ++c) element_cell[c] = static_cast<int>(c);
  if (method == "fem") element_cell = h5.read_integers("/fem/triangle_cell");
  const auto shown_fragment = h5.read_integers(last_step_dataset(run_xdmf, "fragment"));
  const auto shown_type = h5.read_integers(last_step_dataset(run_xdmf, "fragment_type"));
  const auto shown_powder = h5.read_integers(last_step_dataset(run_xdmf, "powder"));
  ASSERT_EQ(shown_fragment.size(), element_cell.size());
  ASSERT_EQ(shown_type.size(), element_cell.size());
  ASSERT_EQ(shown_powder.size(), element_cell.size());
  std::vector<std::size_t> types_shown(4, 0);
  for (std::size_t e = 0; e < element_cell.size(); ++e) {
    const auto f =
        static_cast<std::size_t>(cell_fragment[static_cast<std::size_t>(element_cell[e])]);
    ASSERT_EQ(shown_fragment[e], static_cast<std::int64_t>(f)) << e;
    ASSERT_EQ(shown_type[e], type[f]) << e;
    ASSERT_EQ(shown_powder[e], powder[f]) << e;
    ++types_shown[static_cast<std::size_t>(shown_type[e])];
  }
  EXPECT_GT(std::count_if(types_shown.begin(), types_shown.end(), [](auto n) { return n > 0; }), 1)
      << "a broken ring shows fragments of more than one type";
  EXPECT_NEAR(last_step_time(run_xdmf), s["t_end"].get<double>(), 1e-8 * s["t_end"].get<double>());

  // The links of the last snapshot: as many not intact as summary.json's broken links, the
  // same as /final/link_intact; the step is the end of the run.
  const std::string links_xdmf = dir + "/links.xdmf";
  const auto last_intact = h5.read_integers(last_step_dataset(links_xdmf, "intact"));
  EXPECT_EQ(last_intact.size(), s["n_links"].get<std::size_t>());
  EXPECT_EQ(zeros(last_intact), n_broken);
  EXPECT_EQ(last_intact, h5.read_integers("/final/link_intact"));
  EXPECT_NEAR(last_step_time(links_xdmf), s["t_end"].get<double>(),
              1e-8 * s["t_end"].get<double>());
  // Every snapshot has its link states; broken links never heal, and the first snapshot after
  // the initial one is the first break (snapshots start at it).
  std::size_t n_snapshots = 0, previous = 0;
  while (h5.exists(link_states_of_snapshot(n_snapshots))) ++n_snapshots;
  EXPECT_GE(n_snapshots, 3u);
  EXPECT_LE(n_snapshots, 6u);
  for (std::size_t k = 0; k < n_snapshots; ++k) {
    const std::size_t broken = zeros(h5.read_integers(link_states_of_snapshot(k)));
    EXPECT_GE(broken, previous) << k;
    if (k == 0) {
      EXPECT_EQ(broken, 0u);
    } else if (k == 1) {
      EXPECT_GE(broken, 1u);
    }
    previous = broken;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST(RunXdmf, DemLastStepShowsTheFragmentTableAndTheBrokenLinks) {
  expect_paraview_arrays_agree("dem");
}

#ifdef RINGFRAG_HAVE_FEM
TEST(RunXdmf, FemLastStepShowsTheFragmentTableAndTheBrokenLinks) {
  expect_paraview_arrays_agree("fem");
}
#endif
