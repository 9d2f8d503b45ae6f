#pragma once
// Continuity, Bao et al. 2023 Eq. 10: drho_i/dt = sum_j m_j (v_i - v_j) . grad_i W_ij, with
// walls moving at their prescribed velocity; and the delta-SPH density diffusion of Molteni &
// Colagrossi 2009 (Comput. Phys. Commun. 180:861), 2 delta h c0 sum_j (rho_j - rho_i) F V_j,
// optionally less its hydrostatic part after Fourtakas et al. 2019 (Comput. Fluids 190:346):
// rho_j - rho_i - rho0 g.(x_j - x_i) / c0^2, linearised. The pair terms are evaluated inside a
// neighbour pass (the velocity gradient's, or the momentum's when nothing else needs one), so
// they are inline functions here, not a pass of their own.
#include "core/types.hpp"
#include "sph/rate_terms.hpp"

namespace sphfdem {

// m_j F (u . x_ij), u = v_i - v_j (v_j a wall's prescribed velocity), F = grad_factor(r).
inline double continuity_pair(double mj, double f, double ux, double uy, double uz, double dx, double dy, double dz) {
  return mj * f * (ux * dx + uy * dy + uz * dz);
}

// 2 delta h c0 (rho_j - rho_i - hydrostatic part) F, to be multiplied by V_j (fluid pairs only).
inline double density_diffusion_pair(const RateTerms& t, const Real3& g, double rhoj, double rhoi, double f, double dx,
                                     double dy, double dz) {
  const double hydro = -t.k_h * (g[0] * dx + g[1] * dy + g[2] * dz);
  return t.delta_term * 2.0 * (rhoj - rhoi - hydro) * f;
}

}  // namespace sphfdem
