// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag config [FILE] [--set k=v ...] [--defaults]`: prints the resolved (or default)
// configuration as a documented TOML file.
#include <iostream>

#include "app.hpp"
#include "ringfrag/common/provenance.hpp"

namespace ringfrag::app {

void add_config_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("config", "print the configuration as documented TOML");
  auto options = std::make_shared<RunOptions>();
  auto defaults = std::make_shared<bool>(false);
  auto* file = cmd->add_option("file", options->input_file, "TOML input file to resolve");
  auto* set =
      cmd->add_option("--set", options->overrides, "override one parameter: --set key=value");
  // The defaults are what no file or --set changed: asking for both is refused (it used to print
  // the defaults and drop the --set without a word).
  cmd->add_flag("--defaults", *defaults,
                "print every parameter with its default and doc (no FILE, no --set)")
      ->excludes(file)
      ->excludes(set);
  cmd->callback([options, defaults] {
    const Config config = *defaults ? Config(registry()) : options->load();
    std::cout << provenance_toml_header(current_provenance())
              << "# ringfrag configuration: every parameter, its unit, range and "
              << (*defaults ? "default" : "resolved value") << "\n"
              << config.to_toml(true);
  });
}

}  // namespace ringfrag::app
