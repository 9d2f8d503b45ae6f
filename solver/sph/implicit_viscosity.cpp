// Backward-Euler viscous step; see the header for the equations and why.
#include "sph/implicit_viscosity.hpp"

#include <algorithm>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

namespace sphfdem {

ImplicitViscosityStats solve_implicit_viscosity(const ViscousCoupling& cp, std::size_t nf, double dt,
                                             const std::vector<char>& fixed, double* const v[3],
                                             const double* const w[3], double tolerance, int max_iterations) {
  using SpMat = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  const double inv_dt = 1.0 / dt;
  // Rows in order, entries of a row in neighbour order: setFromTriplets sums duplicates in
  // the order given, so the matrix is the same on any thread count.
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(cp.coef.size() + nf);
  Eigen::MatrixXd rhs(static_cast<Eigen::Index>(nf), 3), guess(static_cast<Eigen::Index>(nf), 3);
  for (std::size_t i = 0; i < nf; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    for (int d = 0; d < 3; ++d) guess(r, d) = v[d][i];
    if (fixed[i]) {  // held: v_i = v_i^old
      triplets.emplace_back(r, r, 1.0);
      for (int d = 0; d < 3; ++d) rhs(r, d) = v[d][i];
      continue;
    }
    double diag = inv_dt;
    double b[3] = {inv_dt * v[0][i], inv_dt * v[1][i], inv_dt * v[2][i]};
    for (std::size_t k = cp.start[i]; k < cp.start[i + 1]; ++k) {
      const std::size_t j = cp.col[k];
      const double c = cp.coef[k];
      diag += c;
      if (j < nf) {
        if (fixed[j]) {
          for (int d = 0; d < 3; ++d) b[d] += c * v[d][j];
        } else {
          triplets.emplace_back(r, static_cast<Eigen::Index>(j), -c);
        }
        continue;
      }
      // a wall: c (2 w_w - sum_m s_wm v_m) on the right, the fluid part moved to the left
      for (int d = 0; d < 3; ++d) b[d] += 2.0 * c * w[d][j];
      const std::size_t wi = j - nf;
      for (std::size_t q = cp.wall_start[wi]; q < cp.wall_start[wi + 1]; ++q) {
        const std::size_t m = cp.wall_col[q];
        const double s = c * cp.wall_weight[q];
        if (fixed[m]) {
          for (int d = 0; d < 3; ++d) b[d] -= s * v[d][m];
        } else {
          triplets.emplace_back(r, static_cast<Eigen::Index>(m), s);
        }
      }
    }
    triplets.emplace_back(r, r, diag);
    for (int d = 0; d < 3; ++d) rhs(r, d) = b[d];
  }
  SpMat A(static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(nf));
  A.setFromTriplets(triplets.begin(), triplets.end());

  Eigen::BiCGSTAB<SpMat, Eigen::DiagonalPreconditioner<double>> solver;
  solver.setTolerance(tolerance);
  solver.setMaxIterations(max_iterations);
  solver.compute(A);
  ImplicitViscosityStats stats;
  for (int d = 0; d < 3; ++d) {
    const Eigen::VectorXd x = solver.solveWithGuess(rhs.col(d), guess.col(d));
    stats.iterations = std::max(stats.iterations, static_cast<int>(solver.iterations()));
    stats.error = std::max(stats.error, solver.error());
    if (solver.info() != Eigen::Success) stats.converged = false;
    for (std::size_t i = 0; i < nf; ++i) v[d][i] = x(static_cast<Eigen::Index>(i));
  }
  return stats;
}

}  // namespace sphfdem
