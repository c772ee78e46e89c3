// SPDX-License-Identifier: GPL-3.0-or-later
// sweep.keep_states: realisation 0 at the chosen rates keeps its final state in
// DIR/states/t<ti>_r<ri>.h5, whose cells and fragments agree with the journal's record; the key is
// not part of the campaign's identity; a resumed sweep runs a finished run again for a missing
// state, journalling nothing; a rate off the grid is refused. The FEM's states through the
// executable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/polygon.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"
#include "support/ringfrag_cli.hpp"

using namespace ringfrag;

namespace {

// ΔR/R = 0.3, rates 0.05 and 2, two realisations: run_id = rate_index · 2 + realization.
const std::vector<std::string> kGrid = {"ring.R=10",
                                        "sweep.thicknesses=[0.3]",
                                        "sweep.strain_rates=[0.05,2]",
                                        "sweep.realizations=2",
                                        "run.t_max=3",
                                        "run.t_min=0",
                                        "sweep.workers=1"};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct Dem {
  MethodRegistry methods;
  ParameterRegistry parameters;
  Dem()
      : methods([] {
          MethodRegistry r;
          r.add(dem::dem_method());
          return r;
        }()),
        parameters(ringfrag::app::program_parameters(methods)) {}
  Config config(const std::vector<std::string>& settings) const {
    return load_config(parameters, std::nullopt, settings);
  }
};

std::size_t journal_lines(const std::string& dir) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".jsonl") continue;
    std::ifstream in(e.path());
    for (std::string line; std::getline(in, line);) ++n;
  }
  return n;
}

/// Checks the state file of `record` against it: the fragments are the record's, every cell
/// belongs to one of them, powder grains are single cells, and each fragment's mass is its
/// cells' polygon area times the one areal density of the ring (uniform material), to within
/// `mass_tolerance` relative to the fragment's mass (when given).
void expect_state_of(const std::string& path, const compare::RunRecord& record,
                     const std::string& method, std::optional<double> mass_tolerance) {
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  Hdf5File h5(path, Hdf5File::Mode::read);
  const std::vector<double> vertices = h5.read_doubles("/cells/vertices");
  const std::vector<std::int64_t> offsets = h5.read_integers("/cells/offsets");
  const std::vector<std::int64_t> fragment = h5.read_integers("/cells/fragment");
  const std::vector<double> mass = h5.read_doubles("/fragments/mass");
  const std::vector<std::int64_t> type = h5.read_integers("/fragments/type");
  const std::vector<std::int64_t> powder = h5.read_integers("/fragments/powder");
  const std::size_t n_cells = fragment.size(), n_fragments = mass.size();
  ASSERT_EQ(offsets.size(), n_cells + 1);
  EXPECT_EQ(offsets.front(), 0);
  ASSERT_EQ(static_cast<std::size_t>(offsets.back()) * 2, vertices.size());
  EXPECT_EQ(mass, record.fragment_mass);
  ASSERT_EQ(type.size(), n_fragments);
  ASSERT_EQ(powder.size(), n_fragments);
  for (std::size_t f = 0; f < n_fragments; ++f) {
    EXPECT_EQ(type[f], record.fragment_type[f]) << "fragment " << f;
    EXPECT_EQ(powder[f], record.fragment_powder[f]) << "fragment " << f;
  }
  // Cells per fragment and their area.
  std::vector<std::size_t> cells(n_fragments, 0);
  std::vector<double> area(n_fragments, 0.0);
  double total_area = 0, total_mass = 0;
  for (std::size_t c = 0; c < n_cells; ++c) {
    ASSERT_GE(fragment[c], 0);
    ASSERT_LT(static_cast<std::size_t>(fragment[c]), n_fragments);
    std::vector<Vec2> polygon;
    for (auto v = offsets[c]; v < offsets[c + 1]; ++v)
      polygon.push_back({vertices[2 * static_cast<std::size_t>(v)],
                         vertices[2 * static_cast<std::size_t>(v) + 1]});
    const double a = polygon_moments(polygon.data(), polygon.size()).area;
    const auto f = static_cast<std::size_t>(fragment[c]);
    ++cells[f];
    area[f] += a;
    total_area += a;
  }
  for (const double m : mass) total_mass += m;
  const double density = total_mass / total_area;
  for (std::size_t f = 0; f < n_fragments; ++f) {
    EXPECT_GE(cells[f], 1u) << "fragment " << f << " has no cell";
    EXPECT_EQ(powder[f] == 1, cells[f] == 1) << "fragment " << f;
    if (mass_tolerance) {
      EXPECT_NEAR(mass[f], density * area[f], *mass_tolerance * mass[f]) << "fragment " << f;
    }
  }
  EXPECT_NEAR(h5.read_number_attribute("/", "mean_cell_mass"),
              total_mass / static_cast<double>(n_cells), 1e-12 * total_mass);
  EXPECT_EQ(h5.read_number_attribute("/", "thickness"), record.point.thickness);
  EXPECT_EQ(h5.read_number_attribute("/", "strain_rate"), record.point.rate);
  EXPECT_EQ(h5.read_number_attribute("/", "seed"), static_cast<double>(record.point.seed));
  EXPECT_EQ(h5.read_number_attribute("/", "realization"), 0.0);
  EXPECT_EQ(h5.read_string_attribute("/", "method"), method);
}

// The DEM's cell mass is ρ × the polygon's area: equal up to round-off.
constexpr double kDemMassTolerance = 1e-9;
// The FEM's cell mass is the lumped mass of gmsh's triangulation of the cell, whose area differs
// from the polygon's by up to a few per cent (4 % seen at R = 8): no mass check there, only
// the fragments' cells.
constexpr std::optional<double> kFemMassTolerance = std::nullopt;

}  // namespace

TEST(KeptStates, ARateOffTheGridIsRefused) {
  const Dem dem;
  try {
    compare::SweepPlan::from_config(dem.config(with(kGrid, {"sweep.keep_states=[0.07]"})));
    FAIL() << "a rate off the grid was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "sweep.keep_states");
    EXPECT_NE(std::string(e.what()).find("0.07"), std::string::npos) << e.what();
  }
  // On the grid (written with other digits too), and no part of the identity.
  const compare::SweepPlan plan =
      compare::SweepPlan::from_config(dem.config(with(kGrid, {"sweep.keep_states=[2.0,0.050]"})));
  EXPECT_EQ(plan.kept_rate_indices, (std::vector<std::size_t>{0, 1}));
  const compare::CampaignIdentity identity = compare::campaign_identity(
      dem.config(with(kGrid, {"sweep.keep_states=[2]"})), dem.methods.find("dem"));
  for (const auto& [key, value] : identity) EXPECT_NE(key, "sweep.keep_states");
}

TEST(KeptStates, RealisationZeroKeepsItsStateAndAResumeRestoresAMissingOne) {
  const Dem dem;
  const std::string dir = ringfrag::testing::scratch_dir("kept_states", "dem");
  compare::run_sweep(dem.config(with(kGrid, {"sweep.keep_states=[2]"})), dir, dem.methods, {});
  const compare::SweepPlan plan = compare::SweepPlan::from_config(dem.config(kGrid));
  const compare::CampaignRuns runs = compare::read_journals(dir, plan).runs;
  ASSERT_EQ(runs.finished.size(), 4u);
  // Only realisation 0 at the rate 2 (rate index 1: run 2).
  std::vector<std::string> kept;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/states"))
    kept.push_back(e.path().filename().string());
  EXPECT_EQ(kept, std::vector<std::string>{"t0_r1.h5"});
  const std::string state = dir + "/states/t0_r1.h5";
  expect_state_of(state, runs.finished.at(2), "dem", kDemMassTolerance);
  EXPECT_GE(runs.finished.at(2).fragment_mass.size(), 2u) << "the fast run should break";

  // Resumed with one more kept rate and the state of the first removed: both runs again, for
  // their states alone (the journals gain no line), and the states agree with the records.
  std::filesystem::remove(state);
  const std::size_t lines = journal_lines(dir);
  const compare::SweepOutcome again = compare::run_sweep(
      dem.config(with(kGrid, {"sweep.keep_states=[0.05,2]"})), dir, dem.methods, {});
  EXPECT_EQ(journal_lines(dir), lines);
  EXPECT_EQ(again.runs_failed, 0u);
  expect_state_of(state, runs.finished.at(2), "dem", kDemMassTolerance);
  expect_state_of(dir + "/states/t0_r0.h5", runs.finished.at(0), "dem", kDemMassTolerance);
  std::filesystem::remove_all(dir);
}

TEST(KeptStates, TheFemKeepsItsStatePerCellOfTheSharedMesh) {
#ifndef RINGFRAG_HAVE_FEM
  GTEST_SKIP() << "built without the FEM";
#else
  const std::string dir = ringfrag::testing::scratch_dir("kept_states", "fem");
  const ringfrag::testing::CliResult r = ringfrag::testing::run_ringfrag_captured(
      "sweep --set sweep.method=fem --set ring.R=8 --set 'sweep.thicknesses=[0.3]' "
      "--set 'sweep.strain_rates=[0.3]' --set sweep.realizations=1 --set sweep.workers=1 "
      "--set 'sweep.keep_states=[0.3]' --out " +
      dir);
  ASSERT_EQ(r.status, 0) << r.output;
  MethodRegistry methods;
  methods.add(dem::dem_method());  // the plan's keys only; the FEM's are not needed to read it
  const ParameterRegistry parameters = ringfrag::app::program_parameters(methods);
  const compare::SweepPlan plan = compare::SweepPlan::from_config(
      load_config(parameters, std::nullopt,
                  {"sweep.thicknesses=[0.3]", "sweep.strain_rates=[0.3]", "sweep.realizations=1"}));
  const compare::CampaignRuns runs = compare::read_journals(dir, plan).runs;
  ASSERT_EQ(runs.finished.size(), 1u);
  expect_state_of(dir + "/states/t0_r0.h5", runs.finished.at(0), "fem", kFemMassTolerance);
  std::filesystem::remove_all(dir);
#endif
}
