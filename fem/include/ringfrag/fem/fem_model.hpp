// SPDX-License-Identifier: GPL-3.0-or-later
// The explicit cohesive finite element model (docs/fem.md): linear triangles on every cell
// (deal.II Triangulation<2> of simplices, FESystem(FE_SimplexP(1), 2), one DoFHandler), lumped
// masses, cohesive interfaces between the cells, velocity-Verlet (central difference) steps.
//
// Parallel layout: the cells are shared out over the ranks of `communicator` in contiguous
// ranges of cell ids with about equal numbers of nodes; a rank owns every DoF of its cells, so
// all bulk elements are local. The state vectors are deal.II distributed vectors whose ghosts
// are the DoFs of the interface partners on other ranks (and their neighbours along the edge,
// which give the interface tangent); an interface between two ranks is evaluated by both,
// identically, each applying the force to its own side. Every node force is summed in the same
// order on any number of ranks, so the trajectory — and therefore the fragments — is
// bit-identical on 1 and N ranks; only the reported energy sums (MPI reductions) may differ in
// the last bits.
//
// The pipeline of one step (LAMMPS-like, the laws never integrate or print):
// half kick + drift → ghost exchange → bulk forces → interface forces (damage update) → half
// kick → link bookkeeping.
#pragma once

#include <mpi.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "ringfrag/common/checkpoint.hpp"
#include "ringfrag/common/mpi_collectives.hpp"
#include "ringfrag/common/polygon.hpp"
#include "ringfrag/common/ring_mesh.hpp"
#include "ringfrag/common/section_timer.hpp"
#include "ringfrag/fem/bulk_law.hpp"
#include "ringfrag/fem/cohesive_law.hpp"
#include "ringfrag/fem/fem_mesh.hpp"
#include "ringfrag/fem/fem_parameters.hpp"

namespace ringfrag::fem {

class FemModel {
 public:
  /// Meshes the cells (gmsh on rank 0, broadcast), builds the deal.II triangulation, DoF
  /// numbering and vectors, lumped masses, interface data and the stable time step.
  FemModel(const RingMesh& mesh, const FemParameters& parameters,
           MPI_Comm communicator = MPI_COMM_WORLD);
  ~FemModel();
  FemModel(const FemModel&) = delete;
  FemModel& operator=(const FemModel&) = delete;

  // --- set-up ---------------------------------------------------------------------------
  /// Initial velocity v = speed · x/|x| at every node (uniform radial loading).
  void set_radial_velocity_uniform(double speed);
  /// Initial velocity v = rate · x (homogeneous expansion).
  void set_radial_velocity_homogeneous(double rate);
  /// Sets u and v of every owned node from their reference positions (tests).
  template <class F>
  void set_state(F&& displacement_and_velocity);
  /// Holds DoF `component` (0 = x, 1 = y) of the nodes with `select(X, Y)` true at a constant
  /// velocity from now on (tests and the wave probe); the work done on them is tracked.
  template <class Select>
  void prescribe_velocity(Select&& select, int component, double velocity);
  /// The same for every node of the cells with `cells[c]` set (both copies of a node on an
  /// edge between a selected and another cell are told apart, unlike by position).
  void prescribe_cell_velocity(const std::vector<std::uint8_t>& cells, int component,
                               double velocity) {
    prescribe_cell_velocity_field(cells, component,
                                  [velocity](double, double) { return velocity; });
  }

  /// The same with each node's own velocity, `velocity(X, Y)` of its reference position (a
  /// strip's ends moving with the homogeneous field they start in: no velocity jump at t = 0).
  template <class Velocity>
  void prescribe_cell_velocity_field(const std::vector<std::uint8_t>& cells, int component,
                                     Velocity&& velocity) {
    prescribe_owned_dofs(
        [&](std::size_t i) {
          return cells[static_cast<std::size_t>(mesh_.node_cell[node_begin_ + i / 2])] != 0;
        },
        component, [&](std::size_t i) { return velocity(X_[i], X_[i + 1]); });
  }
  /// The time integral since t = 0 of the force that holds the prescribed DoFs of the nodes of
  /// `cells` (the reaction −f, summed over those DoFs; trapezoidal in time), summed over the
  /// ranks. Collective. Not part of a checkpoint (the probes use it, not the runs).
  double reaction_impulse(const std::vector<std::uint8_t>& cells) const;

  // --- time stepping ----------------------------------------------------------------------
  void step();
  /// Recomputes the forces of the present displacement (after set_state).
  void compute_forces();
  double time() const { return time_; }
  double dt() const { return dt_; }
  void set_dt(double dt) { dt_ = dt; }
  std::uint64_t n_steps() const { return n_steps_; }
  double omega_max() const { return omega_max_; }
  /// False once the last step produced a non-finite (or overflowing: Σv² = ∞) velocity on any
  /// rank (checked every step; the same on all ranks). The run driver then stops and names the
  /// step and the node.
  bool state_finite() const { return state_finite_; }

  /// This rank's state that the next steps depend on — owned displacements, velocities and
  /// forces, the damage history δ_max and contact arming of its interface points, its links'
  /// state, time, step count and the work account — saved or restored at a step boundary (a
  /// checkpoint). Restoring is collective (the ghosts are exchanged); a model built from the
  /// same mesh and parameters on as many ranks then takes the same steps, bit for bit. Not
  /// kept: prescribed velocities (tests) and the section timers.
  void archive(StateArchive archive);

  // --- observation (collective calls: every rank must call them) --------------------------
  double kinetic_energy() const;
  double elastic_energy() const;
  double cohesive_reversible_energy() const;  ///< includes the contact part
  double contact_energy() const;
  double dissipated_energy() const;
  double external_work() const;  ///< work of the prescribed velocities so far
  /// Non-zero per link = intact (not every integration point fully damaged, and it has an
  /// interface at all); same on all ranks.
  std::vector<std::uint8_t> link_intact() const;
  std::size_t n_links_broken() const { return n_links_broken_; }
  double last_break_time() const { return last_break_time_; }
  /// Mass [ρ l0²], centre of mass and velocity of every cell (gathered on every rank).
  void cell_kinematics(std::vector<double>& mass, std::vector<Vec2>& position,
                       std::vector<Vec2>& velocity) const;
  /// Damage in [0, 1] of every cohesive point (FemMesh::points order; gathered on every rank).
  std::vector<double> point_damage() const;
  /// Displacement and velocity of every node, interleaved x, y (gathered on rank 0 only;
  /// empty elsewhere).
  void gather_nodal_state(std::vector<double>& displacement, std::vector<double>& velocity) const;
  /// Non-finite displacement or velocity: the first bad node (global id) or -1; collective.
  long first_non_finite_node() const;
  /// The first element (global triangle id, lowest over the ranks) found inverted (J ≤ 0) by
  /// the force evaluation, its cell and its J; element −1 when none. Collective.
  struct InvertedElement {
    long element = -1;
    long cell = -1;
    double jacobian = 0.0;
  };
  InvertedElement first_inverted_element() const;
  /// True once the last step met an inverted element on any rank (then state_finite() is
  /// false too); the same on all ranks.
  bool element_inverted() const { return element_inverted_; }
  /// Largest node speed and the node (global) that has it; collective.
  std::pair<double, long> fastest_node() const;

  // --- per element / node access for the tests (owned data, rank-local) -------------------
  std::size_t n_elements_local() const { return element_area_.size(); }
  /// Cauchy stress σ = P Fᵀ / det F (row-major) of local element e.
  std::array<double, 4> element_cauchy_stress(std::size_t e) const;
  /// Internal + interface force on DoF 2·node + component (global node id, owned).
  double nodal_force(std::size_t node, int component) const;

  // --- sizes ------------------------------------------------------------------------------
  const FemParameters& parameters() const { return p_; }
  const FemMesh& fem_mesh() const { return mesh_; }
  const RingMesh& ring_mesh() const { return ring_; }
  std::size_t n_dofs() const { return 2 * mesh_.n_nodes(); }
  std::size_t n_elements() const { return mesh_.n_triangles(); }
  std::size_t n_links() const { return ring_.n_links(); }
  std::size_t n_local_dofs() const;
  int n_ranks() const { return n_ranks_; }
  int rank() const { return rank_; }
  MPI_Comm communicator() const { return comm_; }
  /// Wall time per section of step(), summed over the run: update, ghosts, bulk, cohesive,
  /// links (this rank).
  const SectionTimes& section_times() const { return times_; }
  /// Cells [first, last) of this rank.
  std::pair<std::size_t, std::size_t> owned_cells() const { return {cell_begin_, cell_end_}; }
  std::pair<std::size_t, std::size_t> owned_nodes() const { return {node_begin_, node_end_}; }

 private:
  struct DealII;  // deal.II objects (triangulation, FE, DoFHandler, partitioner, vectors)

  /// The interface law, one of the variants of cohesive_law.hpp chosen at construction; the
  /// kernels are instantiated per law (one dispatch per call, none per interface point).
  using InterfaceLaw = std::variant<CohesiveLaw, WeldedLaw>;
  static InterfaceLaw make_interface_law(const FemParameters& parameters);
  /// The sections of step() in times_ (the order of the names there).
  struct StepSection {
    enum : std::size_t { update, ghosts, bulk, cohesive, links };
  };

  void setup_elements();
  void setup_interfaces();
  void compute_time_step();
  /// H = ∂u/∂X of local element k for the displacements u (row-major, as first_piola takes it).
  void displacement_gradient(std::size_t k, const double* u, double H[4]) const;
  /// Bulk forces; notes the first inverted element (finite-strain laws) in inverted_element_.
  void bulk_forces(double* f, const double* u);
  void interface_forces(double* f, const double* u);
  template <class Law>
  void interface_forces(const Law& law, double* f, const double* u);
  /// A fully separated pair whose copies are farther apart than fem.contact_reach times the
  /// span of its frame (or whose frame has collapsed: the faces turned away from each other)
  /// does not interact at all.
  template <class Law>
  bool released(const Law& law, std::size_t k, double dn, double dt, double span) const;
  /// The normal opening the law sees: a pair whose contact is disarmed (it came back within
  /// reach already overlapping, i.e. the faces passed through each other) gets no
  /// penalty; contact re-arms once δn ≥ 0. Without this, a pair re-entering deep in overlap
  /// would switch on a penalty energy ½K_p δn² at once (seen: +1.5 % total energy).
  double contact_dn(std::size_t k, double dn);
  void update_links();
  template <class Law>
  std::size_t count_new_breaks(const Law& law);
  /// This rank's part of the observers, for one law.
  template <class Law>
  double local_reversible_energy(const Law& law) const;
  template <class Law>
  double local_contact_energy(const Law& law) const;

  const RingMesh& ring_;
  FemParameters p_;
  InterfaceLaw law_;
  FemMesh mesh_;
  MPI_Comm comm_;
  int rank_ = 0, n_ranks_ = 1;
  std::size_t cell_begin_ = 0, cell_end_ = 0, node_begin_ = 0, node_end_ = 0;
  std::unique_ptr<DealII> d_;

  // Owned DoFs, local indexing (2·(node − node_begin) + component); ghosts follow.
  std::vector<double> inv_mass_;  ///< 1/m per owned DoF
  std::vector<double> mass_;      ///< m per owned DoF
  std::vector<double> X_;         ///< reference coordinate per local DoF (owned and ghost)

  // Bulk elements (owned cells), structure of arrays.
  std::vector<int> e_dof_[3];         ///< local index of the x-DoF of each vertex
  std::vector<double> e_grad_[6];     ///< ∂N_a/∂X, ∂N_a/∂Y for a = 0, 1, 2 [1/l0]
  std::vector<double> element_area_;  ///< reference area [l0²]

  // Cohesive points evaluated here (at least one side owned), in FemMesh::points order.
  struct LocalPoint {
    int a, b, pa, pb, na, nb;  ///< local x-DoF indices
    bool own_a, own_b;
    double weight, sign;
    int link;
    std::size_t global;  ///< index in FemMesh::points
  };
  std::vector<LocalPoint> points_;
  std::vector<double> delta_max_;            ///< per local point [l0]
  std::vector<std::uint8_t> contact_armed_;  ///< per local point: penalty contact may act
  // Links decided here (cell_a owned): points_ range and state.
  std::vector<int> own_links_;
  std::vector<std::size_t> own_link_first_, own_link_last_;
  std::vector<std::uint8_t> own_link_broken_;
  std::size_t n_links_broken_ = 0;
  bool local_state_finite_ = true, state_finite_ = true, element_inverted_ = false;
  long inverted_element_ = -1;  ///< first inverted local element seen (kept: the run stops)
  double last_break_time_ = -1.0;

  // Prescribed DoFs (owned local index, velocity) and the work done on them.
  std::vector<std::pair<int, double>> prescribed_;
  std::vector<double> prescribed_reaction_;  ///< −f of each at the last force evaluation
  std::vector<double> prescribed_impulse_;   ///< ∫ −f dt of each since t = 0
  double external_work_ = 0.0;
  double reaction_power_ = 0.0;  ///< Σ R·v at the last force evaluation

  double time_ = 0.0, dt_ = 0.0, omega_max_ = 0.0;
  std::uint64_t n_steps_ = 0;
  SectionTimes times_{{"update", "ghosts", "bulk", "cohesive", "links"}};

  /// Holds DoF `component` of every owned node whose local x-DoF index i has select(i) true, at
  /// the velocity velocity_of(i).
  template <class SelectDof, class VelocityOf>
  void prescribe_owned_dofs(SelectDof&& select, int component, VelocityOf&& velocity_of);

  double* u_ptr();
  double* v_ptr();
  double* f_ptr();
  const double* u_ptr() const;
  const double* v_ptr() const;
  const double* f_ptr() const;
  std::size_t n_owned_dofs() const { return 2 * (node_end_ - node_begin_); }
};

template <class F>
void FemModel::set_state(F&& displacement_and_velocity) {
  double* u = u_ptr();
  double* v = v_ptr();
  for (std::size_t i = 0; i < n_owned_dofs(); i += 2) {
    double du[2], dv[2];
    displacement_and_velocity(X_[i], X_[i + 1], du, dv);
    u[i] = du[0], u[i + 1] = du[1], v[i] = dv[0], v[i + 1] = dv[1];
  }
  compute_forces();
}

template <class Select>
void FemModel::prescribe_velocity(Select&& select, int component, double velocity) {
  prescribe_owned_dofs([&](std::size_t i) { return select(X_[i], X_[i + 1]); }, component,
                       [velocity](std::size_t) { return velocity; });
}

template <class SelectDof, class VelocityOf>
void FemModel::prescribe_owned_dofs(SelectDof&& select, int component, VelocityOf&& velocity_of) {
  double* v = v_ptr();
  for (std::size_t i = 0; i < n_owned_dofs(); i += 2)
    if (select(i)) {
      const double velocity = velocity_of(i);
      prescribed_.emplace_back(static_cast<int>(i) + component, velocity);
      prescribed_reaction_.push_back(0.0);
      prescribed_impulse_.push_back(0.0);
      v[i + static_cast<std::size_t>(component)] = velocity;
      inv_mass_[i + static_cast<std::size_t>(component)] = 0.0;  // the kicks leave it alone
    }
}

}  // namespace ringfrag::fem
