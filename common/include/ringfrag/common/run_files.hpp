// SPDX-License-Identifier: GPL-3.0-or-later
// The files of one run, for any method (docs/output.md): config.toml when the run starts;
// run.h5, run.xdmf, fragments.xdmf, fragments.png and summary.json from its RunResult when it has
// ended. Simulation never writes files; this is the one place that does.
#pragma once

#include <string>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/run_result.hpp"

namespace ringfrag {

/// Creates DIR (ConfigError("--out", …) if impossible) and writes the resolved configuration to
/// DIR/config.toml, before the run starts.
void begin_run_files(const std::string& dir, const Config& config);

/// Writes run.h5 (atomically: under its final name only when complete), run.xdmf, fragments.xdmf,
/// fragments.png and, last, summary.json (its wall time including this writing). Returns the
/// seconds the writing took.
double write_run_files(const std::string& dir, const Config& config, const RunResult& result);

}  // namespace ringfrag
