// SPDX-License-Identifier: GPL-3.0-or-later
// The island bound of the stable time step (time_step.hpp): grounded interface springs and the
// exact eigenvalue problem of each island. Compiled like the kernels (no FMA contraction), so
// that the step — and with it the trajectory — has the same bits on every machine.
#include "ringfrag/fem/time_step.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace ringfrag::fem {

SpringBlock grounded_interface_spring(const InterfaceStiffness& k, double weight, double sx,
                                      double sy) {
  const double l = std::hypot(sx, sy);
  const double tx = sx / l, ty = sy / l, nx = -ty, ny = tx;
  const double w = 2.0 * weight;
  return {w * (k.normal * nx * nx + k.tangential * tx * tx),
          w * (k.normal * nx * ny + k.tangential * tx * ty),
          w * (k.normal * ny * ny + k.tangential * ty * ty)};
}

FrameSprings grounded_frame_springs(const InterfaceStiffness& k, double weight, double reach) {
  const double kw = std::max(k.normal, k.tangential) * weight;
  return {2.0 * reach * kw, (reach + 1.5 * reach * reach) * kw};
}

SpringBlock grounded_point_link_spring(const InterfaceStiffness& k, double weight) {
  const double s = 2.0 * weight * std::max(k.normal, k.tangential);
  return {s, 0.0, s};
}

double island_omega_squared(double lambda, double mu, const ElementArrays& elements,
                            std::size_t element_begin, std::size_t element_end,
                            std::size_t dof_begin, std::size_t n_nodes, const SpringBlock* springs,
                            const double* inv_mass) {
  const auto m = static_cast<Eigen::Index>(2 * n_nodes);
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(m, m);
  const auto base = static_cast<int>(dof_begin);
  const std::vector<int>* dof = elements.dof;
  const std::vector<double>* gradient = elements.gradient;
  const std::vector<double>& area = *elements.area;
  for (std::size_t e = element_begin; e < element_end; ++e) {
    // K_e = A Bᵀ D B for the linear triangle.
    double B[3][6] = {};
    for (int a = 0; a < 3; ++a) {
      const double gx = gradient[2 * a][e], gy = gradient[2 * a + 1][e];
      B[0][2 * a] = gx;
      B[1][2 * a + 1] = gy;
      B[2][2 * a] = gy;
      B[2][2 * a + 1] = gx;
    }
    const double D[3][3] = {{lambda + 2 * mu, lambda, 0}, {lambda, lambda + 2 * mu, 0}, {0, 0, mu}};
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        double kij = 0;
        for (int r = 0; r < 3; ++r)
          for (int s = 0; s < 3; ++s) kij += B[r][i] * D[r][s] * B[s][j];
        const int di = dof[i / 2][e] + i % 2 - base, dj = dof[j / 2][e] + j % 2 - base;
        K(di, dj) += area[e] * kij;
      }
  }
  for (std::size_t n = 0; n < n_nodes; ++n) {
    const SpringBlock& s = springs[n];
    const auto i = static_cast<Eigen::Index>(2 * n);
    K(i, i) += s[0];
    K(i, i + 1) += s[1];
    K(i + 1, i) += s[1];
    K(i + 1, i + 1) += s[2];
  }
  Eigen::VectorXd scale(m);
  for (Eigen::Index i = 0; i < m; ++i) scale(i) = std::sqrt(inv_mass[static_cast<std::size_t>(i)]);
  const Eigen::MatrixXd A = scale.asDiagonal() * K * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(A, Eigen::EigenvaluesOnly);
  return solver.eigenvalues().maxCoeff();
}

}  // namespace ringfrag::fem
