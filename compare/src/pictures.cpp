// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/compare/pictures.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/parameter_binding.hpp"
#include "ringfrag/common/parameters.hpp"
#include "ringfrag/common/run_files.hpp"
#include "ringfrag/compare/comparison_parameters.hpp"
#include "ringfrag/compare/sweep_plan.hpp"

namespace ringfrag::compare {

std::vector<PicturePoint> picture_points(const Config& config) {
  const std::string text = ComparisonParameters::from_config(config).pictures;
  std::vector<PicturePoint> points;
  if (text.find_first_not_of(" \t") == std::string::npos) return points;
  const SweepPlan plan = SweepPlan::from_config(config);
  const auto on_grid = [](const std::vector<double>& grid, double v) {
    for (double g : grid)
      if (std::abs(g - v) <= 1e-9 * std::abs(g)) return std::optional<double>(g);
    return std::optional<double>();
  };
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    std::stringstream fields(item);
    std::vector<std::string> parts;
    std::string part;
    while (std::getline(fields, part, ':')) parts.push_back(part);
    const auto bad = [&](const std::string& why) {
      return ConfigError("compare.pictures", fmt::format("'{}': {}", item, why));
    };
    if (parts.size() < 2 || parts.size() > 3)
      throw bad("expected THICKNESS:RATE or THICKNESS:RATE:REALISATION, e.g. \"0.3:0.03\"");
    std::vector<double> numbers;
    for (const std::string& p : parts) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(p, &used);
      } catch (const std::exception&) {
        throw bad("'" + p + "' is not a number");
      }
      if (p.find_first_not_of(" \t", used) != std::string::npos)
        throw bad("'" + p + "' is not a number");
      numbers.push_back(v);
    }
    PicturePoint point;
    const auto t = on_grid(plan.thicknesses, numbers[0]);
    const auto r = on_grid(plan.rates, numbers[1]);
    if (!t) throw bad("the thickness is not one of sweep.thicknesses");
    if (!r) throw bad("the rate is not one of sweep.strain_rates");
    point.thickness = *t;
    point.rate = *r;
    if (numbers.size() == 3) {
      if (numbers[2] < 0 || numbers[2] != std::floor(numbers[2]) ||
          numbers[2] >= static_cast<double>(plan.realizations))
        throw bad(fmt::format("the realisation must be an integer in [0, {})", plan.realizations));
      point.realization = static_cast<std::size_t>(numbers[2]);
    }
    points.push_back(point);
  }
  return points;
}

Config picture_run_config(const Config& arm_configuration, const MethodRegistry& methods,
                          const PicturePoint& point) {
  const Method& method = methods.find(read_parameters<SweepParameters>(arm_configuration).method);
  const Config prepared =
      method.prepare_campaign ? method.prepare_campaign(arm_configuration) : arm_configuration;
  const SweepPlan plan = SweepPlan::from_config(prepared);
  SweepPoint p;
  p.thickness = point.thickness;
  p.rate = point.rate;
  p.realization = point.realization;
  p.seed = plan.base_seed + point.realization;
  Config run = plan.run_config(prepared, p);
  run.set("run.snapshots", RunParameters::from_config(arm_configuration).snapshots);
  return run;
}

ArmRun run_arm_point(const Arm& arm, const Config& run_config, const MethodRegistry& methods,
                     const std::string& dir, bool reuse) {
  ArmRun run;
  run.arm = arm.name;
  run.dir = dir;
  if (reuse && std::filesystem::exists(dir + "/summary.json")) {
    std::ifstream in(dir + "/summary.json");
    run.summary = run_summary_from_json(nlohmann::json::parse(in));
    run.reused = true;
    return run;
  }
  const Method& method = methods.find(arm.method, arm_key(arm.name, "method"));
  const DirectoryLock lock = begin_run_files(dir);
  RunControl control;
  control.keep_outputs = true;
  control.communicator = Communicator::self;
  const RunResult result = method.run(run_config, control);
  write_run_files(dir, run_config, result, methods.output_files());
  run.summary = result.summary;
  run.mean_cell_mass = make_record(SweepPoint{}, result).mean_cell_mass;
  return run;
}

std::vector<ArmRun> run_pictures(const Config& config, const std::vector<Arm>& arms,
                                 const MethodRegistry& methods, const std::string& dir) {
  std::vector<ArmRun> runs;
  for (const PicturePoint& point : picture_points(config))
    for (const Arm& arm : arms) {
      const std::string run_dir = fmt::format("{}/pictures/{}/t{}_rate{}_r{}", dir, arm.name,
                                              point.thickness, point.rate, point.realization);
      // The arm's configuration as its campaign ran it: the calibration, then the arm's set
      // once more (a picture used to show the calibrated values where the set overrode them).
      runs.push_back(run_arm_point(
          arm,
          picture_run_config(arm_run_config(config, arm, methods, Communicator::self, {}), methods,
                             point),
          methods, run_dir, true));
      runs.back().point = point;
    }
  return runs;
}

}  // namespace ringfrag::compare
