// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/fem/fem_material.hpp"

#include <cmath>

#include "ringfrag/fem/fem_mesh.hpp"
#include "ringfrag/fem/fem_model.hpp"

namespace ringfrag::fem {

namespace {

/// The share [begin, end) of n items that rank r of `ranks` assembles.
std::pair<std::size_t, std::size_t> share(std::size_t n, int rank, int ranks) {
  const auto r = static_cast<std::size_t>(rank), m = static_cast<std::size_t>(ranks);
  return {n * r / m, n * (r + 1) / m};
}

class FemElasticSample : public ElasticSample {
 public:
  FemElasticSample(const RingMesh& strip, const FemParameters& p, MPI_Comm comm)
      : p_(p), mesh_(build_fem_mesh(strip, p.elements_per_edge, p.min_edge)) {
    MPI_Comm_rank(comm, &rank_);
    MPI_Comm_size(comm, &ranks_);
    // Lumped mass: a third of each triangle's area at each vertex.
    node_area_.assign(mesh_.n_nodes(), 0.0);
    for (std::size_t t = 0; t < mesh_.n_triangles(); ++t) {
      const double a = triangle_area(t);
      for (int k = 0; k < 3; ++k)
        node_area_[static_cast<std::size_t>(mesh_.triangle_nodes[3 * t + k])] += a / 3.0;
    }
  }

  LinearSystem stiffness() const override {
    LinearSystem s;
    s.n_dofs = 2 * mesh_.n_nodes();
    s.block_size = 2;
    s.prescribed.assign(s.n_dofs, std::nan(""));
    // Bulk: K_e = A Bᵀ D B of each linear triangle, D of the 2D law (plane stress: reduced λ).
    const double lambda = p_.elastic.lambda(), mu = p_.elastic.mu();
    const double D[3][3] = {{lambda + 2 * mu, lambda, 0}, {lambda, lambda + 2 * mu, 0}, {0, 0, mu}};
    const auto [t_begin, t_end] = share(mesh_.n_triangles(), rank_, ranks_);
    for (std::size_t t = t_begin; t < t_end; ++t) {
      const int* v = &mesh_.triangle_nodes[3 * t];
      const double x[3] = {mesh_.node_x[v[0]], mesh_.node_x[v[1]], mesh_.node_x[v[2]]};
      const double y[3] = {mesh_.node_y[v[0]], mesh_.node_y[v[1]], mesh_.node_y[v[2]]};
      const double area2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
      double B[3][6] = {};
      for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        const double gx = (y[b] - y[c]) / area2, gy = (x[c] - x[b]) / area2;
        B[0][2 * a] = gx;
        B[1][2 * a + 1] = gy;
        B[2][2 * a] = gy;
        B[2][2 * a + 1] = gx;
      }
      const double area = 0.5 * area2;
      for (int r = 0; r < 6; ++r)
        for (int q = 0; q < 6; ++q) {
          double k = 0;
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) k += B[i][r] * D[i][j] * B[j][q];
          s.entries.push_back({2 * static_cast<std::size_t>(v[r / 2]) + r % 2,
                               2 * static_cast<std::size_t>(v[q / 2]) + q % 2, area * k});
        }
    }
    // Interfaces: at rest the opening is zero, so the frame terms drop out of the Hessian and
    // each point is a spring w·(K n nᵀ + β²K t tᵀ) between its two copies (a point link: w·K·1).
    const double K = p_.cohesive.stiffness, beta2 = p_.cohesive.beta * p_.cohesive.beta;
    const auto [q_begin, q_end] = share(mesh_.points.size(), rank_, ranks_);
    for (std::size_t k = q_begin; k < q_end; ++k) {
      const CohesivePoint& q = mesh_.points[k];
      double kk[2][2];
      if (q.normal_sign == 0.0) {
        kk[0][0] = kk[1][1] = q.weight * K;
        kk[0][1] = kk[1][0] = 0.0;
      } else {
        const double sx = mesh_.node_x[q.next_a] - mesh_.node_x[q.prev_a];
        const double sy = mesh_.node_y[q.next_a] - mesh_.node_y[q.prev_a];
        const double ls = std::hypot(sx, sy), tx = sx / ls, ty = sy / ls;
        const double nx = -q.normal_sign * ty, ny = q.normal_sign * tx;
        kk[0][0] = q.weight * K * (nx * nx + beta2 * tx * tx);
        kk[1][1] = q.weight * K * (ny * ny + beta2 * ty * ty);
        kk[0][1] = kk[1][0] = q.weight * K * (nx * ny + beta2 * tx * ty);
      }
      const std::size_t node[2] = {static_cast<std::size_t>(q.node_a),
                                   static_cast<std::size_t>(q.node_b)};
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
              s.entries.push_back({2 * node[a] + static_cast<std::size_t>(i),
                                   2 * node[b] + static_cast<std::size_t>(j),
                                   (a == b ? 1.0 : -1.0) * kk[i][j]});
    }
    s.rigid_body_modes.assign(3, std::vector<double>(s.n_dofs, 0.0));
    for (std::size_t v = 0; v < mesh_.n_nodes(); ++v) {
      s.rigid_body_modes[0][2 * v] = 1.0;
      s.rigid_body_modes[1][2 * v + 1] = 1.0;
      s.rigid_body_modes[2][2 * v] = -mesh_.node_y[v];
      s.rigid_body_modes[2][2 * v + 1] = mesh_.node_x[v];
    }
    return s;
  }

  void cell_dofs(std::size_t cell, int component, std::vector<std::size_t>& dofs,
                 std::vector<double>& weights) const override {
    dofs.clear(), weights.clear();
    double total = 0;
    for (std::size_t v = mesh_.cell_node_offset[cell]; v < mesh_.cell_node_offset[cell + 1]; ++v) {
      dofs.push_back(2 * v + static_cast<std::size_t>(component));
      weights.push_back(node_area_[v]);
      total += node_area_[v];
    }
    for (double& w : weights) w /= total;
  }

  double total_mass() const override {
    double a = 0;
    for (std::size_t t = 0; t < mesh_.n_triangles(); ++t) a += triangle_area(t);
    return p_.density * a;
  }

 private:
  double triangle_area(std::size_t t) const {
    const int* v = &mesh_.triangle_nodes[3 * t];
    return 0.5 *
           ((mesh_.node_x[v[1]] - mesh_.node_x[v[0]]) * (mesh_.node_y[v[2]] - mesh_.node_y[v[0]]) -
            (mesh_.node_x[v[2]] - mesh_.node_x[v[0]]) * (mesh_.node_y[v[1]] - mesh_.node_y[v[0]]));
  }

  FemParameters p_;
  FemMesh mesh_;
  std::vector<double> node_area_;
  int rank_ = 0, ranks_ = 1;
};

/// The strip pulled apart by FemModel. Its end cells move with the homogeneous field they start
/// in, every node at its own v_x = ε̇(X − L/2) (no velocity jump at t = 0, the DEM's rigid end
/// cells' drive at their centres); the ends' force is the reaction that holds their nodes,
/// averaged over the two ends and over the time since the last call (from its time integral).
class FemPullSample : public PullSample {
 public:
  FemPullSample(const RingMesh& strip, const FemParameters& p, MPI_Comm comm,
                const StripBoundary& ends, double rate)
      : model_(strip, p, comm), ends_left_(ends.left), ends_right_(ends.right) {
    const double length = ends.length;
    const auto field = [rate, length](double X, double) { return rate * (X - 0.5 * length); };
    model_.set_state([&](double X, double Y, double du[2], double dv[2]) {
      du[0] = du[1] = 0.0;
      dv[0] = field(X, Y);
      dv[1] = 0.0;
    });
    model_.prescribe_cell_velocity_field(ends.left, 0, field);
    model_.prescribe_cell_velocity_field(ends.right, 0, field);
  }

  void step() override { model_.step(); }
  double time() const override { return model_.time(); }
  double mean_end_force() override {
    // Tension: the right end is held towards +x, the left towards −x.
    const double impulse =
        0.5 * (model_.reaction_impulse(ends_right_) - model_.reaction_impulse(ends_left_));
    const double t = model_.time();
    const double f = t > t_last_ ? (impulse - impulse_last_) / (t - t_last_) : 0.0;
    impulse_last_ = impulse, t_last_ = t;
    return f;
  }
  double dissipated_energy() override { return model_.dissipated_energy(); }
  std::vector<std::uint8_t> link_intact() override { return model_.link_intact(); }
  std::vector<double> cell_mass() override {
    std::vector<double> mass;
    std::vector<Vec2> position, velocity;
    model_.cell_kinematics(mass, position, velocity);
    return mass;
  }

 private:
  FemModel model_;
  std::vector<std::uint8_t> ends_left_, ends_right_;
  double impulse_last_ = 0, t_last_ = 0;
};

}  // namespace

MaterialModel fem_material_model(const FemParameters& parameters, MPI_Comm communicator) {
  MaterialModel m;
  m.elastic = [parameters, communicator](const RingMesh& strip) -> std::unique_ptr<ElasticSample> {
    return std::make_unique<FemElasticSample>(strip, parameters, communicator);
  };
  m.pull = [parameters, communicator](const RingMesh& strip, const StripBoundary& ends,
                                      double rate) -> std::unique_ptr<PullSample> {
    return std::make_unique<FemPullSample>(strip, parameters, communicator, ends, rate);
  };
  return m;
}

}  // namespace ringfrag::fem
