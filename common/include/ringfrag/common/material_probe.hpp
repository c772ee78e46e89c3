// SPDX-License-Identifier: GPL-3.0-or-later
// The measurement of a method's model solid as a material (docs/calibration.md, the calibration):
// one protocol for every method, like the wave probe (wave_probe.hpp). Each solver only says how
// its model of a strip of the lattice deforms — its linear stiffness (ElasticSample) and its
// dynamics when the strip is pulled apart (PullSample); the strips, boundary conditions, strain
// measurement, failure detection and averaging over seeds are here, so that the DEM and the FEM
// are measured the same way.
//
// Elastic tests (static, linear: common/sparse_solver.hpp):
//   uniaxial stress  the cells touching x = 0 held at u_x = 0, those touching x = L at
//                    u_x = ε L, one cell at the left end held in y; the sides free:
//                    E = σ/ε_xx, ν = −ε_yy/ε_xx
//   uniaxial strain  the same, with the cells touching the sides also held in y:
//                    M = σ/ε_xx (plane stress: M = E/(1 − ν²), a consistency check)
// σ = the reaction of the right end / W (out-of-plane thickness 1); the strains are the
// least-squares slopes of the cells' mean displacements over the middle half of the strip
// (x ∈ [L/4, 3L/4]), away from the ends' boundary layers: u_x = a + ε_xx x + b y and
// u_y = c + d x + ε_yy y (the x and y terms absorb a rigid rotation).
//
// Strength test (dynamic, each method's own integrator, links breakable, contact as the run
// has it): a strip of the same lattice, its velocity set to the homogeneous field
// v_x = ε̇ (x − L/2), its end cells then held at that velocity (each cell, or each FEM node, at
// its own: no velocity jump anywhere at t = 0, so no start-up wave). The
// tensile force of the ends is averaged over windows of 0.05 L/v_e (or of a strain increment of
// 2.5e-5 when that is shorter: a fast pull, ε̇L/v_e > 5e-4); the strength is its peak
// per unit width, the fracture energy the energy dissipated by the end of the test per unit
// length of broken links. The test ends when the ends are no longer connected through intact
// links and the force has fallen below 5 % of its peak, or (failure to fail) at 20 times the
// peak strain (a dynamic pull can leave a ligament that the later stretch breaks) or a strain
// of 0.2.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/sparse_solver.hpp"

namespace ringfrag {

/// The protocol. Every field enters the cache key of a calibration.
struct MaterialProbe {
  // Elastic tests.
  double width = 40.0;  ///< W of the strips whose values are the calibration's [l0]
  double aspect = 2.0;  ///< L = aspect · W
  std::vector<double> convergence_widths = {10.0, 20.0};  ///< smaller strips, for the table
  int samples = 4;  ///< lattices (seeds first_seed, first_seed + 1, …) per width
  std::uint64_t first_seed = 2001;
  double strain = 1e-4;  ///< imposed ε (linear: it only scales the solution)
  // Strength tests.
  double pull_width = 12.0;  ///< [l0]
  double pull_aspect = 2.0;
  int pull_samples = 4;
  /// ε̇ L / v_e of the pull: the ends part at this fraction of the wave speed (quasi-static ≪ 1)
  double pull_rate = 2.5e-4;
  /// ε̇ L / v_e of the dynamic pulls (the dynamic material: compare/calibration.hpp); none: no
  /// dynamic material
  std::vector<double> dynamic_rates = {0.01, 0.03, 0.1, 0.3};
};

/// A method's linear model of one strip at rest.
class ElasticSample {
 public:
  virtual ~ElasticSample() = default;
  /// Its stiffness (this rank's share of the entries), no DoF prescribed, no force, with its
  /// rigid-body modes.
  virtual LinearSystem stiffness() const = 0;
  /// The DoFs whose weighted sum (weights summing to 1) is cell `cell`'s mean displacement in
  /// direction `component` (0 = x, 1 = y); holding a cell holds all of them.
  virtual void cell_dofs(std::size_t cell, int component, std::vector<std::size_t>& dofs,
                         std::vector<double>& weights) const = 0;
  virtual double total_mass() const = 0;  ///< [ρ l0²]
};

using MakeElasticSample = std::function<std::unique_ptr<ElasticSample>(const RingMesh& strip)>;

/// A method's dynamic model of one strip whose end cells are driven apart.
class PullSample {
 public:
  virtual ~PullSample() = default;
  virtual void step() = 0;
  virtual double time() const = 0;
  /// The tensile force the ends carry, averaged since the previous call [E l0].
  virtual double mean_end_force() = 0;
  virtual double dissipated_energy() = 0;  ///< so far [E l0²]
  virtual std::vector<std::uint8_t> link_intact() = 0;
  virtual std::vector<double> cell_mass() = 0;
};

struct StripBoundary;

/// Builds a method's PullSample: every cell given v_x = rate·(x − L/2), v_y = 0, and the cells
/// of ends.left / ends.right then held in x at that velocity (L = ends.length).
using MakePullSample = std::function<std::unique_ptr<PullSample>(
    const RingMesh& strip, const StripBoundary& ends, double rate)>;

/// What a method offers to be measured.
struct MaterialModel {
  MakeElasticSample elastic;
  /// The elastic-brittle material: what the static calibration matches.
  MakePullSample pull;
  /// The material as a run has it, its dissipation on (the DEM's beam damping): what the dynamic
  /// calibration matches. Empty: the same as `pull`.
  MakePullSample dynamic_pull;
};

/// A value over samples: mean, standard deviation, standard error of the mean.
struct Measured {
  double mean = 0, spread = 0, error = 0;
  int n = 0;
};
Measured measured(const std::vector<double>& values);

struct ElasticSampleResult {
  double width = 0, length = 0;
  std::uint64_t seed = 0;
  std::size_t cells = 0, dofs = 0;
  double young = 0;           ///< E [E]
  double poisson = 0;         ///< ν
  double strain_modulus = 0;  ///< M = σ/ε_xx in uniaxial strain [E]
  double density = 0;         ///< mass / (L W) [ρ]
  int iterations = 0;         ///< of the uniaxial-stress solve
  double seconds = 0;         ///< both solves
  std::string solver;
};

struct ElasticWidth {
  double width = 0;
  Measured young, poisson, strain_modulus;
};

struct ElasticMeasurement {
  Measured young, poisson, strain_modulus, density;  ///< at MaterialProbe::width
  std::vector<ElasticWidth> convergence;             ///< every width, the calibration's last
  std::vector<ElasticSampleResult> samples;
  /// √(E/ρ): the bar wave speed of the measured solid [l0/t]
  double bar_wave_speed() const;
};

/// The elastic tests on `probe.samples` strips of each width. `lattice` gives the lattice
/// type, disorder and sliver threshold (its seed and radius are not used). Collective over
/// `communicator`.
ElasticMeasurement measure_elastic(const MaterialProbe& probe, const MeshParameters& lattice,
                                   const MakeElasticSample& make, Communicator communicator,
                                   bool convergence = true);

struct StrengthSampleResult {
  std::uint64_t seed = 0;
  std::size_t cells = 0;
  double strength = 0;         ///< peak tensile stress [E]
  double peak_strain = 0;      ///< mean strain ε̇ t at the peak
  double dissipated = 0;       ///< [E l0²]
  double crack_length = 0;     ///< Σ length of the broken links [l0]
  double fracture_energy = 0;  ///< dissipated / crack length [E l0]
  std::size_t links_broken = 0;
  bool separated = false;  ///< the ends came apart (false: the test hit its strain limit)
  double seconds = 0;
};

struct StrengthMeasurement {
  Measured strength, fracture_energy, peak_strain;
  double rate = 0;  ///< the pull's ε̇ [1/t]
  std::vector<StrengthSampleResult> samples;
};

/// The strength tests on `probe.pull_samples` strips. `wave_speed` [l0/t] sets the pull rate
/// (ε̇ = pull_rate·v_e/L) and the averaging window. Throws std::runtime_error naming `method`
/// when a strip does not fail.
StrengthMeasurement measure_strength(const MaterialProbe& probe, const MeshParameters& lattice,
                                     const MakePullSample& make, double wave_speed,
                                     const std::string& method);

/// The extent of a strip (x ∈ [0, L], y ∈ [−W/2, W/2]) and the cells that touch its left end,
/// its right end, and its sides.
struct StripBoundary {
  double length = 0, width = 0;
  std::vector<std::uint8_t> left, right, sides;
};
StripBoundary strip_boundary(const RingMesh& strip);

}  // namespace ringfrag
