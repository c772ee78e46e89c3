// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/fem/fem_method.hpp"

#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/fem/fem_material.hpp"
#include "ringfrag/fem/fem_run.hpp"

namespace ringfrag::fem {

Method fem_method() {
  // The strip's wave speed is measured (or read from the cache) once for a whole campaign. Every
  // key of the FEM can change a result (the rank count of a run cannot: bit-identical fragments).
  // A failed campaign run may be retried with a smaller fem.dt_safety.
  return {"fem",
          "one FEM explosion, also under mpirun (run.h5, run.xdmf, fragments.png, summary.json)",
          declare_fem_parameters,
          measure_once("fem.wave_speed",
                       [](const Config& c) {
                         return cached_fem_wave_speed(fem_parameters_from_config(c),
                                                      MeshParameters::from_config(c));
                       }),
          run_fem,
          {},
          scale_parameter("fem.dt_safety"),
          [](const Config& c, Communicator communicator) {
            return fem_material_model(
                fem_parameters_from_config(c),
                communicator == Communicator::world ? MPI_COMM_WORLD : MPI_COMM_SELF);
          },
          // A calibration sets the bulk's E and ν (the interfaces' K stays: the sample's
          // modulus, interfaces included, is matched) and the cohesive σc and G_c.
          {"fem.young_modulus", "fem.poisson_ratio", "cohesive.sigma_c", "cohesive.G_c",
           "fem.wave_speed", "fem.calibration"}};
}

}  // namespace ringfrag::fem
