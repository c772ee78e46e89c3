// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/fem/fem_model.hpp"

#include <deal.II/base/index_set.h>
#include <deal.II/base/partitioner.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_simplex_p.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_fe.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <stdexcept>

#include "ringfrag/common/config.hpp"
#include "ringfrag/fem/time_step.hpp"

namespace ringfrag::fem {

double ElasticParameters::p_wave_speed(double density) const {
  return std::sqrt((lambda() + 2.0 * mu()) / density);
}

namespace {

void broadcast_mesh(FemMesh& m, MPI_Comm comm) {
  broadcast_vector(m.node_x, comm);
  broadcast_vector(m.node_y, comm);
  broadcast_vector(m.node_cell, comm);
  broadcast_vector(m.cell_node_offset, comm);
  broadcast_vector(m.triangle_nodes, comm);
  broadcast_vector(m.triangle_cell, comm);
  broadcast_vector(m.cell_triangle_offset, comm);
  broadcast_vector(m.points, comm);
  broadcast_vector(m.link_point_offset, comm);
  broadcast_vector(m.link_has_interface, comm);
  MPI_Bcast(&m.element_size, 1, MPI_DOUBLE, 0, comm);
}

}  // namespace

struct FemModel::DealII {
  dealii::Triangulation<2> triangulation;
  dealii::FESystem<2> fe{dealii::FE_SimplexP<2>(1), 2};
  dealii::DoFHandler<2> dof_handler;
  dealii::MappingFE<2> mapping{dealii::FE_SimplexP<2>(1)};
  std::shared_ptr<const dealii::Utilities::MPI::Partitioner> partitioner;
  dealii::LinearAlgebra::distributed::Vector<double> u, v, f;
};

FemModel::FemModel(const RingMesh& mesh, const FemParameters& parameters, MPI_Comm communicator)
    : ring_(mesh), p_(parameters), law_(make_interface_law(parameters)), comm_(communicator) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) throw std::logic_error("FemModel needs MPI to be initialised (MPI_Init)");
  if (!(p_.density > 0)) throw ConfigError("material.density", "must be positive");
  if (!(p_.elastic.young_modulus > 0)) throw ConfigError("fem.young_modulus", "must be positive");
  if (!(p_.elastic.poisson_ratio > -1.0 && p_.elastic.poisson_ratio < 0.5))
    throw ConfigError("fem.poisson_ratio", "must lie in (-1, 0.5)");
  if (!(p_.dt_safety > 0 && p_.dt_safety <= 1))
    throw ConfigError("fem.dt_safety", "must lie in (0, 1]");
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &n_ranks_);
  run_on_root(comm_, [&] { mesh_ = build_fem_mesh(mesh, p_.elements_per_edge, p_.min_edge); });
  broadcast_mesh(mesh_, comm_);

  // Contiguous ranges of cells with about equal numbers of nodes.
  const std::size_t n_cells = mesh_.n_cells(), n_nodes = mesh_.n_nodes();
  std::size_t c = 0;
  for (int r = 0; r <= rank_; ++r) {
    cell_begin_ = c;
    const std::size_t target =
        n_nodes * static_cast<std::size_t>(r + 1) / static_cast<std::size_t>(n_ranks_);
    while (c < n_cells && mesh_.cell_node_offset[c + 1] <= target) ++c;
    if (r == n_ranks_ - 1) c = n_cells;
    cell_end_ = c;
  }
  node_begin_ = mesh_.cell_node_offset[cell_begin_];
  node_end_ = mesh_.cell_node_offset[cell_end_];

  d_ = std::make_unique<DealII>();
  setup_elements();
  setup_interfaces();
  compute_time_step();
  compute_forces();
}

FemModel::~FemModel() = default;

void FemModel::archive(StateArchive archive) {
  const std::size_t n = n_owned_dofs();
  const auto owned = [&](const char* name, double* values) {
    std::vector<double> copy(values, values + n);
    archive.field(name, copy);
    if (copy.size() != n)
      throw std::runtime_error("the checkpoint's FEM state has another number of DoFs");
    std::copy(copy.begin(), copy.end(), values);
  };
  owned("displacement", u_ptr());
  owned("velocity", v_ptr());
  owned("force", f_ptr());
  archive.field("delta_max", delta_max_);
  archive.field("contact_armed", contact_armed_);
  archive.field("link_broken", own_link_broken_);
  if (delta_max_.size() != points_.size() || contact_armed_.size() != points_.size() ||
      own_link_broken_.size() != own_links_.size())
    throw std::runtime_error("the checkpoint's interfaces are not this model's");
  std::uint64_t n_broken = n_links_broken_;
  archive.field("n_links_broken", n_broken);
  n_links_broken_ = static_cast<std::size_t>(n_broken);
  archive.field("local_state_finite", local_state_finite_);
  archive.field("state_finite", state_finite_);
  archive.field("element_inverted", element_inverted_);
  std::int64_t inverted = inverted_element_;
  archive.field("inverted_element", inverted);
  inverted_element_ = static_cast<long>(inverted);
  archive.field("last_break_time", last_break_time_);
  archive.field("external_work", external_work_);
  archive.field("reaction_power", reaction_power_);
  archive.field("time", time_);
  archive.field("steps", n_steps_);
  if (archive.is_restoring()) d_->u.update_ghost_values();
}

FemModel::InterfaceLaw FemModel::make_interface_law(const FemParameters& parameters) {
  if (parameters.cohesive_enabled) return CohesiveLaw(parameters.cohesive);
  return WeldedLaw(parameters.cohesive);
}

double* FemModel::u_ptr() {
  return d_->u.begin();
}
double* FemModel::v_ptr() {
  return d_->v.begin();
}
double* FemModel::f_ptr() {
  return d_->f.begin();
}
const double* FemModel::u_ptr() const {
  return d_->u.begin();
}
const double* FemModel::v_ptr() const {
  return d_->v.begin();
}
const double* FemModel::f_ptr() const {
  return d_->f.begin();
}
std::size_t FemModel::n_local_dofs() const {
  return n_owned_dofs();
}

void FemModel::setup_elements() {
  // This rank's cells as a deal.II triangulation of simplices: the vertices are the owned
  // (per-cell duplicated) nodes, so each Voronoi cell is an island; material_id = cell id.
  std::vector<dealii::Point<2>> vertices;
  vertices.reserve(node_end_ - node_begin_);
  for (std::size_t n = node_begin_; n < node_end_; ++n)
    vertices.emplace_back(mesh_.node_x[n], mesh_.node_y[n]);
  const std::size_t t_begin = mesh_.cell_triangle_offset[cell_begin_],
                    t_end = mesh_.cell_triangle_offset[cell_end_];
  std::vector<dealii::CellData<2>> cells;
  cells.reserve(t_end - t_begin);
  for (std::size_t t = t_begin; t < t_end; ++t) {
    dealii::CellData<2> cell(3);
    for (unsigned a = 0; a < 3; ++a)
      cell.vertices[a] = static_cast<unsigned>(
          static_cast<std::size_t>(mesh_.triangle_nodes[3 * t + a]) - node_begin_);
    cell.material_id = static_cast<dealii::types::material_id>(mesh_.triangle_cell[t]);
    cells.push_back(cell);
  }
  auto& tria = d_->triangulation;
  if (!cells.empty()) tria.create_triangulation(vertices, cells, dealii::SubCellData());
  auto& dh = d_->dof_handler;
  dh.reinit(tria);
  dh.distribute_dofs(d_->fe);

  // Renumber: DoF (vertex k, component c) → 2k + c, so that the global DoF of node n is
  // 2n + c and a rank's DoFs form one contiguous range.
  const std::size_t n_local = 2 * (node_end_ - node_begin_);
  if (n_local >= (std::size_t{1} << 31))
    throw std::runtime_error("fem: too many DoFs for deal.II's 32-bit indices");
  if (dh.n_dofs() != n_local) throw std::logic_error("fem: unexpected number of DoFs");
  std::vector<dealii::types::global_dof_index> renumber(n_local);
  std::vector<dealii::types::global_dof_index> dofs(6);
  for (const auto& cell : dh.active_cell_iterators())
    for (unsigned v = 0; v < 3; ++v)
      for (unsigned comp = 0; comp < 2; ++comp)
        renumber[cell->vertex_dof_index(v, comp)] =
            static_cast<dealii::types::global_dof_index>(2 * cell->vertex_index(v) + comp);
  if (n_local > 0) dh.renumber_dofs(renumber);

  // Kernel data from FEValues: constant shape gradients and area per triangle, and the
  // row-sum lumped mass. Elements are stored in the triangulation's cell order, which is the
  // creation order (global triangle order), the same on any number of ranks.
  const dealii::QGaussSimplex<2> q_gradient(1), q_mass(2);
  dealii::FEValues<2> fe_gradient(d_->mapping, d_->fe, q_gradient,
                                  dealii::update_gradients | dealii::update_JxW_values);
  dealii::FEValues<2> fe_mass(d_->mapping, d_->fe, q_mass,
                              dealii::update_values | dealii::update_JxW_values);
  mass_.assign(n_local, 0.0);
  for (auto& v : e_dof_) v.reserve(t_end - t_begin);
  std::size_t t = t_begin;
  for (const auto& cell : dh.active_cell_iterators()) {
    if (cell->material_id() != static_cast<dealii::types::material_id>(mesh_.triangle_cell[t]))
      throw std::logic_error("fem: deal.II reordered the cells");
    cell->get_dof_indices(dofs);
    fe_gradient.reinit(cell);
    fe_mass.reinit(cell);
    for (unsigned i = 0; i < 6; ++i) {
      const unsigned comp = d_->fe.system_to_component_index(i).first;
      for (unsigned q = 0; q < q_mass.size(); ++q)
        mass_[dofs[i]] += p_.density * fe_mass.shape_value_component(i, q, comp) * fe_mass.JxW(q);
      if (comp != 0) continue;
      const unsigned a = d_->fe.system_to_component_index(i).second;
      const dealii::Tensor<1, 2> g = fe_gradient.shape_grad_component(i, 0, 0);
      e_dof_[a].push_back(static_cast<int>(dofs[i]));
      e_grad_[2 * a].push_back(g[0]);
      e_grad_[2 * a + 1].push_back(g[1]);
    }
    element_area_.push_back(fe_gradient.JxW(0));
    ++t;
  }
  inv_mass_.resize(n_local);
  for (std::size_t i = 0; i < n_local; ++i) {
    if (!(mass_[i] > 0)) throw std::logic_error("fem: a node without mass");
    inv_mass_[i] = 1.0 / mass_[i];
  }
}

void FemModel::setup_interfaces() {
  const std::size_t n_dofs = 2 * mesh_.n_nodes();
  const auto owned_node = [&](int n) {
    return static_cast<std::size_t>(n) >= node_begin_ && static_cast<std::size_t>(n) < node_end_;
  };
  using Index = dealii::types::global_dof_index;
  const auto index = [](std::size_t i) { return static_cast<Index>(i); };
  dealii::IndexSet owned(index(n_dofs)), ghosts(index(n_dofs));
  owned.add_range(index(2 * node_begin_), index(2 * node_end_));
  std::vector<std::size_t> local_points;
  for (std::size_t i = 0; i < mesh_.points.size(); ++i) {
    const CohesivePoint& p = mesh_.points[i];
    if (!owned_node(p.node_a) && !owned_node(p.node_b)) continue;
    local_points.push_back(i);
    for (int n : {p.node_a, p.node_b, p.prev_a, p.prev_b, p.next_a, p.next_b})
      if (!owned_node(n))
        ghosts.add_range(index(2 * static_cast<std::size_t>(n)),
                         index(2 * static_cast<std::size_t>(n) + 2));
  }
  ghosts.compress();
  d_->partitioner = std::make_shared<dealii::Utilities::MPI::Partitioner>(owned, ghosts, comm_);
  d_->u.reinit(d_->partitioner);
  d_->v.reinit(d_->partitioner);
  d_->f.reinit(d_->partitioner);
  const auto local = [&](int node) {
    return static_cast<int>(
        d_->partitioner->global_to_local(index(2 * static_cast<std::size_t>(node))));
  };

  // Reference coordinates of every local DoF.
  const std::size_t n_all =
      d_->partitioner->locally_owned_size() + d_->partitioner->n_ghost_indices();
  X_.assign(n_all, 0.0);
  for (std::size_t n = node_begin_; n < node_end_; ++n) {
    X_[2 * (n - node_begin_)] = mesh_.node_x[n];
    X_[2 * (n - node_begin_) + 1] = mesh_.node_y[n];
  }
  for (const auto g : ghosts) {
    const std::size_t l = d_->partitioner->global_to_local(g), node = g / 2;
    X_[l] = g % 2 == 0 ? mesh_.node_x[node] : mesh_.node_y[node];
  }

  for (std::size_t i : local_points) {
    const CohesivePoint& p = mesh_.points[i];
    points_.push_back({local(p.node_a), local(p.node_b), local(p.prev_a), local(p.prev_b),
                       local(p.next_a), local(p.next_b), owned_node(p.node_a), owned_node(p.node_b),
                       p.weight, p.normal_sign, p.link, i});
  }
  delta_max_.assign(points_.size(), 0.0);
  contact_armed_.assign(points_.size(), 1);
  // The links this rank decides: those whose cell_a it owns (it then holds all their points).
  for (std::size_t k = 0; k < points_.size();) {
    const int link = points_[k].link;
    std::size_t end = k;
    while (end < points_.size() && points_[end].link == link) ++end;
    if (points_[k].own_a) {
      own_links_.push_back(link);
      own_link_first_.push_back(k);
      own_link_last_.push_back(end);
    }
    k = end;
  }
  own_link_broken_.assign(own_links_.size(), 0);
}

void FemModel::compute_time_step() {
  // The island bound of time_step.hpp: grounded interface springs per owned node (stiffness:
  // the law's bound), then the exact eigenproblem of each island, then the max over ranks.
  const InterfaceStiffness k =
      std::visit([](const auto& law) { return law.stiffness_bound(); }, law_);
  std::vector<SpringBlock> spring(node_end_ - node_begin_, {0.0, 0.0, 0.0});
  for (const LocalPoint& q : points_) {
    const SpringBlock s = q.sign == 0.0
                              ? grounded_point_link_spring(k, q.weight)
                              : grounded_interface_spring(k, q.weight, X_[q.na] - X_[q.pa],
                                                          X_[q.na + 1] - X_[q.pa + 1]);
    for (const auto& [own, dof] : {std::pair{q.own_a, q.a}, std::pair{q.own_b, q.b}}) {
      if (!own) continue;
      SpringBlock& block = spring[static_cast<std::size_t>(dof / 2)];
      block[0] += s[0];
      block[1] += s[1];
      block[2] += s[2];
    }
    if (q.sign == 0.0) continue;  // a point link has no frame
    const FrameSprings frame = grounded_frame_springs(k, q.weight, p_.contact_reach);
    const auto add = [&](bool own, int dof, double stiffness) {
      if (!own) return;
      SpringBlock& block = spring[static_cast<std::size_t>(dof / 2)];
      block[0] += stiffness;
      block[2] += stiffness;
    };
    add(q.own_a, q.a, frame.at_pair);
    add(q.own_b, q.b, frame.at_pair);
    for (int dof : {q.pa, q.na}) add(q.own_a, dof, frame.at_neighbour);
    for (int dof : {q.pb, q.nb}) add(q.own_b, dof, frame.at_neighbour);
  }
  const ElementArrays elements{e_dof_, e_grad_, &element_area_};
  const double lambda = p_.elastic.lambda(), mu = p_.elastic.mu();
  double omega2 = 0.0;
  std::size_t e = 0;
  for (std::size_t c = cell_begin_; c < cell_end_; ++c) {
    const std::size_t n0 = mesh_.cell_node_offset[c], n1 = mesh_.cell_node_offset[c + 1];
    const std::size_t e_end =
        e + (mesh_.cell_triangle_offset[c + 1] - mesh_.cell_triangle_offset[c]);
    const std::size_t dof_begin = 2 * (n0 - node_begin_);
    omega2 = std::max(omega2, island_omega_squared(lambda, mu, elements, e, e_end, dof_begin,
                                                   n1 - n0, spring.data() + (n0 - node_begin_),
                                                   inv_mass_.data() + dof_begin));
    e = e_end;
  }
  omega_max_ = std::sqrt(max_over_ranks(omega2, comm_));
  dt_ = stable_time_step(omega_max_, p_.dt_safety);
}

void FemModel::bulk_forces(double* f, const double* u) {
  const double lambda = p_.elastic.lambda(), mu = p_.elastic.mu();
  const BulkLaw law = p_.elastic.law;
  const bool finite_strain = law != BulkLaw::small_strain;
  const std::size_t ne = element_area_.size();
  const int *i0 = e_dof_[0].data(), *i1 = e_dof_[1].data(), *i2 = e_dof_[2].data();
  const double *gx0 = e_grad_[0].data(), *gy0 = e_grad_[1].data(), *gx1 = e_grad_[2].data(),
               *gy1 = e_grad_[3].data(), *gx2 = e_grad_[4].data(), *gy2 = e_grad_[5].data();
  const double* area = element_area_.data();
  for (std::size_t e = 0; e < ne; ++e) {
    const double ux0 = u[i0[e]], uy0 = u[i0[e] + 1], ux1 = u[i1[e]], uy1 = u[i1[e] + 1],
                 ux2 = u[i2[e]], uy2 = u[i2[e] + 1];
    const double H[4] = {
        ux0 * gx0[e] + ux1 * gx1[e] + ux2 * gx2[e], ux0 * gy0[e] + ux1 * gy1[e] + ux2 * gy2[e],
        uy0 * gx0[e] + uy1 * gx1[e] + uy2 * gx2[e], uy0 * gy0[e] + uy1 * gy1[e] + uy2 * gy2[e]};
    // An inverted element (J ≤ 0) is reported (the step's finiteness flag) and exerts no force.
    if (finite_strain && !(jacobian_minus_one(H) > -1.0)) {
      if (inverted_element_ < 0) inverted_element_ = static_cast<long>(e);
      continue;
    }
    double P[4], w;
    first_piola(law, lambda, mu, H, P, w);
    const double A = area[e];
    f[i0[e]] -= A * (P[0] * gx0[e] + P[1] * gy0[e]);
    f[i0[e] + 1] -= A * (P[2] * gx0[e] + P[3] * gy0[e]);
    f[i1[e]] -= A * (P[0] * gx1[e] + P[1] * gy1[e]);
    f[i1[e] + 1] -= A * (P[2] * gx1[e] + P[3] * gy1[e]);
    f[i2[e]] -= A * (P[0] * gx2[e] + P[1] * gy2[e]);
    f[i2[e] + 1] -= A * (P[2] * gx2[e] + P[3] * gy2[e]);
  }
}

namespace {

/// Current interface frame and openings at a cohesive point: the tangent along the edge's
/// mid-line (mean of the two faces), the normal from side a into side b, and the opening
/// Δ = x_b − x_a split into (δn, δt).
struct Opening {
  double nx = 0.0, ny = 0.0, tx = 0.0, ty = 0.0, dn = 0.0, dt = 0.0;
  double span =
      0.0;  ///< |s|, length of the mid-line segment that gives the frame [l0]; 0 = no frame
};

inline Opening opening(const double* X, const double* u, int a, int b, int pa, int pb, int na,
                       int nb, double sign) {
  const auto x = [&](int i) { return X[i] + u[i]; };
  if (sign == 0.0) {
    // Point link (a collapsed edge): no frame; the opening is isotropic, δn = |Δ| along Δ.
    const double dx = x(b) - x(a), dy = x(b + 1) - x(a + 1), d = std::sqrt(dx * dx + dy * dy);
    Opening o;
    o.nx = d > 0 ? dx / d : 1.0;
    o.ny = d > 0 ? dy / d : 0.0;
    o.tx = -o.ny;
    o.ty = o.nx;
    o.dn = d;
    o.dt = 0.0;
    return o;
  }
  const double sx = 0.5 * (x(na) + x(nb) - x(pa) - x(pb));
  const double sy = 0.5 * (x(na + 1) + x(nb + 1) - x(pa + 1) - x(pb + 1));
  const double span = std::sqrt(sx * sx + sy * sy), inv = 1.0 / span;
  Opening o;
  o.span = span;
  o.tx = sx * inv;
  o.ty = sy * inv;
  o.nx = -sign * o.ty;
  o.ny = sign * o.tx;
  const double dx = x(b) - x(a), dy = x(b + 1) - x(a + 1);
  o.dn = dx * o.nx + dy * o.ny;
  o.dt = dx * o.tx + dy * o.ty;
  return o;
}

/// Adds the force of one interface point (tractions t_n, t_t [E] in its frame) to the owned
/// nodes of `q` (a FemModel::LocalPoint).
template <class Point>
void apply_interface_force(double* f, const Point& q, const Opening& o, double t_n, double t_t) {
  const double fx = q.weight * (t_n * o.nx + t_t * o.tx);
  const double fy = q.weight * (t_n * o.ny + t_t * o.ty);
  if (q.own_a) f[q.a] += fx, f[q.a + 1] += fy;
  if (q.own_b) f[q.b] -= fx, f[q.b + 1] -= fy;
  if (o.span == 0.0) return;  // point link: the force is already the exact gradient
  // The frame turns with the edge's mid-line s = ½(x_na + x_nb − x_pa − x_pb): with
  // ∂δn/∂s = −δt n/|s| and ∂δt/∂s = δn n/|s|, the neighbours carry −∂(w φ)/∂x = ∓c n,
  // c = w (t_t δn − t_n δt)/(2|s|). This makes the interface forces the exact gradient of
  // Σ w φ(δn, δt) at fixed δmax, so that sliding and turning faces conserve energy (without it
  // a sliding contact gained 1.5 % of the total energy in the default case).
  const double c = q.weight * (t_t * o.dn - t_n * o.dt) / (2.0 * o.span);
  const double cx = c * o.nx, cy = c * o.ny;
  if (q.own_a) f[q.na] -= cx, f[q.na + 1] -= cy, f[q.pa] += cx, f[q.pa + 1] += cy;
  if (q.own_b) f[q.nb] -= cx, f[q.nb + 1] -= cy, f[q.pb] += cx, f[q.pb + 1] += cy;
}

}  // namespace

double FemModel::contact_dn(std::size_t k, double dn) {
  if (dn >= 0.0) contact_armed_[k] = 1;
  return dn < 0.0 && !contact_armed_[k] ? 0.0 : dn;
}

template <class Law>
bool FemModel::released(const Law& law, std::size_t k, double dn, double dt, double span) const {
  if (delta_max_[k] < law.delta_c()) return false;
  // The reach |Δ| ≤ ρ|s| is what bounds the frame terms (compute_time_step); a collapsed frame
  // (span 0 or not finite: faces turned by 180° on each other) is out of reach.
  const double reach = p_.contact_reach * span;
  return !(dn * dn + dt * dt <= reach * reach);
}

void FemModel::interface_forces(double* f, const double* u) {
  std::visit([&](const auto& law) { interface_forces(law, f, u); }, law_);
}

template <class Law>
void FemModel::interface_forces(const Law& law, double* f, const double* u) {
  const double* X = X_.data();
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const LocalPoint& q = points_[k];
    const Opening o = opening(X, u, q.a, q.b, q.pa, q.pb, q.na, q.nb, q.sign);
    double tn, tt;
    if constexpr (Law::can_separate) {
      // A fully separated pair out of reach acts neither as cohesive interface nor as contact
      // (its frame no longer says which way the faces look): skip it, and disarm its contact
      // until the faces meet again from the open side.
      if (released(law, k, o.dn, o.dt, o.span)) {
        contact_armed_[k] = 0;
        continue;
      }
      if (!std::isfinite(o.tx)) continue;  // an intact pair whose frame collapsed: no force
      const double dn = contact_dn(k, o.dn);
      law.traction(dn, o.dt, delta_max_[k], tn, tt);
    } else {
      law.traction(o.dn, o.dt, delta_max_[k], tn, tt);
    }
    apply_interface_force(f, q, o, tn, tt);
  }
}

void FemModel::compute_forces() {
  d_->u.update_ghost_values();
  double* f = f_ptr();
  std::fill(f, f + n_owned_dofs(), 0.0);
  bulk_forces(f, u_ptr());
  interface_forces(f, u_ptr());
  reaction_power_ = 0.0;
  const double* v = v_ptr();
  for (std::size_t k = 0; k < prescribed_.size(); ++k) {
    const int i = prescribed_[k].first;
    reaction_power_ -= f[i] * v[i];
    prescribed_reaction_[k] = -f[i];
  }
}

void FemModel::step() {
  double* u = u_ptr();
  double* v = v_ptr();
  double* f = f_ptr();
  const std::size_t n = n_owned_dofs();
  const double dt = dt_, half = 0.5 * dt_;
  const double* inv_m = inv_mass_.data();

  {
    ScopedSectionTimer timer(times_, StepSection::update);
    for (std::size_t i = 0; i < n; ++i) {
      v[i] += half * f[i] * inv_m[i];
      u[i] += dt * v[i];
    }
  }
  {
    ScopedSectionTimer timer(times_, StepSection::ghosts);
    d_->u.update_ghost_values();
  }
  {
    ScopedSectionTimer timer(times_, StepSection::bulk);
    std::fill(f, f + n, 0.0);
    bulk_forces(f, u);
  }
  {
    ScopedSectionTimer timer(times_, StepSection::cohesive);
    interface_forces(f, u);
  }
  {
    ScopedSectionTimer timer(times_, StepSection::update);
    // The sum of v² is a cheap per-step NaN/overflow probe (a non-finite value anywhere makes
    // it non-finite); combined over the ranks with the new breaks below.
    double v2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      v[i] += half * f[i] * inv_m[i];
      v2 += v[i] * v[i];
    }
    local_state_finite_ = std::isfinite(v2);
    const double power_old = reaction_power_;
    reaction_power_ = 0.0;
    for (std::size_t k = 0; k < prescribed_.size(); ++k) {
      const int i = prescribed_[k].first;
      reaction_power_ -= f[i] * v[i];
      prescribed_impulse_[k] += half * (prescribed_reaction_[k] - f[i]);
      prescribed_reaction_[k] = -f[i];
    }
    external_work_ += half * (power_old + reaction_power_);
    time_ += dt;
    ++n_steps_;
  }
  {
    ScopedSectionTimer timer(times_, StepSection::links);
    update_links();
  }
}

void FemModel::update_links() {
  // New breaks, ranks not finite.
  unsigned long long counts[3] = {
      std::visit([&](const auto& law) { return count_new_breaks(law); }, law_),
      local_state_finite_ ? 0ull : 1ull, inverted_element_ >= 0 ? 1ull : 0ull};
  if (n_ranks_ > 1) MPI_Allreduce(MPI_IN_PLACE, counts, 3, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm_);
  element_inverted_ = counts[2] > 0;
  if (counts[0] > 0) {
    n_links_broken_ += counts[0];
    last_break_time_ = time_;
  }
  state_finite_ = counts[1] == 0 && !element_inverted_;
}

template <class Law>
std::size_t FemModel::count_new_breaks(const Law& law) {
  // A link breaks when every point on its edge is fully damaged (never, for a welded law).
  std::size_t n_new = 0;
  for (std::size_t l = 0; l < own_links_.size(); ++l) {
    if (own_link_broken_[l]) continue;
    bool all = true;
    for (std::size_t k = own_link_first_[l]; k < own_link_last_[l] && all; ++k)
      all = law.fully_damaged(delta_max_[k]);
    if (all) {
      own_link_broken_[l] = 1;
      ++n_new;
    }
  }
  return n_new;
}

double FemModel::kinetic_energy() const {
  const double* v = v_ptr();
  double e = 0;
  for (std::size_t i = 0; i < n_owned_dofs(); ++i) e += 0.5 * mass_[i] * v[i] * v[i];
  return sum_over_ranks(e, comm_);
}

void FemModel::displacement_gradient(std::size_t k, const double* u, double H[4]) const {
  H[0] = H[1] = H[2] = H[3] = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double ux = u[e_dof_[a][k]], uy = u[e_dof_[a][k] + 1];
    const double gx = e_grad_[2 * a][k], gy = e_grad_[2 * a + 1][k];
    H[0] += ux * gx, H[1] += ux * gy, H[2] += uy * gx, H[3] += uy * gy;
  }
}

double FemModel::elastic_energy() const {
  const double* u = u_ptr();
  const double lambda = p_.elastic.lambda(), mu = p_.elastic.mu();
  double e = 0;
  for (std::size_t k = 0; k < element_area_.size(); ++k) {
    double H[4];
    displacement_gradient(k, u, H);
    double P[4], w;
    first_piola(p_.elastic.law, lambda, mu, H, P, w);
    e += element_area_[k] * w;
  }
  return sum_over_ranks(e, comm_);
}

double FemModel::cohesive_reversible_energy() const {
  return sum_over_ranks(
      std::visit([&](const auto& law) { return local_reversible_energy(law); }, law_), comm_);
}

template <class Law>
double FemModel::local_reversible_energy(const Law& law) const {
  const double* u = u_ptr();
  double e = 0;
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const LocalPoint& q = points_[k];
    if (!q.own_a) continue;  // each point counted once, by the owner of side a
    const Opening o = opening(X_.data(), u, q.a, q.b, q.pa, q.pb, q.na, q.nb, q.sign);
    double dn = o.dn;
    if constexpr (Law::can_separate) {
      if (released(law, k, o.dn, o.dt, o.span) || !std::isfinite(o.tx)) continue;
      dn = o.dn < 0.0 && !contact_armed_[k] ? 0.0 : o.dn;
    }
    e += law.point_reversible_energy(q.weight, dn, o.dt, delta_max_[k]);
  }
  return e;
}

double FemModel::contact_energy() const {
  return sum_over_ranks(
      std::visit([&](const auto& law) { return local_contact_energy(law); }, law_), comm_);
}

template <class Law>
double FemModel::local_contact_energy(const Law& law) const {
  const double* u = u_ptr();
  double e = 0;
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const LocalPoint& q = points_[k];
    if (!q.own_a) continue;
    const Opening o = opening(X_.data(), u, q.a, q.b, q.pa, q.pb, q.na, q.nb, q.sign);
    if (!released(law, k, o.dn, o.dt, o.span) && std::isfinite(o.tx) && contact_armed_[k])
      e += q.weight * law.contact_energy(o.dn, delta_max_[k]);
  }
  return e;
}

double FemModel::dissipated_energy() const {
  const double e = std::visit(
      [&](const auto& law) {
        double sum = 0;
        for (std::size_t k = 0; k < points_.size(); ++k)
          if (points_[k].own_a) sum += points_[k].weight * law.dissipated_energy(delta_max_[k]);
        return sum;
      },
      law_);
  return sum_over_ranks(e, comm_);
}

double FemModel::external_work() const {
  return sum_over_ranks(external_work_, comm_);
}

double FemModel::reaction_impulse(const std::vector<std::uint8_t>& cells) const {
  double sum = 0;
  for (std::size_t k = 0; k < prescribed_.size(); ++k) {
    const auto node = node_begin_ + static_cast<std::size_t>(prescribed_[k].first) / 2;
    if (cells[static_cast<std::size_t>(mesh_.node_cell[node])] != 0) sum += prescribed_impulse_[k];
  }
  return sum_over_ranks(sum, comm_);
}

std::vector<std::uint8_t> FemModel::link_intact() const {
  std::vector<std::uint8_t> broken(ring_.n_links(), 0);
  for (std::size_t l = 0; l < own_links_.size(); ++l)
    broken[static_cast<std::size_t>(own_links_[l])] = own_link_broken_[l];
  MPI_Allreduce(MPI_IN_PLACE, broken.data(), static_cast<int>(broken.size()), MPI_UNSIGNED_CHAR,
                MPI_MAX, comm_);
  for (std::size_t l = 0; l < broken.size(); ++l)
    broken[l] = !broken[l] && mesh_.link_has_interface[l];
  return broken;
}

void FemModel::cell_kinematics(std::vector<double>& mass, std::vector<Vec2>& position,
                               std::vector<Vec2>& velocity) const {
  const std::size_t nc = mesh_.n_cells();
  std::vector<double> buffer(5 * nc, 0.0);  // m, m x, m y, m vx, m vy
  const double* u = u_ptr();
  const double* v = v_ptr();
  for (std::size_t c = cell_begin_; c < cell_end_; ++c)
    for (std::size_t n = mesh_.cell_node_offset[c]; n < mesh_.cell_node_offset[c + 1]; ++n) {
      const std::size_t i = 2 * (n - node_begin_);
      const double m = mass_[i];
      buffer[5 * c] += m;
      buffer[5 * c + 1] += m * (X_[i] + u[i]);
      buffer[5 * c + 2] += m * (X_[i + 1] + u[i + 1]);
      buffer[5 * c + 3] += m * v[i];
      buffer[5 * c + 4] += m * v[i + 1];
    }
  // Each cell has exactly one contributing rank: the sum is exact.
  MPI_Allreduce(MPI_IN_PLACE, buffer.data(), static_cast<int>(buffer.size()), MPI_DOUBLE, MPI_SUM,
                comm_);
  mass.resize(nc);
  position.resize(nc);
  velocity.resize(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    const double m = buffer[5 * c];
    mass[c] = m;
    position[c] = {buffer[5 * c + 1] / m, buffer[5 * c + 2] / m};
    velocity[c] = {buffer[5 * c + 3] / m, buffer[5 * c + 4] / m};
  }
}

std::vector<double> FemModel::point_damage() const {
  std::vector<double> damage(mesh_.points.size(), 0.0);
  std::visit(
      [&](const auto& law) {
        for (std::size_t k = 0; k < points_.size(); ++k)
          if (points_[k].own_a) damage[points_[k].global] = law.damage(delta_max_[k]);
      },
      law_);
  MPI_Allreduce(MPI_IN_PLACE, damage.data(), static_cast<int>(damage.size()), MPI_DOUBLE, MPI_MAX,
                comm_);
  return damage;
}

void FemModel::gather_nodal_state(std::vector<double>& displacement,
                                  std::vector<double>& velocity) const {
  const int count = static_cast<int>(n_owned_dofs());
  std::vector<int> counts(static_cast<std::size_t>(n_ranks_)),
      offsets(static_cast<std::size_t>(n_ranks_));
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
  for (std::size_t r = 1; r < counts.size(); ++r) offsets[r] = offsets[r - 1] + counts[r - 1];
  displacement.assign(rank_ == 0 ? n_dofs() : 0, 0.0);
  velocity.assign(rank_ == 0 ? n_dofs() : 0, 0.0);
  MPI_Gatherv(u_ptr(), count, MPI_DOUBLE, displacement.data(), counts.data(), offsets.data(),
              MPI_DOUBLE, 0, comm_);
  MPI_Gatherv(v_ptr(), count, MPI_DOUBLE, velocity.data(), counts.data(), offsets.data(),
              MPI_DOUBLE, 0, comm_);
}

long FemModel::first_non_finite_node() const {
  const double* u = u_ptr();
  const double* v = v_ptr();
  long first = LONG_MAX;
  for (std::size_t i = 0; i < n_owned_dofs(); ++i)
    if (!std::isfinite(u[i]) || !std::isfinite(v[i])) {
      first = static_cast<long>(node_begin_ + i / 2);
      break;
    }
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_LONG, MPI_MIN, comm_);
  return first == LONG_MAX ? -1 : first;
}

FemModel::InvertedElement FemModel::first_inverted_element() const {
  InvertedElement r;
  const long mine =
      inverted_element_ >= 0
          ? static_cast<long>(mesh_.cell_triangle_offset[cell_begin_]) + inverted_element_
          : LONG_MAX;
  long first = mine;
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_LONG, MPI_MIN, comm_);
  if (first == LONG_MAX) return r;
  r.element = first;
  r.cell = mesh_.triangle_cell[static_cast<std::size_t>(first)];
  // The owner of the element computes its J; the others contribute 0.
  double J = 0.0;
  if (mine == first) {
    const auto k = static_cast<std::size_t>(inverted_element_);
    const double* u = u_ptr();
    double H[4];
    displacement_gradient(k, u, H);
    J = 1.0 + jacobian_minus_one(H);
  }
  r.jacobian = sum_over_ranks(J, comm_);
  return r;
}

std::pair<double, long> FemModel::fastest_node() const {
  const double* v = v_ptr();
  struct {
    double speed;
    int node;
  } best{0.0, -1};
  for (std::size_t i = 0; i < n_owned_dofs(); i += 2) {
    const double s = std::hypot(v[i], v[i + 1]);
    if (s > best.speed) best = {s, static_cast<int>(node_begin_ + i / 2)};
  }
  MPI_Allreduce(MPI_IN_PLACE, &best, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm_);
  return {best.speed, best.node};
}

std::array<double, 4> FemModel::element_cauchy_stress(std::size_t k) const {
  const double* u = u_ptr();
  double H[4];
  displacement_gradient(k, u, H);
  double P[4], w;
  first_piola(p_.elastic.law, p_.elastic.lambda(), p_.elastic.mu(), H, P, w);
  if (p_.elastic.law == BulkLaw::small_strain) return {P[0], P[1], P[2], P[3]};
  const double F[4] = {1 + H[0], H[1], H[2], 1 + H[3]};
  const double J = F[0] * F[3] - F[1] * F[2];
  // σ = P Fᵀ / J.
  return {(P[0] * F[0] + P[1] * F[1]) / J, (P[0] * F[2] + P[1] * F[3]) / J,
          (P[2] * F[0] + P[3] * F[1]) / J, (P[2] * F[2] + P[3] * F[3]) / J};
}

double FemModel::nodal_force(std::size_t node, int component) const {
  return f_ptr()[2 * (node - node_begin_) + static_cast<std::size_t>(component)];
}

void FemModel::set_radial_velocity_uniform(double speed) {
  double* v = v_ptr();
  if (!p_.kick_per_cell) {
    for (std::size_t i = 0; i < n_owned_dofs(); i += 2) {
      const double r = std::hypot(X_[i], X_[i + 1]);
      v[i] = r > 0 ? speed * X_[i] / r : 0.0;
      v[i + 1] = r > 0 ? speed * X_[i + 1] / r : 0.0;
    }
    return;
  }
  // Per cell: the direction of the cell's mass centre (lumped masses: its area centroid). A
  // rank owns whole cells, and a cell's nodes are consecutive (cell_node_offset).
  for (std::size_t c = cell_begin_; c < cell_end_; ++c) {
    const std::size_t first = mesh_.cell_node_offset[c], last = mesh_.cell_node_offset[c + 1];
    double m = 0, mx = 0, my = 0;
    for (std::size_t n = first; n < last; ++n) {
      const std::size_t i = 2 * (n - node_begin_);
      m += mass_[i];
      mx += mass_[i] * X_[i];
      my += mass_[i] * X_[i + 1];
    }
    const double r = std::hypot(mx, my);
    const double ux = m > 0 && r > 0 ? mx / r : 0.0, uy = m > 0 && r > 0 ? my / r : 0.0;
    for (std::size_t n = first; n < last; ++n) {
      const std::size_t i = 2 * (n - node_begin_);
      v[i] = speed * ux;
      v[i + 1] = speed * uy;
    }
  }
}

void FemModel::set_radial_velocity_homogeneous(double rate) {
  double* v = v_ptr();
  for (std::size_t i = 0; i < n_owned_dofs(); ++i) v[i] = rate * X_[i];
}

}  // namespace ringfrag::fem
