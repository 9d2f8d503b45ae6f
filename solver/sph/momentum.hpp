#pragma once
// The second neighbour pass of the rates: momentum, Bao et al. 2023 Eq. 11, and the internal
// energy, Eq. 12, where the EOS needs it.
//  - Pressure: the symmetric form -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij, which
//    keeps momentum, scaled by the pair's mean gradient correction (sph/velocity_gradient.hpp).
//  - Viscous: Morris, Fox & Zhu 1997 (J. Comput. Phys. 136:214), sum_j m_j (mu_i + mu_j)
//    x_ij . grad_i W_ij / (rho_i rho_j (r^2 + eta^2)) v_ij, with the pair's viscosity the
//    harmonic mean of the particles' (Eq. 21) or Eq. 21 at the pair's own shear rate
//    (sph/pair_shear_rate.hpp), and r^2 renormalised.
//  - Artificial viscosity: Monaghan 1992 (Annu. Rev. Astron. Astrophys. 30:543) on
//    approaching pairs.
//  - The body force; continuity (sph/continuity.hpp) here when no other pass needs neighbours.
// Every fluid pair's terms are computed once and applied to both particles with opposite signs
// (the pair's masses swapped), in the thread-independent order of sph/pair_schedule.hpp: half
// the work of a gather over each particle's neighbours, and momentum kept pair by pair.
#include "sph/neighbour_grid.hpp"
#include "sph/pair_schedule.hpp"
#include "sph/particle_arrays.hpp"
#include "sph/rate_terms.hpp"
#include "sph/viscoplastic_flow.hpp"

namespace sphfdem {

struct MomentumResult {
  long long pairs = 0;       // pairs visited by the fused continuity (each pair of fluid particles twice: once a side)
  double pair_mu_max = 0.0;  // the largest pair viscosity, secant or tangent (pair_rate, explicit)
};

// Fills ax, ay, az and de of the fluid (and drho when terms.fused), the implicit coupling's
// coefficients (terms.implicit) and the budget's powers (terms.budget, added to the zeroed
// arrays). work.sound and work.prho2 must hold every particle's (sph/particle_eos.hpp).
template <class K>
MomentumResult momentum(ParticleArrays& P, const PairGrids& grids, const K& kernel, const RateTerms& terms,
                        const ViscoplasticFlow& material, const ViscousVelocity& viscous_velocity, RateWork& work);

}  // namespace sphfdem
