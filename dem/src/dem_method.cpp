// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/dem/dem_method.hpp"

#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/dem/dem_material.hpp"
#include "ringfrag/dem/dem_run.hpp"
#include "ringfrag/dem/wave_speed.hpp"

namespace ringfrag::dem {

Method dem_method() {
  // The lattice's wave speed is measured (or read from the cache) once for a whole campaign and
  // handed to every run, so that no run repeats the probe. The thread count and the contact
  // list's rebuild criterion change no result (docs/dem.md, "Determinism and threads",
  // "Contact").
  // A failed campaign run may be retried with a smaller run.dt_safety.
  Method m;
  m.name = "dem";
  m.description = "one DEM explosion (run.h5, run.xdmf, fragments.png, summary.json)";
  m.declare_parameters = declare_dem_parameters;
  m.prepare_campaign = measure_once("dem.wave_speed", [](const Config& c) {
    return cached_wave_speed(model_parameters_from_config(c), MeshParameters::from_config(c));
  });
  m.run = run_dem;
  m.keys_without_effect = {"run.threads", "contact.rebuild"};
  m.scale_time_step = scale_parameter("run.dt_safety");
  m.material = [](const Config& c, Communicator) {
    return dem_material_model(model_parameters_from_config(c));
  };
  // The reference material of a calibration: nothing of it is set by one.
  m.material_keys.wave_speed = "dem.wave_speed";
  m.output_files = {"run.xdmf", "links.xdmf"};  // dem_run.cpp: DemOutput::write_xdmf
  return m;
}

}  // namespace ringfrag::dem
