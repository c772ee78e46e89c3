// SPDX-License-Identifier: GPL-3.0-or-later
// ringfrag._native: the jobs of the command line (jobs.hpp) called in-process from Python, with
// their typed results handed back as numpy arrays. python/ringfrag/inprocess.py is the user's
// side (configuration from a dict or TOML, results as the reader's classes); docs/python.md.
//
// The interpreter keeps its own signal handling: no waiting thread is installed. While a job
// runs in the main thread, SIGINT raises the stop flag that runs and campaigns poll (a run then
// stops at its step boundary, a campaign keeps its finished runs), and the job's RunInterrupted
// becomes KeyboardInterrupt. The GIL is released while a job runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <signal.h>

#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "app.hpp"
#include "jobs.hpp"
#include "ringfrag/common/errors.hpp"
#include "ringfrag/common/interruption.hpp"
#include "ringfrag/common/mesh_io.hpp"
#include "ringfrag/common/provenance.hpp"

namespace py = pybind11;

namespace ringfrag::app {

namespace {

/// While it exists (and `active`), SIGINT raises the stop flag instead of Python's handler.
class StopOnSigint {
 public:
  explicit StopOnSigint(bool active) : active_(active) {
    clear_interruption();
    if (!active_) return;
    struct sigaction action {};
    action.sa_handler = [](int signal) { request_interruption(signal); };
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &previous_);
  }
  ~StopOnSigint() {
    if (active_) sigaction(SIGINT, &previous_, nullptr);
  }
  StopOnSigint(const StopOnSigint&) = delete;
  StopOnSigint& operator=(const StopOnSigint&) = delete;

 private:
  bool active_;
  struct sigaction previous_ {};
};

Config load(const std::optional<std::string>& file, const std::vector<std::string>& overrides) {
  return load_config(registry(), file, overrides);
}

py::array_t<double> reals(const std::vector<double>& values) {
  return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
}

template <class T, class Source>
py::array_t<T> integers(const std::vector<Source>& values) {
  py::array_t<T> out(static_cast<py::ssize_t>(values.size()));
  auto view = out.template mutable_unchecked<1>();
  for (std::size_t i = 0; i < values.size(); ++i)
    view(static_cast<py::ssize_t>(i)) = static_cast<T>(values[i]);
  return out;
}

/// (n, 2) from a list of points.
py::array_t<double> points(const std::vector<Vec2>& values) {
  py::array_t<double> out({static_cast<py::ssize_t>(values.size()), py::ssize_t{2}});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < values.size(); ++i) {
    view(static_cast<py::ssize_t>(i), 0) = values[i].x;
    view(static_cast<py::ssize_t>(i), 1) = values[i].y;
  }
  return out;
}

/// The mesh as run.h5's /mesh holds it (docs/output.md).
py::dict mesh_arrays(const RingMesh& mesh) {
  py::dict d;
  d["cell_vertices"] = points(mesh.vertices);
  d["cell_vertex_offset"] = integers<std::int64_t>(mesh.vertex_offset);
  d["cell_area"] = reals(mesh.area);
  d["cell_centroid"] = points(mesh.centroid);
  d["on_inner_surface"] = integers<bool>(mesh.on_inner_surface);
  d["on_outer_surface"] = integers<bool>(mesh.on_outer_surface);
  py::array_t<std::int64_t> links({static_cast<py::ssize_t>(mesh.n_links()), py::ssize_t{2}});
  auto view = links.mutable_unchecked<2>();
  for (std::size_t i = 0; i < mesh.n_links(); ++i) {
    view(static_cast<py::ssize_t>(i), 0) = mesh.links[i].cell_a;
    view(static_cast<py::ssize_t>(i), 1) = mesh.links[i].cell_b;
  }
  d["links"] = links;
  py::dict attributes;
  for (const MeshAttribute& attribute : mesh_attributes(mesh))
    std::visit([&](const auto& value) { attributes[attribute.first.c_str()] = value; },
               attribute.second);
  d["attributes"] = attributes;
  return d;
}

py::dict fragment_arrays(const FragmentAnalysis& analysis) {
  std::vector<double> mass;
  std::vector<std::int64_t> n_cells, type;
  std::vector<std::uint8_t> powder;
  std::vector<Vec2> center, velocity;
  for (const Fragment& f : analysis.fragments) {
    mass.push_back(f.mass);
    n_cells.push_back(static_cast<std::int64_t>(f.cells.size()));
    type.push_back(static_cast<std::int64_t>(f.type));
    powder.push_back(f.powder ? 1 : 0);
    center.push_back(f.center_of_mass);
    velocity.push_back(f.velocity);
  }
  py::dict d;
  d["mass"] = reals(mass);
  d["n_cells"] = integers<std::int64_t>(n_cells);
  d["type"] = integers<std::int64_t>(type);
  d["powder"] = integers<bool>(powder);
  d["center_of_mass"] = points(center);
  d["velocity"] = points(velocity);
  d["cell_fragment"] = integers<std::int64_t>(analysis.fragment_of_cell);
  return d;
}

/// run.h5's /time_series: time [t], one array per energy [E·l0²], broken_links.
py::dict time_series_arrays(const RunTimeSeries& series) {
  py::dict d;
  d["time"] = reals(series.time);
  for (const EnergySeries& e : series.energies) d[e.name.c_str()] = reals(e.values);
  d["broken_links"] = integers<std::int64_t>(series.links_broken);
  return d;
}

py::dict run_arrays(const RunJobOutcome& outcome) {
  const RunResult& r = outcome.result;
  py::dict d;
  // As summary.json has it: where the result comes from too.
  nlohmann::json summary = to_json(r.summary);
  summary["provenance"] = provenance_json(current_provenance());
  d["summary"] = summary.dump();
  d["config"] = outcome.config.to_toml(false);
  d["mesh"] = mesh_arrays(*r.mesh);
  d["fragments"] = fragment_arrays(r.fragments);
  py::dict final_state;
  final_state["position"] = points(r.cell_position);
  final_state["velocity"] = points(r.cell_velocity);
  final_state["link_intact"] = integers<std::uint8_t>(r.link_intact);
  d["final"] = final_state;
  d["time_series"] = time_series_arrays(r.time_series);
  d["output_seconds"] = outcome.output_seconds;
  return d;
}

py::dict run(const std::string& method_name, const std::optional<std::string>& file,
             const std::vector<std::string>& overrides, const std::string& out, bool restart,
             bool progress, bool catch_sigint) {
  const Method& method = methods().find(method_name, "method");
  std::optional<RunJobOutcome> outcome;
  {
    py::gil_scoped_release unlocked;
    const StopOnSigint stop(catch_sigint);
    RunJob job;
    job.output_dir = out;
    job.overrides = overrides;
    job.restart = restart;
    job.progress = progress;
    outcome = run_job(method, load(file, overrides), job);
  }
  return run_arrays(*outcome);
}

py::dict mesh(const std::optional<std::string>& file, const std::vector<std::string>& overrides,
              const std::string& out) {
  std::optional<MeshJobOutcome> outcome;
  {
    py::gil_scoped_release unlocked;
    outcome = mesh_job(load(file, overrides), out);
  }
  py::dict d = mesh_arrays(outcome->mesh);
  d["summary"] = outcome->summary.dump();
  return d;
}

py::dict sweep(const std::optional<std::string>& file, const std::vector<std::string>& overrides,
               const std::string& out, bool retry_failed, bool progress, bool figures,
               bool catch_sigint) {
  std::optional<AnalysisOutcome> analysis;
  {
    py::gil_scoped_release unlocked;
    const StopOnSigint stop(catch_sigint);
    SweepJob job;
    job.overrides = overrides;
    job.options.progress = progress;
    job.options.retry_failed = retry_failed;
    // Under an MPI launch only rank 0 analyses, as the command does.
    if (sweep_job(load(file, overrides), out, job)) analysis = analyze_job(out, figures);
  }
  py::dict d;
  d["figures_drawn"] = analysis && analysis->figures.drawn;
  d["figures_message"] = analysis ? analysis->figures.message : std::string();
  return d;
}

py::dict analyze(const std::string& dir, bool figures) {
  std::optional<AnalysisOutcome> analysis;
  {
    py::gil_scoped_release unlocked;
    analysis = analyze_job(dir, figures);
  }
  py::dict d;
  d["journal_warnings"] = analysis->statistics.journal_warnings;
  d["figures_drawn"] = analysis->figures.drawn;
  d["figures_message"] = analysis->figures.message;
  return d;
}

}  // namespace

}  // namespace ringfrag::app

PYBIND11_MODULE(_native, m) {
  using namespace ringfrag;
  using namespace ringfrag::app;
  m.doc() = "ringfrag's jobs in-process (use ringfrag.inprocess; docs/python.md)";
  // ConfigError: the input is wrong (the command's exit status 2); a ValueError naming the key.
  static py::exception<ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  static py::exception<InstabilityError> instability_error(m, "InstabilityError",
                                                           PyExc_RuntimeError);
  // By value: pybind11's translator type is void(std::exception_ptr).
  // NOLINTNEXTLINE(performance-unnecessary-value-param)
  py::register_exception_translator([](std::exception_ptr failure) {
    try {
      if (failure) std::rethrow_exception(failure);
    } catch (const ConfigError& e) {
      config_error(e.what());
    } catch (const InstabilityError& e) {
      instability_error(e.what());
    } catch (const RunInterrupted& e) {
      // Answered: the next job starts with the flag lowered (StopOnSigint).
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    }
  });
  m.def("version", [] { return version_text(); });
  m.def("methods", [] {
    std::vector<std::string> names;
    for (const Method& method : methods().all()) names.push_back(method.name);
    return names;
  });
  m.def(
      "resolve_config",
      [](const std::optional<std::string>& file, const std::vector<std::string>& overrides,
         bool with_docs) { return load(file, overrides).to_toml(with_docs); },
      py::arg("file"), py::arg("overrides"), py::arg("with_docs") = false);
  m.def("mesh", &mesh, py::arg("file"), py::arg("overrides"), py::arg("out"));
  m.def("run", &run, py::arg("method"), py::arg("file"), py::arg("overrides"), py::arg("out"),
        py::arg("restart"), py::arg("progress"), py::arg("catch_sigint"));
  m.def("sweep", &sweep, py::arg("file"), py::arg("overrides"), py::arg("out"),
        py::arg("retry_failed"), py::arg("progress"), py::arg("figures"), py::arg("catch_sigint"));
  m.def("analyze", &analyze, py::arg("dir"), py::arg("figures"));
}
