// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag compare [FILE] [--set k=v ...] [--check] --out DIR` (also under mpirun): every arm's
// campaign on the same grid (resumable, one directory per arm), each analysed, then the
// comparison (comparison.json, comparison.md, plots) and the pictures of compare.pictures;
// `--check` exits with status 3 and one line per disagreement. The factors of compare.factors run
// as arms of their own after the arms, and attribution.json/.md say what each does. `ringfrag
// compare --point`: one run per arm at the configuration's own point, side by side (point.json,
// point.md).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <iostream>

#include "app.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/compare/arms.hpp"
#include "ringfrag/compare/attribution.hpp"
#include "ringfrag/compare/comparison.hpp"
#include "ringfrag/compare/comparison_output.hpp"
#include "ringfrag/compare/figures.hpp"
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/compare/sweep_plan.hpp"

namespace ringfrag::app {

namespace {

struct CompareOptions {
  RunOptions run;
  bool check = false;
  bool point = false;
};

void run_point_comparison(const Config& config, const std::vector<compare::Arm>& arms,
                          const std::string& dir) {
  // Its point/<arm> directories hold runs, each with its own lock.
  const DirectoryLock lock = claim_output_dir(dir, OutputKind::comparison);
  std::vector<compare::ArmRun> runs;
  for (const compare::Arm& arm : arms) {
    std::cout << fmt::format("ringfrag compare: {} ({}) at dR/R = {}, rate {} ...\n", arm.name,
                             arm.method, MeshParameters::from_config(config).thickness,
                             RunParameters::from_config(config).strain_rate)
              << std::flush;
    const Config run_config =
        compare::arm_run_config(config, arm, methods(), Communicator::self, print_calibration_line);
    runs.push_back(
        compare::run_arm_point(arm, run_config, methods(), dir + "/point/" + arm.name, false));
    const FragmentSummary& f = runs.back().summary.fragments;
    std::cout << fmt::format(
        "ringfrag compare: {}: {} fragments ({} spanning, {} powder), S = "
        "{:.3f}, {} links broken, {:.1f} s\n",
        arm.name, f.total, f.spanning, f.powder, f.S, runs.back().summary.n_links_broken,
        runs.back().summary.performance.wall_time_s);
  }
  compare::write_point_comparison(dir, config, runs);
  std::cout << fmt::format("ringfrag compare: one point, {} arms: {}/point.md, point.json\n",
                           arms.size(), dir);
}

void run_comparison(const CompareOptions& options) {
  const Config config = options.run.load();
  const std::string& dir = options.run.output_dir;
  const std::vector<compare::Arm> arms = compare::comparison_arms(config, methods());
  const compare::ComparisonParameters parameters =
      compare::ComparisonParameters::from_config(config);
  const std::size_t reference = compare::reference_arm(arms, parameters);
  const std::vector<compare::Factor> factors = compare::comparison_factors(config, arms, reference);
  std::vector<compare::Arm> every_arm = arms;  // the arms, then the factor arms
  for (const compare::Factor& f : factors) every_arm.push_back(compare::factor_arm(f, arms));
  if (options.point) {
    if (world_rank() == 0) run_point_comparison(config, every_arm, dir);
    return;
  }
  compare::picture_points(config);  // a bad compare.pictures stops here, before any campaign
  // A ring that cannot be meshed, in any arm at any thickness, before any arm calibrates.
  for (const compare::Arm& arm : every_arm)
    compare::check_sweep_geometry(compare::arm_config(config, arm));
  DirectoryLock lock;  // held by rank 0 until the comparison's products are written
  on_rank0_agreed([&] { lock = compare::begin_comparison(dir, config); });

  // Every arm's campaign, one after the other (each spread over the workers or MPI ranks).
  const bool mpi = compare::launched_under_mpi();
  for (const compare::Arm& arm : every_arm) {
    // A calibrated arm (fem.calibration = dem) takes its material before its campaign; each
    // process calibrates alone, so that the values do not depend on the rank count.
    const Config arm_config =
        compare::arm_run_config(config, arm, methods(), Communicator::self, print_calibration_line);
    compare::SweepOptions sweep_options;
    sweep_options.progress = isatty(fileno(stderr)) != 0;
    const std::string arm_dir = dir + "/" + arm.name;
    if (world_rank() == 0)
      std::cout << fmt::format("ringfrag compare: arm {} ({}) in {}\n", arm.name, arm.method,
                               arm_dir)
                << std::flush;
    if (mpi)
      compare::run_sweep_mpi(arm_config, arm_dir, methods(), sweep_options);
    else
      compare::run_sweep(arm_config, arm_dir, methods(), sweep_options);
  }
  if (world_rank() != 0) return;

  // The arms' results, then the factor arms' (which enter the attribution only).
  std::vector<compare::ArmResults> results, factor_results;
  for (std::size_t k = 0; k < every_arm.size(); ++k) {
    const compare::Arm& arm = every_arm[k];
    auto& into = k < arms.size() ? results : factor_results;
    into.push_back(compare::analyze_arm(arm, dir + "/" + arm.name, registry()));
    const auto& s = into.back().statistics;
    std::cout << fmt::format("ringfrag compare: arm {}: {} of {} runs done{}\n", arm.name,
                             s.runs_finished + s.runs_failed, s.plan.points.size(),
                             s.runs_failed ? fmt::format(", {} failed", s.runs_failed) : "");
  }
  const std::vector<compare::ArmRun> pictures = compare::run_pictures(config, arms, methods(), dir);
  const compare::Comparison comparison = compare::compare_arms(results, reference, parameters);
  compare::write_comparison(dir, comparison, results, pictures);
  if (!factors.empty()) {
    const compare::Attribution attribution =
        compare::attribute(factors, results, factor_results, reference, parameters);
    compare::write_attribution(dir, attribution);
    std::size_t flipped = 0;
    for (const auto& a : attribution.factors) flipped += a.flips.size();
    std::cout << fmt::format(
        "ringfrag compare: attribution of {} factor{} ({} verdict{} flipped): "
        "{}/attribution.md, attribution.json written\n",
        factors.size(), factors.size() == 1 ? "" : "s", flipped, flipped == 1 ? "" : "s", dir);
  }
  const compare::FiguresOutcome figures = compare::draw_figures(dir);
  if (!figures.message.empty()) std::cerr << figures.message << "\n";
  const std::vector<std::string> failing = compare::disagreements(comparison);
  std::cout << fmt::format(
      "ringfrag compare: {} against {}: {} ({} disagreement{}); {}/comparison.md, "
      "comparison.json{} written\n",
      fmt::join(comparison.arms, ", "), comparison.arms[reference],
      compare::verdict_name(comparison.overall), failing.size(), failing.size() == 1 ? "" : "s",
      dir, figures.drawn ? ", plots/*.png and *.pdf" : " (no figures)");
  for (const std::string& line : failing) std::cout << "ringfrag compare: " << line << "\n";
  if (options.check && !failing.empty()) throw ExitStatus(3);
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "compare",
      "compare arms (a method plus overrides) on one campaign grid: boundaries, exponents, "
      "fragment masses, verdicts (resumable; MPI)");
  auto options = std::make_shared<CompareOptions>();
  add_run_options(*cmd, options->run, "out/compare");
  cmd->add_flag("--check", options->check,
                "exit with status 3 when any verdict is \"disagree\" (one line each)");
  cmd->add_flag("--point", options->point,
                "one run per arm at the configuration's ring.thickness, load.strain_rate and "
                "lattice.seed, side by side (no campaign): DIR/point.md");
  cmd->callback([options] {
    // Before the arms' threads: a campaign's FEM runs and the probes' solves need MPI.
    ensure_mpi();
    run_comparison(*options);
  });
}

}  // namespace ringfrag::app
