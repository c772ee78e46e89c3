// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/fem/fem_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "ringfrag/common/hdf5_file.hpp"
#include "ringfrag/common/mesh_io.hpp"
#include "ringfrag/common/output_dir.hpp"

namespace ringfrag::fem {

void declare_fem_parameters(ParameterRegistry& r) {
  declare_fem_model_parameters(r);
  r.declare_real("fem.wave_speed", 0.0, "l0/t",
                 "elastic wave speed v_e; 0 = measured on a strip (cached)",
                 Range{0.0, {}, false, false});
}

namespace {

using Clock = std::chrono::steady_clock;

struct TimeSeries {
  std::vector<double> time, kinetic, elastic, cohesive, contact, dissipated;
  std::vector<std::int64_t> broken;
};

/// XDMF for the FEM layout: per time step a spatial collection of the triangles (nodal
/// displacement and velocity, cell id per triangle) and of the interfaces (polylines through
/// the cohesive points, nodal damage).
void write_fem_xdmf(const std::string& path, const std::string& h5, const FemMesh& m, std::size_t n_segments,
                    const std::vector<std::pair<std::string, double>>& steps) {
  std::ostringstream x;
  const std::size_t nn = m.n_nodes(), nt = m.n_triangles(), np = m.points.size();
  const auto item = [&](const std::string& dims, const std::string& type, const std::string& dataset) {
    return fmt::format("<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"8\" Format=\"HDF\">{}:{}</DataItem>",
                       dims, type, h5, dataset);
  };
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n"
    << "  <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& [group, time] : steps) {
    x << fmt::format("   <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n", group)
      << fmt::format("    <Time Value=\"{:.9g}\"/>\n", time);
    x << "    <Grid Name=\"bulk\" GridType=\"Uniform\">\n"
      << fmt::format("     <Topology TopologyType=\"Triangle\" NumberOfElements=\"{}\">{}</Topology>\n", nt,
                     item(fmt::format("{} 3", nt), "Int", "/fem/triangles"))
      << fmt::format("     <Geometry GeometryType=\"XY\">{}</Geometry>\n",
                     item(fmt::format("{} 2", nn), "Float", group + "/position"))
      << fmt::format("     <Attribute Name=\"displacement\" AttributeType=\"Vector\" Center=\"Node\">{}</Attribute>\n",
                     item(fmt::format("{} 3", nn), "Float", group + "/displacement"))
      << fmt::format("     <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">{}</Attribute>\n",
                     item(fmt::format("{} 3", nn), "Float", group + "/velocity"))
      << fmt::format("     <Attribute Name=\"cell_id\" AttributeType=\"Scalar\" Center=\"Cell\">{}</Attribute>\n",
                     item(fmt::format("{}", nt), "Int", "/fem/triangle_cell"))
      << "    </Grid>\n";
    x << "    <Grid Name=\"interfaces\" GridType=\"Uniform\">\n"
      << fmt::format("     <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"{}\">{}</Topology>\n",
                     n_segments, item(fmt::format("{} 2", n_segments), "Int", "/fem/interfaces/segments"))
      << fmt::format("     <Geometry GeometryType=\"XY\">{}</Geometry>\n",
                     item(fmt::format("{} 2", np), "Float", group + "/interface_position"))
      << fmt::format("     <Attribute Name=\"damage\" AttributeType=\"Scalar\" Center=\"Node\">{}</Attribute>\n",
                     item(fmt::format("{}", np), "Float", group + "/damage"))
      << "    </Grid>\n   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_file(path, x.str());
}

}  // namespace

nlohmann::json run_fem(const Config& config, const std::string& out_dir, const FemRunOptions& options,
                       MPI_Comm comm) {
  const auto wall_start = Clock::now();
  int rank = 0, n_ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &n_ranks);
  const bool root = rank == 0;
  const MeshParameters mesh_parameters = MeshParameters::from_config(config);
  const FemParameters parameters = fem_parameters_from_config(config);
  const double rate_normalized = config.real("load.strain_rate");
  const bool homogeneous = config.string("load.profile") == "homogeneous";
  const bool write = options.write_files;

  if (write)
    run_on_root(comm, [&] {
      prepare_output_dir(out_dir);
      write_text_file(out_dir + "/config.toml", config.to_toml(true));
    });

  const RingMesh mesh = build_ring_mesh(mesh_parameters);
  double wave_speed = config.real("fem.wave_speed");
  const bool wave_speed_measured = wave_speed == 0.0;
  int cached = 0;
  if (wave_speed_measured) {
    run_on_root(comm, [&] {
      bool from_cache = false;
      wave_speed = cached_fem_wave_speed(parameters, mesh_parameters, &from_cache);
      cached = from_cache;
    });
    MPI_Bcast(&wave_speed, 1, MPI_DOUBLE, 0, comm);
    MPI_Bcast(&cached, 1, MPI_INT, 0, comm);
  }

  const double R = mesh.outer_radius;
  const double time_unit = R / wave_speed;
  const double strain_rate = rate_normalized * wave_speed / R;
  RunSchedule schedule(config, time_unit);

  const auto setup_start = Clock::now();
  FemModel model(mesh, parameters, comm);
  if (homogeneous) model.set_radial_velocity_homogeneous(strain_rate);
  else model.set_radial_velocity_uniform(strain_rate * R);
  const double setup_seconds = std::chrono::duration<double>(Clock::now() - setup_start).count();
  const double e_initial = model.kinetic_energy();
  const FemMesh& fm = model.fem_mesh();

  // Interface polylines for ParaView: consecutive cohesive points of each link.
  std::vector<std::int64_t> segments;
  for (std::size_t l = 0; l + 1 < fm.link_point_offset.size(); ++l)
    for (std::size_t k = fm.link_point_offset[l]; k + 1 < fm.link_point_offset[l + 1]; ++k)
      segments.insert(segments.end(), {static_cast<std::int64_t>(k), static_cast<std::int64_t>(k + 1)});

  std::unique_ptr<AtomicFile> h5_file;
  std::unique_ptr<Hdf5File> h5;
  if (write && root) {
    h5_file = std::make_unique<AtomicFile>(out_dir + "/run.h5");
    h5 = std::make_unique<Hdf5File>(h5_file->temporary_path(), Hdf5File::Mode::create);
    write_mesh(*h5, "/mesh", mesh);
    std::vector<double> nodes;
    for (std::size_t n = 0; n < fm.n_nodes(); ++n) nodes.insert(nodes.end(), {fm.node_x[n], fm.node_y[n]});
    h5->write("/fem/nodes", nodes, 2);
    h5->write("/fem/node_cell", std::vector<std::int64_t>(fm.node_cell.begin(), fm.node_cell.end()));
    h5->write("/fem/triangles", std::vector<std::int64_t>(fm.triangle_nodes.begin(), fm.triangle_nodes.end()), 3);
    h5->write("/fem/triangle_cell", std::vector<std::int64_t>(fm.triangle_cell.begin(), fm.triangle_cell.end()));
    std::vector<std::int64_t> pair_nodes, link;
    std::vector<double> weight;
    for (const CohesivePoint& p : fm.points) {
      pair_nodes.insert(pair_nodes.end(), {p.node_a, p.node_b});
      link.push_back(p.link);
      weight.push_back(p.weight);
    }
    h5->write("/fem/interfaces/nodes", pair_nodes, 2);
    h5->write("/fem/interfaces/link", link);
    h5->write("/fem/interfaces/weight", weight);
    h5->write("/fem/interfaces/segments", segments, 2);
  }

  std::vector<std::pair<std::string, double>> snapshot_groups;
  auto write_snapshot = [&](std::size_t k) {
    std::vector<double> u, v;
    model.gather_nodal_state(u, v);
    const std::vector<double> damage = model.point_damage();
    if (!h5) return;
    const std::size_t nn = fm.n_nodes();
    std::vector<double> position(2 * nn), u3(3 * nn, 0.0), v3(3 * nn, 0.0), ip(2 * fm.points.size());
    for (std::size_t n = 0; n < nn; ++n) {
      position[2 * n] = fm.node_x[n] + u[2 * n];
      position[2 * n + 1] = fm.node_y[n] + u[2 * n + 1];
      u3[3 * n] = u[2 * n], u3[3 * n + 1] = u[2 * n + 1];
      v3[3 * n] = v[2 * n], v3[3 * n + 1] = v[2 * n + 1];
    }
    for (std::size_t i = 0; i < fm.points.size(); ++i) {
      const auto a = static_cast<std::size_t>(fm.points[i].node_a), b = static_cast<std::size_t>(fm.points[i].node_b);
      ip[2 * i] = 0.5 * (position[2 * a] + position[2 * b]);
      ip[2 * i + 1] = 0.5 * (position[2 * a + 1] + position[2 * b + 1]);
    }
    const std::string g = fmt::format("/snapshots/{:04d}", k);
    h5->write(g + "/position", position, 2);
    h5->write(g + "/displacement", u3, 3);
    h5->write(g + "/velocity", v3, 3);
    h5->write(g + "/interface_position", ip, 2);
    h5->write(g + "/damage", damage);
    h5->set_attribute(g, "time", model.time());
    snapshot_groups.emplace_back(g, model.time());
  };

  TimeSeries series;
  auto sample = [&] {
    const double kin = model.kinetic_energy(), el = model.elastic_energy();
    const double coh = model.cohesive_reversible_energy(), con = model.contact_energy();
    const double dis = model.dissipated_energy();
    series.time.push_back(model.time());
    series.kinetic.push_back(kin);
    series.elastic.push_back(el);
    series.cohesive.push_back(coh);
    series.contact.push_back(con);
    series.dissipated.push_back(dis);
    series.broken.push_back(static_cast<std::int64_t>(model.n_links_broken()));
    const long bad = model.first_non_finite_node();
    const double total = kin + el + coh + dis;
    // No external work after t = 0: the total energy cannot grow; a large excess is a blow-up.
    if (bad >= 0 || !(total <= 1.5 * e_initial + 1e-300)) {
      const auto [speed, node] = model.fastest_node();
      throw InstabilityError(fmt::format(
          "instability at step {} (t = {:.6g}): {}; fastest node {} (cell {}) at speed {:.4g}; reduce fem.dt_safety",
          model.n_steps(), model.time(),
          bad >= 0 ? fmt::format("non-finite state at node {}", bad)
                   : fmt::format("total energy {:.4g} exceeds the initial {:.4g}", total, e_initial),
          node, node >= 0 ? fm.node_cell[static_cast<std::size_t>(node)] : -1, speed));
    }
  };

  sample();
  // The initial state is always written (so that run.xdmf opens even with run.snapshots = 0),
  // as by the DEM; it counts as the first of run.snapshots.
  write_snapshot(0);
  ProgressLine progress(root && options.progress);
  const auto loop_start = Clock::now();
  std::string end_reason;
  while (true) {
    model.step();
    const double t = model.time();
    if (!model.state_finite()) {
      const long bad = model.first_non_finite_node();
      const auto [speed, fastest] = model.fastest_node();
      const long node = bad >= 0 ? bad : fastest;
      throw InstabilityError(fmt::format(
          "instability at step {} (t = {:.6g}): {} at node {} (cell {}); reduce fem.dt_safety", model.n_steps(), t,
          bad >= 0 ? std::string("non-finite state") : fmt::format("overflowing speed {:.3g}", speed), node,
          node >= 0 ? fm.node_cell[static_cast<std::size_t>(node)] : -1));
    }
    if (options.stop_requested && (model.n_steps() & 31) == 0) {
      int stop = *options.stop_requested ? 1 : 0;
      MPI_Allreduce(MPI_IN_PLACE, &stop, 1, MPI_INT, MPI_MAX, comm);
      if (stop)
        throw RunInterrupted(fmt::format("interrupted at step {} (t = {:.3f} R/v_e); no results written",
                                         model.n_steps(), t / time_unit));
    }
    if (schedule.sample_due(t)) sample();
    if (schedule.snapshot_due(t)) write_snapshot(schedule.next_snapshot());
    end_reason = schedule.end_reason(t, model.last_break_time());
    if (!end_reason.empty()) break;
    if (progress.due(model.n_steps()))
      progress.show(model.n_steps(), t, schedule, model.last_break_time(),
                    fmt::format("broken {}/{} links", model.n_links_broken(), model.n_links()));
  }
  progress.finish();
  const double loop_seconds = std::chrono::duration<double>(Clock::now() - loop_start).count();
  if (series.time.back() < model.time()) sample();
  if (schedule.final_snapshot_due()) write_snapshot(schedule.next_snapshot());

  // Fragments from the shared module, in the final state.
  const auto output_start = Clock::now();
  std::vector<double> cell_mass;
  std::vector<Vec2> position, velocity;
  model.cell_kinematics(cell_mass, position, velocity);
  const std::vector<std::uint8_t> intact = model.link_intact();
  const FragmentAnalysis fragments = identify_fragments(mesh, cell_mass, intact, &position, &velocity);
  std::vector<double> u_final, v_final;
  model.gather_nodal_state(u_final, v_final);
  const std::vector<double> damage = model.point_damage();

  const double e_kin = series.kinetic.back(), e_el = series.elastic.back(), e_coh = series.cohesive.back();
  const double e_con = series.contact.back(), e_dis = series.dissipated.back();
  const double balance_error = std::abs(e_kin + e_el + e_coh + e_dis - e_initial) / e_initial;
  const double steps = static_cast<double>(model.n_steps());
  const auto& times = model.section_times();

  nlohmann::json summary = {
      {"method", "fem"},
      {"n_cells", mesh.n_cells()},
      {"n_links", model.n_links()},
      {"n_links_broken", model.n_links_broken()},
      {"n_dofs", model.n_dofs()},
      {"n_elements", model.n_elements()},
      {"n_interface_points", fm.points.size()},
      {"n_point_links", static_cast<std::size_t>(std::count_if(fm.points.begin(), fm.points.end(),
                                                               [](const CohesivePoint& q) { return q.normal_sign == 0.0; }))},
      {"elements_per_edge", parameters.elements_per_edge},
      {"ranks", n_ranks},
      {"strain_rate", strain_rate},
      {"strain_rate_normalized", rate_normalized},
      {"load_profile", homogeneous ? "homogeneous" : "uniform"},
      {"wave_speed", wave_speed},
      {"wave_speed_source", wave_speed_measured ? (cached ? "cache" : "measured") : "configured"},
      {"dt", model.dt()},
      {"omega_max", model.omega_max()},
      {"n_steps", model.n_steps()},
      {"t_end", model.time()},
      {"t_end_normalized", model.time() / time_unit},
      {"end_reason", end_reason},
      {"dof_steps_per_s", static_cast<double>(model.n_dofs()) * steps / loop_seconds},
      {"energy",
       {{"initial", e_initial},
        {"kinetic", e_kin},
        {"elastic", e_el},
        {"cohesive", e_coh},
        {"contact", e_con},
        {"dissipated", e_dis},
        {"balance_error", balance_error}}},
  };
  const nlohmann::json fragment_json = to_json(fragments.summary);
  for (const auto& [key, value] : fragment_json.items()) summary[key] = value;

  if (write && root) {
    write_fragment_table(*h5, fragments);
    std::vector<double> pos, vel;
    for (std::size_t c = 0; c < mesh.n_cells(); ++c) {
      pos.insert(pos.end(), {position[c].x, position[c].y});
      vel.insert(vel.end(), {velocity[c].x, velocity[c].y});
    }
    h5->write("/final/position", pos, 2);
    h5->write("/final/velocity", vel, 2);
    h5->write("/final/link_intact", intact);
    h5->write("/final/node_displacement", u_final, 2);
    h5->write("/final/node_velocity", v_final, 2);
    h5->write("/final/damage", damage);
    h5->write("/time_series/time", series.time);
    h5->write("/time_series/kinetic", series.kinetic);
    h5->write("/time_series/elastic", series.elastic);
    h5->write("/time_series/cohesive", series.cohesive);
    h5->write("/time_series/contact", series.contact);
    h5->write("/time_series/dissipated", series.dissipated);
    h5->write("/time_series/broken_links", series.broken);
    h5->set_attribute("/", "method", std::string("fem"));
    h5->set_attribute("/", "summary", summary.dump());
    h5->close();
    h5_file->commit();

    write_fem_xdmf(out_dir + "/run.xdmf", "run.h5", fm, segments.size() / 2, snapshot_groups);
    XdmfGrid final_grid;
    final_grid.name = "fragments";
    final_grid.time = model.time();
    final_grid.attributes = {{"fragment", "/fragments/cell_fragment", 1, true, true},
                             {"cell_id", "/mesh/cells/id", 1, true, true}};
    write_xdmf(out_dir + "/fragments.xdmf", "run.h5", mesh, "/mesh", {final_grid});
    const auto& s = fragments.summary;
    draw_fragments_png(out_dir + "/fragments.png", mesh, fragments,
                       fmt::format("FEM  R = {} l0, dR/R = {}, rate {} (normalised): {} fragments, {} spanning, {} powder",
                                   R, mesh_parameters.thickness, rate_normalized, s.total, s.spanning, s.powder));
  }
  const double output_seconds = std::chrono::duration<double>(Clock::now() - output_start).count();
  summary["wall_time_s"] = std::chrono::duration<double>(Clock::now() - wall_start).count();
  MPI_Bcast(summary["wall_time_s"].get_ptr<double*>(), 1, MPI_DOUBLE, 0, comm);
  if (write && root) write_json_file(out_dir + "/summary.json", summary);
  if (options.fragments_out) *options.fragments_out = fragments;

  if (root && options.timing_table) {
    const double accounted = times.total();
    const double other = std::max(0.0, loop_seconds - accounted);
    std::printf("\n  section          time [s]      %%   (rank 0 of %d)\n", n_ranks);
    std::printf("  %-15s %9.3f\n", "setup", setup_seconds);
    for (std::size_t k = 0; k < times.size(); ++k)
      std::printf("  %-15s %9.3f  %5.1f\n", times.name(k).c_str(), times.seconds(k),
                  100 * times.seconds(k) / loop_seconds);
    std::printf("  %-15s %9.3f  %5.1f\n", "observe/other", other, 100 * other / loop_seconds);
    std::printf("  %-15s %9.3f\n", "output", output_seconds);
    std::printf("  %.3g DoF-steps/s on %d rank(s)\n\n", summary["dof_steps_per_s"].get<double>(), n_ranks);
  }
  return summary;
}

}  // namespace ringfrag::fem
