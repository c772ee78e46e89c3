// SPDX-License-Identifier: GPL-3.0-or-later
// ringfrag: explosive fragmentation of brittle rings, DEM and FEM on one Voronoi mesh.
// Exit status: 0 success, 2 bad input (one line naming the parameter), 1 any other failure,
// 130 interrupted, 3 `compare --check` found a disagreement.
#include <iostream>

#include "app.hpp"
#include "ringfrag/common/interruption.hpp"
#include "ringfrag/common/provenance.hpp"
#include "ringfrag/common/suggestion.hpp"

int main(int argc, char** argv) try {
  // Before anything else, so that a signal during the start-up is honoured and every thread
  // (MPI's, OpenMP's, the campaign's) inherits the blocked SIGINT / SIGTERM.
  ringfrag::install_interruption_handling();
  const ringfrag::app::MpiSession mpi;
  CLI::App app{
      "ringfrag: explosive fragmentation of brittle rings (DEM and FEM on one Voronoi mesh)"};
  app.set_version_flag("--version", ringfrag::version_text());
  app.require_subcommand(1);
  app.footer(
      "Examples:\n"
      "  ringfrag run --out out/default                      the default DEM explosion\n"
      "  ringfrag dem --set ring.R=60 --set load.strain_rate=0.05 --out out/r60\n"
      "  ringfrag config --defaults                          every parameter, unit, range\n"
      "  ringfrag sweep examples/reference_campaign.toml --out out/reference\n"
      "  ringfrag dem --set ring.R=60 --set load.strain_rate=0.05 --out out/r60 --restart\n"
      "                                                      the same, continued after a stop\n"
      "  ringfrag SUB-COMMAND --help                         the options of one sub-command\n"
      "\n"
      "Exit status: 0 success; 2 bad input (one line naming the parameter); 1 any other\n"
      "failure (one line naming the file, step or key); 130 interrupted (SIGINT, SIGTERM);\n"
      "3 `compare --check` found a disagreement.\n"
      "Documentation: docs/user-guide.md (installed: share/doc/ringfrag).");
  ringfrag::app::add_mesh_command(app);
  ringfrag::app::add_config_command(app);
  ringfrag::app::add_method_commands(app);
  ringfrag::app::add_sweep_commands(app);
  ringfrag::app::add_calibrate_command(app);
  ringfrag::app::add_compare_command(app);
  try {
    // A first word that is no option and no sub-command: name it (CLI11 would only say that a
    // sub-command is required).
    if (argc > 1 && argv[1][0] != '-') {
      const auto known = app.get_subcommands([](const CLI::App*) { return true; });
      std::string names;
      std::vector<std::string> list;
      bool found = false;
      for (const CLI::App* c : known) {
        found = found || c->get_name() == argv[1];
        names += (names.empty() ? "" : ", ") + c->get_name();
        list.push_back(c->get_name());
      }
      if (!found) {
        const std::string hint = ringfrag::closest_name(argv[1], list);
        std::cerr << "ringfrag: error: unknown sub-command '" << argv[1] << "' ("
                  << (hint.empty() ? "" : "did you mean " + hint + "? ") << "one of " << names
                  << "; ringfrag --help)\n";
        return 2;
      }
    }
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "ringfrag: error: " << e.what() << ringfrag::app::option_hint(app)
              << " (ringfrag --help)\n";
    return 2;
  } catch (...) {
    return ringfrag::app::report_failure(std::current_exception());
  }
  return 0;
} catch (const std::exception& e) {
  // What the handlers above do not reach (building the command line, a handler that throws):
  // status 1 as for any other failure, not std::terminate.
  std::cerr << "ringfrag: failed: " << e.what() << "\n";
  return 1;
} catch (...) {
  std::cerr << "ringfrag: failed: an exception of unknown type\n";
  return 1;
}
