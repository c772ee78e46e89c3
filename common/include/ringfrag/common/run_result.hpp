// SPDX-License-Identifier: GPL-3.0-or-later
// What one run of any method hands back (docs/campaigns.md, docs/output.md): a typed summary, the
// fragment analysis, the energy time series and the section timings. Every layer above the solvers
// (the run files, the campaign, the CLI, the tests) reads these structs; JSON exists only at the
// edges (to_json for summary.json and the campaign journal, run_summary_from_json to read them
// back).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ringfrag/common/fragments.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/section_timer.hpp"

namespace ringfrag {

class Hdf5File;

/// Where a run's elastic wave speed v_e came from.
enum class WaveSpeedSource { measured, cache, configured };
const char* to_string(WaveSpeedSource source);

/// A quantity only one method has (e.g. the DEM's beam ω_max, the FEM's number of DoFs), reported
/// under `name` in summary.json; `integer` ones are written as integers.
struct MethodQuantity {
  std::string name;
  double value = 0.0;
  bool integer = false;
};

/// Energies at the end of the run, in the solver's energy unit. `cohesive` (reversible interface
/// energy) exists for the FEM, `dissipated_breaking` (energy of the broken beams) for the DEM.
struct RunEnergies {
  double initial = 0, kinetic = 0, elastic = 0, contact = 0, dissipated = 0;
  std::optional<double> cohesive;
  std::optional<double> dissipated_breaking;
  std::optional<double> dissipated_damping;  ///< by the DEM's beam damping (beam.damping)
  double balance_error = 0;                  ///< |E_end − E_initial| / E_initial [1]
};

/// Machine-dependent figures: they change from one machine, thread count or sitting to the next,
/// never a result (a campaign keeps them out of its records).
struct RunPerformance {
  double wall_time_s = 0;
  int threads = 0;  ///< OpenMP threads of the run (0: not applicable)
  int ranks = 0;    ///< MPI ranks of the run (0: not applicable)
  /// Throughput in fixed units, e.g. {"polygon_steps_per_s", 7.7e6}.
  std::vector<MethodQuantity> throughput;
};

/// When the links of a run broke (docs/output.md, summary.json `last_break_time`,
/// `late_break_fraction`): breaks after late_break_after R/v_e come after the breakup itself.
struct BreakTiming {
  static constexpr double late_break_after = 2.0;  ///< [R/v_e]
  double last_break_time = -1;     ///< time of the last break [R/v_e]; −1 without a break
  double late_break_fraction = 0;  ///< breaks after late_break_after / all breaks; 0 without one
};

/// BreakTiming from the time each link broke [t] (< 0: intact), with time_unit = R/v_e [t].
BreakTiming break_timing(const std::vector<double>& break_time, double time_unit);

/// The headline numbers of one run, the same fields for every method (docs/output.md).
struct RunSummary {
  std::string method;
  std::size_t n_cells = 0;
  std::size_t n_links = 0;  ///< bonds between cells: DEM beams, FEM cohesive links
  std::size_t n_links_broken = 0;
  double strain_rate = 0;             ///< ε̇ [1/t]
  double strain_rate_normalized = 0;  ///< ε̇R/v_e [1]
  std::string load_profile;           ///< "uniform" or "homogeneous"
  double wave_speed = 0;              ///< v_e [l0/t]
  WaveSpeedSource wave_speed_source = WaveSpeedSource::configured;
  double dt = 0;         ///< time step [t]
  double omega_max = 0;  ///< highest angular frequency the step is bounded by [1/t]
  std::uint64_t n_steps = 0;
  double t_end = 0;                   ///< [t]
  double t_end_normalized = 0;        ///< [R/v_e]
  std::string end_reason;             ///< "quiet" or "t_max" (RunSchedule)
  std::optional<BreakTiming> breaks;  ///< set by methods that record each link's break time
  RunEnergies energy;
  FragmentSummary fragments;
  std::vector<MethodQuantity> details;  ///< the method's own numbers
  RunPerformance performance;

  /// The method and its network of cells and links.
  void set_network(std::string method_name, std::size_t cells, std::size_t links,
                   std::size_t links_broken);
};

/// One energy sampled over a run: "kinetic", "elastic", "contact", "dissipated" or "cohesive".
struct EnergySeries {
  std::string name;
  std::vector<double> values;
  bool in_balance = true;  ///< a term of the energy balance (false: already held by another term)
};

/// The energies sampled every run.output_interval and at the end, and the links broken by then.
struct RunTimeSeries {
  std::vector<double> time;
  std::vector<EnergySeries> energies;  ///< in output order, each as long as `time`
  std::vector<std::int64_t> links_broken;
};

/// The energies at the last sample, and the balance error |Σ (terms in the balance) − E₀| / E₀.
RunEnergies final_energies(const RunTimeSeries& series, double initial);

/// Where the wall time of a run went: set-up, the step sections, everything else in the loop.
struct RunTiming {
  double setup_s = 0;
  double loop_s = 0;
  SectionTimes sections;
  std::string scope;  ///< e.g. "1 thread", "rank 0 of 2"
};

/// What a method writes into run.h5 and run.xdmf beyond the shared layout (docs/output.md):
/// its snapshots, its own final-state arrays, its own mesh. Held by the RunResult, called only by
/// write_run_files.
class MethodOutput {
 public:
  virtual ~MethodOutput() = default;
  /// Adds the method's datasets to the open run.h5.
  virtual void write_h5(Hdf5File& file) const = 0;
  /// Writes DIR/run.xdmf and DIR/links.xdmf over the datasets of run.h5 (time series of the
  /// snapshots: the method's cells, the links between cells with their state).
  virtual void write_xdmf(const std::string& dir, const RingMesh& mesh) const = 0;
};

/// One run of any method.
struct RunResult {
  RunSummary summary;
  std::shared_ptr<const RingMesh> mesh;
  FragmentAnalysis fragments;
  /// Final cell kinematics [l0], [l0/t], and the intact-link mask, as handed to the fragments.
  std::vector<Vec2> cell_position, cell_velocity;
  std::vector<std::uint8_t> link_intact;
  RunTimeSeries time_series;
  RunTiming timing;
  /// Null when the run was asked not to keep its outputs (campaigns).
  std::shared_ptr<const MethodOutput> method_output;
};

/// summary.json (docs/output.md): every field, the method's details at the top level; without
/// the machine-dependent performance figures when `with_performance` is false (campaign records).
nlohmann::json to_json(const RunSummary& summary, bool with_performance = true);
/// Back from to_json. Reads the key names of stores written before the links were named alike
/// for both methods (the DEM's n_beams, n_beams_broken). The fragment summary is not read (it is
/// rebuilt from the fragment list by whoever holds one); throws std::runtime_error on a missing
/// key.
RunSummary run_summary_from_json(const nlohmann::json& json);

/// The timing table at the end of a run (stdout): each section with its share of the loop,
/// set-up, the rest of the loop, the writing of the files, the throughput.
void print_timing_table(const RunResult& result, double output_seconds);

}  // namespace ringfrag
