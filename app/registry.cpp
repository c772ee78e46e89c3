// SPDX-License-Identifier: GPL-3.0-or-later
#include "app.hpp"
#include "ringfrag/common/parameters.hpp"
#ifdef RINGFRAG_HAVE_FEM
#include "ringfrag/fem/fem_run.hpp"
#endif
#include "ringfrag/compare/sweep.hpp"
#include "ringfrag/dem/dem_run.hpp"

// Temporarily here, moved verbatim from compare/src/analysis.cpp (which no longer includes dem/
// or fem/): the analysis now takes the registry as an argument.
namespace ringfrag::compare {
namespace {

const ParameterRegistry& full_registry() {
  static const ParameterRegistry all = [] {
    ParameterRegistry r;
    declare_mesh_parameters(r);
    declare_run_parameters(r);
    dem::declare_dem_parameters(r);
#ifdef RINGFRAG_HAVE_FEM
    fem::declare_fem_parameters(r);
#endif
    declare_sweep_parameters(r);
    return r;
  }();
  return all;
}

}  // namespace
}  // namespace ringfrag::compare

namespace ringfrag::app {

volatile std::sig_atomic_t stop_requested = 0;

namespace {
extern "C" void request_stop(int) { stop_requested = 1; }
}  // namespace

void install_stop_handlers() {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
}

const ParameterRegistry& registry() { return compare::full_registry(); }

Config RunOptions::load() const {
  return load_config(registry(),
                     input_file.empty() ? std::nullopt : std::optional<std::string>(input_file),
                     overrides);
}

void add_run_options(CLI::App& command, RunOptions& options, const std::string& default_out) {
  command.add_option("file", options.input_file, "TOML input file (omit for the embedded defaults)");
  command.add_option("--set", options.overrides, "override one parameter: --set key=value")
      ->take_all()
      ->allow_extra_args(false);
  options.output_dir = default_out;
  command.add_option("--out", options.output_dir, "output directory")->capture_default_str();
}

}  // namespace ringfrag::app
