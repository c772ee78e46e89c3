// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/dem/wave_speed.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ringfrag/common/output_dir.hpp"

namespace ringfrag::dem {

namespace {

ModelParameters probe_material(const ModelParameters& material) {
  ModelParameters m = material;
  m.contact_enabled = false;
  m.beam.eps_th = 1e30;  // unbreakable
  m.beam.theta_th = 1e30;
  m.beam.threshold_spread = 0.0;
  m.beam.damping = 0.0;        // v_e is the elastic wave speed (and the cached value stays valid)
  m.mass_scaling = 1.0;        // ... of the physical material, whatever the runs' mass scaling
  m.dt_safety = probe_safety;  // ... and step
  return m;
}

/// The DEM on a probe strip: the piston moves the cells of the strip's left end.
class DemProbeStrip : public ProbeStrip {
 public:
  DemProbeStrip(const RingMesh& strip, const ModelParameters& material, double piston_speed)
      : model_(strip, material) {
    std::vector<int> piston;
    for (std::size_t c = 0; c < strip.n_cells(); ++c)
      if (strip.on_inner_surface[c]) piston.push_back(static_cast<int>(c));
    model_.prescribe_x_velocity(piston, piston_speed);
  }
  void step() override { model_.step(); }
  double time() const override { return model_.time(); }
  void cell_mass_and_x_velocity(std::vector<double>& mass, std::vector<double>& vx) override {
    mass = model_.mass();
    vx.resize(model_.n_bodies());
    for (std::size_t b = 0; b < model_.n_bodies(); ++b) vx[b] = model_.vx(b);
  }

 private:
  DemModel model_;
};

}  // namespace

double measure_wave_speed(const ModelParameters& material, const MeshParameters& lattice,
                          const WaveProbe& probe) {
  const ModelParameters m = probe_material(material);
  return ringfrag::measure_wave_speed(
      probe, lattice,
      [&m](const RingMesh& strip, double piston_speed) {
        return std::make_unique<DemProbeStrip>(strip, m, piston_speed);
      },
      "dem");
}

double cached_wave_speed(const ModelParameters& material, const MeshParameters& lattice,
                         bool* from_cache) {
  // Everything the probe depends on, printed exactly (shortest round-trip form). The leading
  // version is bumped whenever the model's numerics change, so that no stale value is reused.
  // The integrator changes the probe's front in the last digits (its dispersion at its own
  // dt), so Verlet runs get their own entry; the gear6 key is the one used before.
  std::string key =
      fmt::format("v2 rho={} E={} lattice={} disorder={} min_area={}", material.density,
                  material.beam.young_modulus,
                  lattice.lattice == LatticeType::poisson ? "poisson" : "vectorizable",
                  lattice.disorder, lattice.min_area);
  if (material.integrator == TimeIntegrator::verlet) key += " integrator=verlet";
  // The probe's strip is cut from the same lattice with the same sliver rule; the drop rule's
  // key is the one used before the rule existed.
  if (lattice.sliver_rule == SliverRule::merge) key += " sliver_rule=merge";
  return cached_value(
      key, [&] { return measure_wave_speed(material, lattice); }, from_cache);
}

}  // namespace ringfrag::dem
