#pragma once
// The first neighbour pass of the rates: the velocity gradient and its correction, and from it
// the shear rate and the viscosity of Eq. 21 (Bao et al. 2023), with continuity (Eq. 10, see
// sph/continuity.hpp) on the way.
//  - The gradient G_i = sum_j V_j (v_j - v_i) (x) grad W_ij is corrected by the first moment
//    B = -sum_j V_j F x_ij (x) x_ij, G <- G B^-1, which makes it exact for linear fields
//    (Bonet & Lok 1999, Comput. Methods Appl. Mech. Eng. 180:97).
//  - Morris' Laplacian is renormalised by 3 / tr M, M = -sum V_j F r^4 / (r^2 + eta^2), or by
//    the tensor of sph/laplacian_correction.hpp (after Fatehi & Manzari 2011), exact for
//    quadratic fields; the pressure gradient and the divergence by 3 / tr B.
// Corrections apply only where the kernel support is nearly full (tr B >= 2.4 of 3).
// Every sum is over pairs visited once (sph/pair_schedule.hpp): a fluid pair adds to both
// particles' sums (the other's volume in each), then each particle's sums become its gradient.
#include "sph/neighbour_grid.hpp"
#include "sph/particle_arrays.hpp"
#include "sph/pair_schedule.hpp"
#include "sph/rate_terms.hpp"
#include "sph/viscoplastic_flow.hpp"

namespace sphfdem {

// Fills drho, shear_rate, mu, laplacian_scale and gradient_scale of the fluid, and in `work`
// the correction tensors (terms.tensor), the velocity gradients (terms.pair_rate), the implicit
// coupling's row lengths (terms.implicit) and the density diffusion's power (terms.budget).
// Returns the number of pairs visited. Does nothing when terms.fused.
template <class K>
long long velocity_gradient_and_continuity(ParticleArrays& P, const PairGrids& grids, const K& kernel,
                                           const RateTerms& terms, const ViscoplasticFlow& material,
                                           const ViscousVelocity& viscous_velocity, RateWork& work);

}  // namespace sphfdem
