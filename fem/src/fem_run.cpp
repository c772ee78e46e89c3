// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/fem/fem_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/mesh_io.hpp"
#include "ringfrag/common/output_dir.hpp"

namespace ringfrag::fem {

namespace {

using Clock = std::chrono::steady_clock;

/// The sizes of the FEM layout in run.h5.
struct FemLayout {
  std::size_t n_nodes = 0, n_triangles = 0, n_points = 0, n_segments = 0, n_links = 0;
};

/// XDMF for the FEM layout, a time series each: run.xdmf, the triangles (nodal displacement and
/// velocity; cell id and the final fragments per triangle); links.xdmf, one line per mesh link,
/// from its first to its last cohesive point, with its state; interfaces.xdmf, polylines through
/// the cohesive points with their damage. Three files rather than one spatial collection per
/// step: ParaView's default XDMF reader (Xdmf3) merges a spatial collection into one multipiece
/// dataset, which it cannot colour by an array that only one of the grids has.
void write_fem_xdmf(const std::string& dir, const std::string& h5, const FemLayout& n,
                    const std::vector<std::pair<std::string, double>>& steps, double time_unit) {
  std::ostringstream x;
  const auto item = [&](const std::string& dims, const std::string& type,
                        const std::string& dataset) {
    return fmt::format(
        "<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"8\" "
        "Format=\"HDF\">{}:{}</DataItem>",
        dims, type, h5, dataset);
  };
  const std::string unit = fmt::format("t; R/v_e = {:.9g} t", time_unit);
  std::vector<XdmfLineStep> link_steps, interface_steps;
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n "
       "<Domain>\n"
    << xdmf_time_unit(unit, 2)
    << "  <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& [group, time] : steps) {
    const double t_normalized = time / time_unit;
    x << fmt::format("   <Grid Name=\"{}\" GridType=\"Uniform\">\n", group)
      << fmt::format("    <Time Value=\"{:.9g}\"/>\n", time)
      << fmt::format(
             "     <Topology TopologyType=\"Triangle\" NumberOfElements=\"{}\">{}</Topology>\n",
             n.n_triangles, item(fmt::format("{} 3", n.n_triangles), "Int", "/fem/triangles"))
      << fmt::format("     <Geometry GeometryType=\"XY\">{}</Geometry>\n",
                     item(fmt::format("{} 2", n.n_nodes), "Float", group + "/position"));
    // The final fragments on every step, as for the DEM (docs/output.md).
    const std::vector<XdmfAttribute> bulk = {
        {"displacement", group + "/displacement", 3, false, false},
        {"velocity", group + "/velocity", 3, false, false},
        {"cell_id", "/fem/triangle_cell", 1, true, true},
        {"fragment", "/fem/fragments/triangle_fragment", 1, true, true},
        {"fragment_type", "/fem/fragments/triangle_type", 1, true, true},
        {"powder", "/fem/fragments/triangle_powder", 1, true, true}};
    for (const XdmfAttribute& a : bulk)
      x << xdmf_attribute(h5, a, a.on_cells ? n.n_triangles : n.n_nodes, 5);
    x << xdmf_normalized_time(t_normalized, 5) << "   </Grid>\n";
    XdmfLines interfaces;
    interfaces.name = "interfaces";
    interfaces.geometry_dataset = group + "/interface_position";
    interfaces.n_points = n.n_points;
    interfaces.topology_dataset = "/fem/interfaces/segments";
    interfaces.n_lines = n.n_segments;
    interfaces.attributes = {{"damage", group + "/damage", 1, false, false}};
    interface_steps.push_back({time, t_normalized, interfaces});
    XdmfLineStep links{time, t_normalized, interfaces};
    links.lines.name = "links";
    links.lines.topology_dataset = "/fem/interfaces/link_ends";
    links.lines.n_lines = n.n_links;
    links.lines.attributes = {{"intact", group + "/link_intact", 1, true, true},
                              {"damage", group + "/link_damage", 1, true, false}};
    link_steps.push_back(links);
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_file(dir + "/run.xdmf", x.str());
  write_lines_xdmf(dir + "/links.xdmf", h5, link_steps, unit);
  write_lines_xdmf(dir + "/interfaces.xdmf", h5, interface_steps, unit);
}

/// One state of the nodes and interfaces for run.h5 / run.xdmf.
struct FemSnapshot {
  double time = 0;
  std::vector<double> position, displacement, velocity, interface_position, damage;
  std::vector<std::uint8_t> link_intact;  ///< per mesh link: 1 while not broken
  std::vector<double> link_damage;        ///< per mesh link: the largest damage of its points

  /// Every array of a snapshot, listed once with its name, units and columns: run.h5 writes
  /// them and a checkpoint keeps them (`S` is FemSnapshot or const FemSnapshot).
  template <class S, class F>
  static void for_each_array(S& s, F&& f) {
    f("position", s.position, "l0", 2);
    f("displacement", s.displacement, "l0", 3);
    f("velocity", s.velocity, "l0/t", 3);
    f("interface_position", s.interface_position, "l0", 2);
    f("damage", s.damage, "1", 1);
    f("link_intact", s.link_intact, "1", 1);
    f("link_damage", s.link_damage, "1", 1);
  }
};

/// The FEM's part of the run files (rank 0): its triangle mesh and interfaces, the snapshots,
/// the final nodal state and damage.
class FemOutput : public MethodOutput, public SnapshotSeries<FemSnapshot> {
 public:
  std::vector<double> nodes;
  std::vector<std::int64_t> node_cell, triangles, triangle_cell, pair_nodes, point_link, segments;
  std::vector<std::int64_t> link_ends;  ///< first and last cohesive point of every link
  std::vector<double> point_weight;
  /// The final fragments per triangle (of the triangle's cell), for run.xdmf.
  CellFragmentFields triangle_fragments;
  std::vector<double> final_displacement, final_velocity, final_damage;

  void write_h5(Hdf5File& h5) const override {
    h5.write("/fem/nodes", nodes, "l0", 2);
    h5.write("/fem/node_cell", node_cell, "1");
    h5.write("/fem/triangles", triangles, "1", 3);
    h5.write("/fem/triangle_cell", triangle_cell, "1");
    h5.write("/fem/interfaces/nodes", pair_nodes, "1", 2);
    h5.write("/fem/interfaces/link", point_link, "1");
    h5.write("/fem/interfaces/weight", point_weight, "l0");
    h5.write("/fem/interfaces/segments", segments, "1", 2);
    h5.write("/fem/interfaces/link_ends", link_ends, "1", 2);
    h5.write("/fem/fragments/triangle_fragment", triangle_fragments.fragment, "1");
    h5.write("/fem/fragments/triangle_type", triangle_fragments.type, "1");
    h5.write("/fem/fragments/triangle_powder", triangle_fragments.powder, "1");
    write_snapshots(h5);
    h5.write("/final/node_displacement", final_displacement, "l0", 2);
    h5.write("/final/node_velocity", final_velocity, "l0/t", 2);
    h5.write("/final/damage", final_damage, "1");
  }

  void write_xdmf(const std::string& dir, const RingMesh&) const override {
    std::vector<std::pair<std::string, double>> steps;
    for (std::size_t k = 0; k < snapshots.size(); ++k)
      steps.emplace_back(group(k), snapshots[k].time);
    write_fem_xdmf(
        dir, "run.h5",
        {n_nodes, n_triangles, point_weight.size(), segments.size() / 2, link_ends.size() / 2},
        steps, time_unit);
  }

  /// The per-triangle copy of the final fragments (after the run).
  void set_fragments(const FragmentAnalysis& fragments) {
    const CellFragmentFields cells = cell_fragment_fields(fragments);
    triangle_fragments = {};
    for (const std::int64_t c : triangle_cell) {
      const auto i = static_cast<std::size_t>(c);
      triangle_fragments.fragment.push_back(cells.fragment[i]);
      triangle_fragments.type.push_back(cells.type[i]);
      triangle_fragments.powder.push_back(cells.powder[i]);
    }
  }

  std::size_t n_nodes = 0, n_triangles = 0;
};

/// The FEM model as the shared time loop drives it (run_output.hpp: run_time_loop). Collective:
/// every rank steps, samples and snapshots alike; only rank 0 keeps the snapshots.
class FemStepper : public RunStepper {
 public:
  FemStepper(FemModel& model, MPI_Comm comm, bool root, RunSummary& summary, RunTimeSeries& series,
             FemOutput* output, double e_initial)
      : model_(model),
        fm_(model.fem_mesh()),
        comm_(comm),
        root_(root),
        summary_(summary),
        series_(series),
        output_(output),
        e_initial_(e_initial) {
    // E₀ = K + U + I + D, I the reversible interface energy, which holds the contact penalty's.
    series_.energies = {{"kinetic", {}, true},
                        {"elastic", {}, true},
                        {"cohesive", {}, true},
                        {"contact", {}, false},
                        {"dissipated", {}, true}};
  }

  void step() override {
    model_.step();
    if (model_.state_finite()) return;
    if (model_.element_inverted()) {
      const FemModel::InvertedElement e = model_.first_inverted_element();
      throw InstabilityError(fmt::format(
          "instability at step {} (t = {:.6g}): element {} (cell {}) inverted, J = {:.3g}; {}",
          model_.n_steps(), model_.time(), e.element, e.cell, e.jacobian,
          model_.parameters().elastic.law == BulkLaw::neo_hookean
              ? "reduce fem.dt_safety (an inversion at the same time with a smaller step is the "
                "motion itself collapsing the element, not the step)"
              : "reduce fem.dt_safety or use fem.bulk_law = neo_hookean"));
    }
    const long bad = model_.first_non_finite_node();
    const auto [speed, fastest] = model_.fastest_node();
    const long node = bad >= 0 ? bad : fastest;
    throw InstabilityError(fmt::format(
        "instability at step {} (t = {:.6g}): {} at node {} (cell {}); reduce fem.dt_safety",
        model_.n_steps(), model_.time(),
        bad >= 0 ? std::string("non-finite state") : fmt::format("overflowing speed {:.3g}", speed),
        node, cell_of(node)));
  }
  double time() const override { return model_.time(); }
  std::uint64_t n_steps() const override { return model_.n_steps(); }
  double last_break_time() const override { return model_.last_break_time(); }
  /// Combined over the ranks every 32 steps, so that every rank stops at the same step.
  bool stop_agreed(bool requested) const override {
    if ((model_.n_steps() & 31) != 0) return false;
    int stop = requested ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &stop, 1, MPI_INT, MPI_MAX, comm_);
    return stop != 0;
  }
  /// Combined over the ranks like the stop (called by the loop at the same steps on every rank).
  bool checkpoint_agreed(bool due) const override {
    int any = due ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &any, 1, MPI_INT, MPI_MAX, comm_);
    return any != 0;
  }
  double last_sample_time() const override { return series_.time.back(); }
  std::string progress_detail() const override {
    return fmt::format("broken {}/{} links", model_.n_links_broken(), model_.n_links());
  }

  /// Each rank's model under "rankK/"; the time series (the same on every rank), the wave
  /// speed's source and rank 0's snapshots beside them.
  void archive(StateArchive archive) override {
    model_.archive(archive.group(fmt::format("rank{}", model_.rank())));
    archive_time_series(archive.group("time_series"), series_);
    archive_wave_speed(archive.group("run"), summary_);
    if (output_ && root_) output_->archive_snapshots(archive);
  }

  /// The ranks' parts gathered into rank 0's state, which writes the one checkpoint file
  /// (collective).
  bool collect_state(RunState& state) const override {
    const int n_ranks = model_.n_ranks();
    if (n_ranks == 1) return true;
    const std::vector<char> bytes =
        root_ ? std::vector<char>{} : state.part(fmt::format("rank{}", model_.rank())).pack();
    if (bytes.size() > static_cast<std::size_t>(INT_MAX))
      throw std::runtime_error("a rank's checkpoint state exceeds 2 GiB: use more ranks");
    const int size = static_cast<int>(bytes.size());
    std::vector<int> sizes(root_ ? n_ranks : 0), offsets(root_ ? n_ranks : 0);
    MPI_Gather(&size, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, comm_);
    std::size_t total = 0;
    for (int r = 0; r < static_cast<int>(sizes.size()); ++r) {
      if (total > static_cast<std::size_t>(INT_MAX))
        throw std::runtime_error("the checkpoint state exceeds 2 GiB on rank 0");
      offsets[r] = static_cast<int>(total);
      total += static_cast<std::size_t>(sizes[r]);
    }
    std::vector<char> all(total);
    MPI_Gatherv(bytes.data(), size, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0,
                comm_);
    if (!root_) return false;
    for (int r = 1; r < n_ranks; ++r) {
      const auto first = all.begin() + offsets[r];
      state.merge(fmt::format("rank{}", r),
                  RunState::unpack(std::vector<char>(first, first + sizes[r])));
    }
    return true;
  }

  void sample() override {
    const double kin = model_.kinetic_energy(), el = model_.elastic_energy();
    const double coh = model_.cohesive_reversible_energy(), con = model_.contact_energy();
    const double dis = model_.dissipated_energy();
    series_.time.push_back(model_.time());
    series_.energies[0].values.push_back(kin);
    series_.energies[1].values.push_back(el);
    series_.energies[2].values.push_back(coh);
    series_.energies[3].values.push_back(con);
    series_.energies[4].values.push_back(dis);
    series_.links_broken.push_back(static_cast<std::int64_t>(model_.n_links_broken()));
    const long bad = model_.first_non_finite_node();
    const double total = kin + el + coh + dis;
    // No external work after t = 0: the total energy cannot grow; a large excess is a blow-up.
    if (bad >= 0 || energy_blew_up(total, e_initial_)) {
      const auto [speed, node] = model_.fastest_node();
      throw InstabilityError(fmt::format(
          "instability at step {} (t = {:.6g}): {}; fastest node {} (cell {}) at speed {:.4g}; "
          "reduce fem.dt_safety",
          model_.n_steps(), model_.time(),
          bad >= 0
              ? fmt::format("non-finite state at node {}", bad)
              : fmt::format("total energy {:.4g} exceeds the initial {:.4g}", total, e_initial_),
          node, cell_of(node), speed));
    }
  }

  void snapshot(std::size_t) override {
    if (!output_) return;  // the same on every rank: nothing collective is skipped on one only
    std::vector<double> u, v;
    model_.gather_nodal_state(u, v);
    std::vector<double> damage = model_.point_damage();
    std::vector<std::uint8_t> link_intact = model_.link_intact();
    if (!root_) return;
    const std::size_t nn = fm_.n_nodes();
    FemSnapshot s;
    s.time = model_.time();
    s.position.resize(2 * nn);
    s.displacement.assign(3 * nn, 0.0);
    s.velocity.assign(3 * nn, 0.0);
    s.interface_position.resize(2 * fm_.points.size());
    for (std::size_t n = 0; n < nn; ++n) {
      s.position[2 * n] = fm_.node_x[n] + u[2 * n];
      s.position[2 * n + 1] = fm_.node_y[n] + u[2 * n + 1];
      s.displacement[3 * n] = u[2 * n], s.displacement[3 * n + 1] = u[2 * n + 1];
      s.velocity[3 * n] = v[2 * n], s.velocity[3 * n + 1] = v[2 * n + 1];
    }
    for (std::size_t i = 0; i < fm_.points.size(); ++i) {
      const auto a = static_cast<std::size_t>(fm_.points[i].node_a),
                 b = static_cast<std::size_t>(fm_.points[i].node_b);
      s.interface_position[2 * i] = 0.5 * (s.position[2 * a] + s.position[2 * b]);
      s.interface_position[2 * i + 1] = 0.5 * (s.position[2 * a + 1] + s.position[2 * b + 1]);
    }
    s.link_damage.assign(fm_.link_point_offset.size() - 1, 0.0);
    for (std::size_t l = 0; l < s.link_damage.size(); ++l)
      for (std::size_t k = fm_.link_point_offset[l]; k < fm_.link_point_offset[l + 1]; ++k)
        s.link_damage[l] = std::max(s.link_damage[l], damage[k]);
    s.damage = std::move(damage);
    s.link_intact = std::move(link_intact);
    output_->snapshots.push_back(std::move(s));
  }

 private:
  long cell_of(long node) const {
    return node >= 0 ? fm_.node_cell[static_cast<std::size_t>(node)] : -1;
  }

  FemModel& model_;
  const FemMesh& fm_;
  MPI_Comm comm_;
  bool root_;  ///< rank 0 of comm_: keeps the snapshots
  RunSummary& summary_;
  RunTimeSeries& series_;
  FemOutput* output_;
  double e_initial_;
};

/// The static part of the FEM run files: nodes, triangles, interface points and the polylines
/// through consecutive cohesive points of each link (for ParaView).
void describe_fem_mesh(const FemMesh& fm, FemOutput& out) {
  for (std::size_t n = 0; n < fm.n_nodes(); ++n)
    out.nodes.insert(out.nodes.end(), {fm.node_x[n], fm.node_y[n]});
  out.node_cell.assign(fm.node_cell.begin(), fm.node_cell.end());
  out.triangles.assign(fm.triangle_nodes.begin(), fm.triangle_nodes.end());
  out.triangle_cell.assign(fm.triangle_cell.begin(), fm.triangle_cell.end());
  for (const CohesivePoint& p : fm.points) {
    out.pair_nodes.insert(out.pair_nodes.end(), {p.node_a, p.node_b});
    out.point_link.push_back(p.link);
    out.point_weight.push_back(p.weight);
  }
  for (std::size_t l = 0; l + 1 < fm.link_point_offset.size(); ++l) {
    for (std::size_t k = fm.link_point_offset[l]; k + 1 < fm.link_point_offset[l + 1]; ++k)
      out.segments.insert(out.segments.end(),
                          {static_cast<std::int64_t>(k), static_cast<std::int64_t>(k + 1)});
    // The link as one line; a point link (one point) as a line of length zero.
    out.link_ends.insert(out.link_ends.end(),
                         {static_cast<std::int64_t>(fm.link_point_offset[l]),
                          static_cast<std::int64_t>(fm.link_point_offset[l + 1]) - 1});
  }
  out.n_nodes = fm.n_nodes();
  out.n_triangles = fm.n_triangles();
}

}  // namespace

RunResult run_fem(const Config& config, const RunControl& control) {
  const auto wall_start = Clock::now();
  const MPI_Comm comm = control.communicator == Communicator::self ? MPI_COMM_SELF : MPI_COMM_WORLD;
  int rank = 0, n_ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &n_ranks);
  const bool root = rank == 0;
  const MeshParameters mesh_parameters = MeshParameters::from_config(config);
  const FemParameters parameters = fem_parameters_from_config(config);

  RunResult result;
  RunSummary& summary = result.summary;
  result.mesh = std::make_shared<const RingMesh>(build_ring_mesh(mesh_parameters));
  const RingMesh& mesh = *result.mesh;
  summary.wave_speed = read_parameters<FemRunParameters>(config).wave_speed;
  if (summary.wave_speed == 0.0) {
    int cached = 0;
    run_on_root(comm, [&] {
      bool from_cache = false;
      summary.wave_speed = cached_fem_wave_speed(parameters, mesh_parameters, &from_cache);
      cached = from_cache;
    });
    MPI_Bcast(&summary.wave_speed, 1, MPI_DOUBLE, 0, comm);
    MPI_Bcast(&cached, 1, MPI_INT, 0, comm);
    summary.wave_speed_source = cached ? WaveSpeedSource::cache : WaveSpeedSource::measured;
  }

  const RunLoading loading(config, mesh.outer_radius, summary.wave_speed);
  RunSchedule schedule(config, loading.time_unit);

  const auto setup_start = Clock::now();
  FemModel model(mesh, parameters, comm);
  loading.apply(model);
  result.timing.setup_s = std::chrono::duration<double>(Clock::now() - setup_start).count();
  const double e_initial = model.kinetic_energy();
  const FemMesh& fm = model.fem_mesh();

  std::shared_ptr<FemOutput> output =
      control.keep_outputs ? std::make_shared<FemOutput>() : nullptr;
  if (output && root) {
    describe_fem_mesh(fm, *output);
    output->time_unit = loading.time_unit;
  }
  FemStepper stepper(model, comm, root, summary, result.time_series, output.get(), e_initial);
  RunControl loop_control = control;
  loop_control.show_progress_here = root;
  const LoopOutcome outcome = run_time_loop(stepper, schedule, loop_control);

  // Fragments from the shared module, in the final state.
  std::vector<double> cell_mass;
  model.cell_kinematics(cell_mass, result.cell_position, result.cell_velocity);
  result.link_intact = model.link_intact();
  result.fragments = identify_fragments(mesh, cell_mass, result.link_intact, &result.cell_position,
                                        &result.cell_velocity);
  if (output) {
    model.gather_nodal_state(output->final_displacement, output->final_velocity);
    output->final_damage = model.point_damage();
    if (root) output->set_fragments(result.fragments);
  }

  summary.set_network("fem", mesh.n_cells(), model.n_links(), model.n_links_broken());
  loading.describe(summary, model.n_steps(), model.time(), outcome.end_reason);
  summary.dt = model.dt();
  summary.omega_max = model.omega_max();
  summary.energy = final_energies(result.time_series, e_initial);
  summary.fragments = result.fragments.summary;
  const auto n_point_links =
      std::count_if(fm.points.begin(), fm.points.end(),
                    [](const CohesivePoint& q) { return q.normal_sign == 0.0; });
  summary.details = {
      {"n_dofs", static_cast<double>(model.n_dofs()), true},
      {"n_elements", static_cast<double>(model.n_elements()), true},
      {"n_interface_points", static_cast<double>(fm.points.size()), true},
      {"n_point_links", static_cast<double>(n_point_links), true},
      {"elements_per_edge", static_cast<double>(parameters.elements_per_edge), true}};
  const double steps = static_cast<double>(model.n_steps());
  summary.performance.ranks = n_ranks;
  summary.performance.throughput = {
      {"dof_steps_per_s", static_cast<double>(model.n_dofs()) * steps / outcome.loop_seconds,
       false}};

  result.timing.loop_s = outcome.loop_seconds;
  result.timing.sections = model.section_times();
  result.timing.scope = fmt::format("rank 0 of {}", n_ranks);
  result.method_output = root ? output : nullptr;
  summary.performance.wall_time_s =
      std::chrono::duration<double>(Clock::now() - wall_start).count();
  // Every rank reports rank 0's wall time, so that the summaries agree.
  MPI_Bcast(&summary.performance.wall_time_s, 1, MPI_DOUBLE, 0, comm);
  return result;
}

}  // namespace ringfrag::fem
