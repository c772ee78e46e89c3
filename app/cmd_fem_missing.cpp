// SPDX-License-Identifier: GPL-3.0-or-later
// `ringfrag fem` in a build without deal.II (-DRINGFRAG_FEM=OFF): says so, exit status 2.
#include "app.hpp"

namespace ringfrag::app {

void add_fem_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("fem", "one FEM explosion (not in this build: configured with -DRINGFRAG_FEM=OFF)");
  cmd->allow_extras();
  cmd->callback([] {
    throw ConfigError("fem", "this ringfrag was built without the FEM solver (-DRINGFRAG_FEM=OFF); "
                             "rebuild with -DRINGFRAG_FEM=ON and libdeal.ii-dev installed");
  });
}

}  // namespace ringfrag::app
