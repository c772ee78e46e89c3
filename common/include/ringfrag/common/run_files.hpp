// SPDX-License-Identifier: GPL-3.0-or-later
// The files of one run, for any method (docs/output.md): config.toml, run.h5, run.xdmf,
// fragments.xdmf, fragments.png and summary.json from its RunResult, all when it has ended.
// Simulation never writes files; this is the one place that does.
#pragma once

#include <string>

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/directory_lock.hpp"
#include "ringfrag/common/run_result.hpp"

namespace ringfrag {

/// Before the run: creates DIR and claims it for a run (claim_output_dir; ConfigError("--out", …)
/// if impossible, if another process writes DIR or if DIR holds a campaign, a comparison, …).
/// Writes nothing else: a run that fails or is interrupted leaves DIR as it was. Hold the
/// returned lock until write_run_files has returned.
[[nodiscard]] DirectoryLock begin_run_files(const std::string& dir);

/// The files of every run: config.toml, run.h5, fragments.xdmf, fragments.png, summary.json.
const std::vector<std::string>& shared_run_files();

/// Writes config.toml (the resolved configuration), run.h5 (with the method's datasets),
/// the method's XDMF files, fragments.xdmf, fragments.png and summary.json (its wall time
/// including this writing) into a stage and publishes them together into DIR, replacing the
/// previous run's files (OutputStage): DIR changes only if every file was written.
/// `method_files` are the names any method of the program writes (MethodRegistry::output_files):
/// those the previous run left and this one does not write are removed. Returns the seconds the
/// writing took.
double write_run_files(const std::string& dir, const Config& config, const RunResult& result,
                       const std::vector<std::string>& method_files);

}  // namespace ringfrag
