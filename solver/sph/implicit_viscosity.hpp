#pragma once
// Backward-Euler step of the laminar viscous term (the Morris et al. 1997 form of Eq. 11's
// viscous part, with the viscosity of Eq. 21 taken from the last rates).
//
// Why: an explicit viscous term is stable only for dt <= 0.125 h^2 rho / mu. With Eq. 21 at
// eta0 = 1000 k (a near-ideal Bingham plug) that bound is a thousand times below the one of
// the yielded material, while the time to reach a steady flow is set by k: an explicit run
// needs ~1000 times the steps. Implicit in the viscous term alone (pressure and body force
// stay explicit, an operator split after the step's second kick), the step is set by the sound
// speed again.
//
// For every free fluid particle i, with c_ij >= 0 the pair coefficient of the explicit term
// (a_i = sum_j c_ij (v_j - v_i)) and the no-slip wall velocity v_w = 2 w_w - sum_k s_wk v_k
// (Adami et al. 2012: s_wk the wall's Shepard weights over the fluid), the step solves
//   v_i / dt - sum_j c_ij (v_j - v_i) - sum_w c_iw (v_w - v_i) = v_i^old / dt
// with the walls eliminated, so the mirrored velocity follows the solution rather than lagging
// it (a lagged mirror would shift the steady state by O(dt)). The system is not symmetric
// (the mirror couples i to the fluid around its walls), so it is solved by BiCGSTAB with a
// diagonal preconditioner (Eigen), one solve per velocity component, started from v^old.
// Every sum runs in a fixed order: the result does not depend on the thread count.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sphfdem {

struct ViscousCoupling {
  // Fluid particle i's neighbours in [start[i], start[i + 1]): index col (fluid < nf, wall
  // >= nf) and coefficient coef = c_ij [1/s].
  std::vector<std::size_t> start;
  std::vector<std::uint32_t> col;
  std::vector<double> coef;
  // Wall particle w's Shepard weights over the fluid, in [wall_start[w - nf], wall_start[w - nf + 1]).
  std::vector<std::size_t> wall_start;
  std::vector<std::uint32_t> wall_col;
  std::vector<double> wall_weight;
};

struct ImplicitViscosityStats {
  int iterations = 0;  // the largest over the three components
  double error = 0.0;  // the largest relative residual reached
  bool converged = true;
};

// v[0..2]: the velocity components of every particle (fluid first, walls after; the fluid's
// are replaced by the solution); w[0..2]: the prescribed velocity of every particle (walls);
// fixed[i] != 0: a fluid particle whose velocity is held (an inflow's guided particle).
ImplicitViscosityStats solve_implicit_viscosity(const ViscousCoupling& coupling, std::size_t fluid, double dt,
                                             const std::vector<char>& fixed, double* const v[3],
                                             const double* const w[3], double tolerance, int max_iterations);

}  // namespace sphfdem
