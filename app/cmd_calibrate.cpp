// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag calibrate`: measures the reference method's material and derives the target's
// parameters (compare/calibration.hpp); writes DIR/calibration.json and DIR/calibration.md and
// puts the result into the cache that `fem.calibration = dem` reads.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>

#include "app.hpp"
#include "ringfrag/common/output_dir.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/compare/calibration.hpp"

namespace ringfrag::app {

namespace {

std::string cell(const Measured& m, const char* format) {
  return fmt::format(fmt::runtime(std::string(format) + " ± " + format), m.mean, m.error);
}

std::string markdown(const compare::Calibration& c, const MaterialProbe& probe) {
  const auto& ref = c.reference_material;
  const auto& before = c.target_before;
  const auto& after = c.target_after;
  std::string md = fmt::format(
      "# Calibration of the {} to the {}\n\n"
      "Every value is the mean ± standard error over the probe's strips (the same lattices for "
      "both methods). E, ν: static uniaxial stress on {} strips {} × {} l0; M: uniaxial strain; "
      "v_e: each method's own wave probe; strength and fracture energy: {} strips {} × {} l0 "
      "pulled apart at ε̇ = {:.3g} /t.\n\n"
      "| quantity | {} | {} as configured | {} calibrated | calibrated / {} |\n"
      "|---|---|---|---|---|\n",
      c.target, c.reference, probe.samples, probe.aspect * probe.width, probe.width,
      probe.pull_samples, probe.pull_aspect * probe.pull_width, probe.pull_width, ref.strength.rate,
      c.reference, c.target, c.target, c.reference);
  const auto row = [&](const char* name, const Measured& r, const Measured* b, const Measured& a,
                       const char* f) {
    md += fmt::format("| {} | {} | {} | {} | {:.4f} |\n", name, cell(r, f),
                      b ? cell(*b, f) : std::string("—"), cell(a, f),
                      r.mean != 0 ? a.mean / r.mean : 0.0);
  };
  row("Young's modulus E [E]", ref.elastic.young, &before.elastic.young, after.elastic.young,
      "{:.5g}");
  row("Poisson's ratio ν", ref.elastic.poisson, &before.elastic.poisson, after.elastic.poisson,
      "{:.4f}");
  row("uniaxial-strain modulus M [E]", ref.elastic.strain_modulus, &before.elastic.strain_modulus,
      after.elastic.strain_modulus, "{:.5g}");
  row("density [ρ]", ref.elastic.density, &before.elastic.density, after.elastic.density, "{:.5g}");
  md +=
      fmt::format("| wave speed v_e [l0/t] | {:.5g} | {:.5g} | {:.5g} | {:.4f} |\n", ref.wave_speed,
                  before.wave_speed, after.wave_speed, after.wave_speed / ref.wave_speed);
  row("strength [E]", ref.strength.strength, nullptr, after.strength.strength, "{:.4g}");
  row("fracture energy [E l0]", ref.strength.fracture_energy, nullptr,
      after.strength.fracture_energy, "{:.4g}");
  row("strain at the peak", ref.strength.peak_strain, nullptr, after.strength.peak_strain,
      "{:.4g}");
  md += fmt::format(
      "\nDerived parameters of the {} ({} elastic and {} strength iterations, "
      "tolerance {:g}):\n\n| key | configured | calibrated |\n|---|---|---|\n",
      c.target, c.elastic_iterations, c.strength_iterations, c.tolerance);
  for (const auto& p : c.parameters)
    md += fmt::format("| `{}` | {:.6g} | {:.6g} |\n", p.key, p.before, p.value);
  if (c.dynamic.measured()) {
    const compare::DynamicCalibration& d = c.dynamic;
    md += fmt::format(
        "\n## The dynamic material\n\n{} strips pulled at each rate with each method's run "
        "dissipation on; the {} from its static calibration, then fitted ({} iterations) so that "
        "the mean over the rates of ln({} / {}) vanishes for strength and fracture energy.\n\n"
        "| ε̇L/v_e | ε̇ [1/t] | strength {} | static {} | dynamic {} | fracture energy {} | "
        "static {} | dynamic {} |\n|---|---|---|---|---|---|---|---|\n",
        probe.pull_samples, c.target, d.iterations, c.target, c.reference, c.reference, c.target,
        c.target, c.reference, c.target, c.target);
    for (std::size_t k = 0; k < d.pull_rates.size(); ++k)
      md += fmt::format("| {:g} | {:.3g} | {} | {} | {} | {} | {} | {} |\n", d.pull_rates[k],
                        d.reference[k].rate, cell(d.reference[k].strength, "{:.4g}"),
                        cell(d.target_static[k].strength, "{:.4g}"),
                        cell(d.target_dynamic[k].strength, "{:.4g}"),
                        cell(d.reference[k].fracture_energy, "{:.4g}"),
                        cell(d.target_static[k].fracture_energy, "{:.4g}"),
                        cell(d.target_dynamic[k].fracture_energy, "{:.4g}"));
    md += "\n| key | static | dynamic |\n|---|---|---|\n";
    for (const auto& p : d.parameters)
      md += fmt::format("| `{}` | {:.6g} | {:.6g} |\n", p.key, p.before, p.value);
    md += "\n`calibration.material` chooses which material `fem.calibration` applies.\n";
  }
  md += fmt::format(
      "\nConvergence of the {}'s static moduli with the strip width:\n\n"
      "| width [l0] | E | ν | M |\n|---|---|---|---|\n",
      c.reference);
  for (const auto& w : ref.elastic.convergence)
    md += fmt::format("| {:g} | {} | {} | {} |\n", w.width, cell(w.young, "{:.5g}"),
                      cell(w.poisson, "{:.4f}"), cell(w.strain_modulus, "{:.5g}"));
  md += fmt::format("\nUse it: `--set fem.calibration={}` (read from the cache). {:.0f} s.\n",
                    c.reference, c.seconds);
  return md;
}

}  // namespace

void print_calibration_line(const std::string& line) {
  if (world_rank() == 0) fmt::print(stderr, "calibrate: {}\n", line);
}

Config calibrated_config(const Method& method, const Config& config, Communicator communicator,
                         const std::vector<std::string>& overrides) {
  bool from_cache = false;
  Config out = compare::apply_calibration(config, methods(), method, communicator,
                                          print_calibration_line, &from_cache);
  const std::string& key = method.material_keys.calibration;
  if (key.empty() || !config.registry().find(key) || config.string(key) == "none") return out;
  std::vector<std::string> set;
  for (const std::string& k : method.material_keys.calibrated())
    set.push_back(fmt::format("{}={}", k, out.value_text(k)));
  print_calibration_line(
      fmt::format("{} calibrated to {} ({}): {}", method.name, config.string(key),
                  from_cache ? "from the cache" : "measured now", fmt::join(set, ", ")));
  // What the command line sets explicitly stays set (over a calibrated value too), in its order;
  // each key it changed from the calibrated value said once, with its final value.
  const Config calibrated = out;
  std::vector<std::string> given;
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = o.substr(0, eq);
    out.set_from_string(k, o.substr(eq + 1));
    if (std::find(given.begin(), given.end(), k) == given.end()) given.push_back(k);
  }
  for (const std::string& k : given)
    if (out.value_text(k) != calibrated.value_text(k))
      print_calibration_line(
          fmt::format("{} = {} as given on the command line", k, out.value_text(k)));
  return out;
}

void add_calibrate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "calibrate",
      "measure the DEM lattice as a material and derive the FEM parameters of the same "
      "material (calibration.json; cached for fem.calibration=dem)");
  auto options = std::make_shared<RunOptions>();
  add_run_options(*cmd, *options, "out/calibration");
  auto reference = std::make_shared<std::string>("dem");
  auto target = std::make_shared<std::string>("fem");
  cmd->add_option("--reference", *reference, "the method whose material is measured")
      ->capture_default_str();
  cmd->add_option("--target", *target, "the method whose parameters are derived")
      ->capture_default_str();
  cmd->callback([options, reference, target] {
    // Before the campaign's threads: its FEM runs and the probes' solves need MPI
    // (common/mpi_process.hpp).
    ensure_mpi();
    const Config config = options->load();
    const Method& ref = methods().find(*reference, "--reference");
    const Method& tgt = methods().find(*target, "--target");
    // Refused before the measurement, not after it.
    DirectoryLock lock;
    on_rank0_agreed([&] { lock = claim_output_dir(options->output_dir, OutputKind::calibration); });
    const compare::Calibration c =
        compare::calibrate(config, ref, tgt, Communicator::world, print_calibration_line);
    const nlohmann::json document = compare::to_json(c);
    store_cached_document("calibration.json", c.cache_key, document);
    if (world_rank() != 0) return;
    OutputStage stage(options->output_dir, {"config.toml", "calibration.json", "calibration.md"});
    const Provenance provenance = current_provenance();
    write_text_file(stage.path() + "/config.toml",
                    provenance_toml_header(provenance) + config.to_toml(true));
    nlohmann::json written = document;
    written["provenance"] = provenance_json(provenance);
    write_json_file(stage.path() + "/calibration.json", written);
    write_text_file(stage.path() + "/calibration.md",
                    markdown(c, compare::material_probe_from_config(config)));
    stage.publish();
    const auto& a = document["agreement"];
    fmt::print(
        "ringfrag calibrate: {} to {}: E {:+.2f} %, nu {:+.4f}, v_e {:+.2f} %, strength {:+.2f} "
        "%, fracture energy {:+.2f} % after calibration; {:.0f} s; results in {}\n",
        c.target, c.reference, 100 * a["young_modulus"].get<double>(),
        a["poisson_ratio"].get<double>(), 100 * a["wave_speed"].get<double>(),
        100 * a["strength"].get<double>(), 100 * a["fracture_energy"].get<double>(), c.seconds,
        options->output_dir);
  });
}

}  // namespace ringfrag::app
