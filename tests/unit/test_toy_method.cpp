// SPDX-License-Identifier: GPL-3.0-or-later
// A third method added through the registry, as docs/architecture.md ("How to add … a new
// method") says: a free-flight method (every cell keeps its initial velocity, no link breaks)
// defined in this file alone — its physics (FreeFlight, a few lines), its adaptor to the shared
// run driver (FreeFlightStepper: the RunStepper interface) and its Method — runs a campaign
// through the unchanged campaign layer, and a single run writes its run files.
#include <gtest/gtest.h>

#include <filesystem>

#include "ringfrag/app/program_parameters.hpp"
#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/method.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/run_files.hpp"
#include "ringfrag/compare/campaign_store.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_method.hpp"
#include "support/ringfrag_cli.hpp"

using namespace ringfrag;

namespace {

// --- the physics: cells in free flight ------------------------------------------------------

struct FreeFlight {
  std::vector<Vec2> x, v;
  std::vector<double> mass;
  double t = 0, dt = 0;
  std::uint64_t steps = 0;
  void set_radial_velocity_uniform(double speed) {
    for (std::size_t c = 0; c < x.size(); ++c) v[c] = (speed / norm(x[c])) * x[c];
  }
  void set_radial_velocity_homogeneous(double rate) {
    for (std::size_t c = 0; c < x.size(); ++c) v[c] = rate * x[c];
  }
  void step() {
    for (std::size_t c = 0; c < x.size(); ++c) x[c] = x[c] + dt * v[c];
    t += dt, ++steps;
  }
  double kinetic_energy() const {
    double k = 0;
    for (std::size_t c = 0; c < x.size(); ++c) k += 0.5 * mass[c] * dot(v[c], v[c]);
    return k;
  }
};

// --- the method: its parameters, its adaptor to the run driver, its run ---------------------

struct FreeFlightParameters {
  double wave_speed = 1.0, dt = 0.05;
  template <class Binder>
  void bind(Binder& b) {
    b.real("free_flight.wave_speed", wave_speed, "l0/t", "the wave speed the rate is scaled by",
           Range{0.0, {}, true, false});
    b.real("free_flight.dt", dt, "t", "time step", Range{0.0, {}, true, false});
  }
};

class FreeFlightStepper : public RunStepper {
 public:
  FreeFlightStepper(FreeFlight& model, RunTimeSeries& series) : model_(model), series_(series) {
    series_.energies = {{"kinetic", {}, true}};
  }
  void step() override { model_.step(); }
  double time() const override { return model_.t; }
  std::uint64_t n_steps() const override { return model_.steps; }
  double last_break_time() const override { return -1; }
  void sample() override {
    series_.time.push_back(model_.t);
    series_.energies[0].values.push_back(model_.kinetic_energy());
    series_.links_broken.push_back(0);
  }
  double last_sample_time() const override { return series_.time.back(); }
  void snapshot(std::size_t) override {}
  void archive(StateArchive archive) override {
    archive.field("t", model_.t);
    archive_time_series(archive.group("time_series"), series_);
  }

 private:
  FreeFlight& model_;
  RunTimeSeries& series_;
};

RunResult run_free_flight(const Config& config, const RunControl& control) {
  const auto p = read_parameters<FreeFlightParameters>(config);
  RunResult result;
  result.mesh =
      std::make_shared<const RingMesh>(build_ring_mesh(MeshParameters::from_config(config)));
  const RingMesh& mesh = *result.mesh;
  FreeFlight model{mesh.centroid, std::vector<Vec2>(mesh.n_cells()), mesh.area, 0, p.dt, 0};
  const RunLoading loading(config, mesh.outer_radius, p.wave_speed);
  RunSchedule schedule(config, loading.time_unit);
  loading.apply(model);
  const double e_initial = model.kinetic_energy();
  FreeFlightStepper stepper(model, result.time_series);
  const LoopOutcome outcome = run_time_loop(stepper, schedule, control);

  result.cell_position = model.x, result.cell_velocity = model.v;
  result.link_intact.assign(mesh.n_links(), 1);
  result.fragments = identify_fragments(mesh, model.mass, result.link_intact, &result.cell_position,
                                        &result.cell_velocity);
  RunSummary& s = result.summary;
  s.set_network("free_flight", mesh.n_cells(), mesh.n_links(), 0);
  s.wave_speed = p.wave_speed;
  s.dt = p.dt;
  loading.describe(s, model.steps, model.t, outcome.end_reason);
  s.energy = final_energies(result.time_series, e_initial);
  s.fragments = result.fragments.summary;
  result.timing.loop_s = outcome.loop_seconds;
  return result;
}

Method free_flight_method() {
  Method m;
  m.name = "free_flight";
  m.description = "every cell keeps its initial velocity; no link breaks";
  m.declare_parameters = [](ParameterRegistry& r) { declare_parameters<FreeFlightParameters>(r); };
  m.run = run_free_flight;
  m.scale_time_step = scale_parameter("free_flight.dt");
  return m;
}

}  // namespace

TEST(ToyMethod, AFreeFlightMethodRunsACampaignAndWritesItsRunFiles) {
  MethodRegistry methods;
  methods.add(dem::dem_method());
  methods.add(free_flight_method());
  const ParameterRegistry parameters = app::program_parameters(methods);
  const Config config =
      load_config(parameters, std::nullopt,
                  {"sweep.method=free_flight", "ring.R=10", "sweep.thicknesses=[0.3]",
                   "sweep.strain_rates=[0.05,2]", "sweep.realizations=2", "sweep.workers=1",
                   "run.t_max=2", "run.t_min=0"});
  const std::string dir = ringfrag::testing::scratch_dir("toy_method", "campaign");
  std::filesystem::remove_all(dir);
  const compare::SweepOutcome outcome =
      compare::run_sweep(config, dir, methods, compare::SweepOptions{});
  EXPECT_EQ(outcome.runs_this_session, 4u);
  EXPECT_EQ(outcome.runs_failed, 0u);
  const auto runs = compare::read_store(dir + "/store.h5").finished;
  ASSERT_EQ(runs.size(), 4u);
  for (const auto& [id, record] : runs) {
    EXPECT_EQ(record.summary.method, "free_flight");
    // Nothing breaks: the quiet rule ends the run run.quiet_time = 1 R/v_e after the start
    // (run.t_min = 0), at the first step after it (dt = 0.05 t = 0.005 R/v_e here).
    EXPECT_EQ(record.summary.end_reason, "quiet") << "run " << id;
    EXPECT_GE(record.summary.t_end_normalized, 1.0);
    EXPECT_LT(record.summary.t_end_normalized, 1.0 + 0.005 + 1e-9);
    // No force acts: the kinetic energy is the same at every sample, to round-off of the sum.
    EXPECT_NEAR(record.summary.energy.kinetic, record.summary.energy.initial,
                1e-12 * record.summary.energy.initial);
    // No link broke: the ring is one fragment that spans it.
    EXPECT_EQ(record.summary.fragments.total, 1u);
    EXPECT_EQ(record.summary.fragments.spanning, 1u);
  }

  // One run with its files, as `ringfrag <method>` writes them (no method output: none kept).
  const std::string run_dir = ringfrag::testing::scratch_dir("toy_method", "run");
  std::filesystem::remove_all(run_dir);
  std::filesystem::create_directories(run_dir);
  const RunResult result = run_free_flight(config, RunControl{});
  write_run_files(run_dir, config, result, methods.output_files());
  EXPECT_TRUE(std::filesystem::exists(run_dir + "/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(run_dir + "/run.h5"));
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(run_dir);
}
