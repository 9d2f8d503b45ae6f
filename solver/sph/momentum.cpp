#include "sph/momentum.hpp"

#include <algorithm>
#include <cmath>

#include "sph/continuity.hpp"
#include "sph/kernel.hpp"
#include "sph/laplacian_correction.hpp"
#include "sph/pair_shear_rate.hpp"

namespace sphfdem {

template <class K>
MomentumResult momentum(ParticleArrays& P, const NeighbourGrid& grid_, const K& kernel, const RateTerms& terms,
                        const ViscoplasticFlow& material, const ViscousVelocity& viscous_velocity, RateWork& work) {
  const long nf = static_cast<long>(P.fluid);
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  const double h = terms.h, eta2 = terms.eta2;
  const double alpha = terms.alpha;
  const double delta_term = terms.delta_term;
  const Real3 g = terms.g;
  const double* gvx = viscous_velocity.x;
  const double* gvy = viscous_velocity.y;
  const double* gvz = viscous_velocity.z;
  const bool fused = terms.fused, viscous = terms.viscous, tensor = terms.tensor, implicit = terms.implicit;
  const bool pair_rate = terms.pair_rate, budget = terms.budget, energy = terms.energy;
  const std::int64_t carried_begin_ = terms.carried_begin, carried_end_ = terms.carried_end;
  const double* lap_tensor = work.lap_tensor.data();
  const double* grad_v = work.grad_v.data();
  const double* sound = work.sound.data();
  const double* prho2 = work.prho2.data();
  const ViscousCoupling& coupling_ = work.coupling;
  std::uint32_t* visc_col = work.coupling.col.data();
  double* visc_coef = work.coupling.coef.data();
  double* power_visc_ = work.power_visc.data();
  double* power_av_ = work.power_av.data();
  double* power_wall_ = work.power_wall.data();
  double* power_delta_ = work.power_delta.data();
  long long pairs = 0;
  // The largest pair viscosity (pair_shear_rate) for the explicit viscous step bound (an
  // implicit run has no such bound and skips it): the larger of the secant mu and the tangent
  // d tau / d gamma_dot. A pair's force is then tau of its own rate, whose stiffness is the
  // tangent: with Eq. 21 above yield that is k, above the secant mu where eta0 < k. Bounded by
  // the secant alone, the paper-shape channel ran at 1.8 times its stable viscous step and
  // settled 1.3 % slow at 20 rows (0.74 % at a step 3 times smaller, as the harmonic mean's 0.69 %).
  double pair_mu_max = 0.0;
  if (fused) {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < nf; ++i) P.laplacian_scale[i] = P.gradient_scale[i] = 1.0;
  }
#pragma omp parallel for schedule(static) reduction(+ : pairs) reduction(max : pair_mu_max)
  for (long i = 0; i < nf; ++i) {
    const double vxi = P.vx[i], vyi = P.vy[i], vzi = P.vz[i], rhoi = P.rho[i];
    const double pi_term = P.p[i] / (rhoi * rhoi), ci = sound[i], li = P.laplacian_scale[i];
    const double gi = P.gradient_scale[i];
    double axi = 0.0, ayi = 0.0, azi = 0.0, dei = 0.0, drho = 0.0;
    double visc_power = 0.0, av_power = 0.0, wall_power = 0.0, ddelta = 0.0;  // energy budget only
    long count = 0;
    std::size_t slot = implicit ? coupling_.start[i] : 0;
    // always_inline: the pair body is large, and a call per pair costs a fifth of the step.
    grid_.for_each_neighbour(x[i], y[i], z[i], x, y, z, [&](std::uint32_t j, double dx, double dy, double dz, double r2)
                                                            __attribute__((always_inline)) {
      if (static_cast<long>(j) == i) return;
      const bool wall = static_cast<long>(j) >= nf;
      const double f = kernel.grad_factor(std::sqrt(r2));
      const double rhoj = P.rho[j], mj = P.mass[j];
      if (fused) {
        ++count;
        const double cvx = wall ? P.wx[j] : P.vx[j], cvy = wall ? P.wy[j] : P.vy[j], cvz = wall ? P.wz[j] : P.vz[j];
        drho += continuity_pair(mj, f, vxi - cvx, vyi - cvy, vzi - cvz, dx, dy, dz);
        if (!wall && delta_term > 0.0) {
          const double dd = density_diffusion_pair(terms, g, rhoj, rhoi, f, dx, dy, dz) * mj / rhoj;
          drho -= dd;
          ddelta -= dd;
        }
      }
      const double vx = vxi - P.vx[j], vy = vyi - P.vy[j], vz = vzi - P.vz[j];
      const double vdotr = vx * dx + vy * dy + vz * dz;
      double pij = pi_term + prho2[j];
      double av = 0.0;
      if (alpha > 0.0) {
        // Monaghan's term acts on approaching pairs only. Half the pairs approach, at random, so
        // a branch on vdotr < 0 mispredicts often; min(vdotr, 0) gives the term exactly zero
        // (and pij unchanged) for the others without one.
        const double muij = h * std::min(vdotr, 0.0) / (r2 + eta2);
        const double cj = sound[j];  // every particle has one, walls included
        const double cbar = 0.5 * (ci + (wall ? ci : cj));
        av = -alpha * cbar * muij / (0.5 * (rhoi + rhoj));
        pij += av;
      }
      // symmetric: momentum kept. The fused pass has no corrections (every scale is 1, and so
      // is their mean, exactly): it skips the load.
      const double gscale = fused ? 1.0 : 0.5 * (gi + (wall ? gi : P.gradient_scale[j]));
      const double pf = -mj * pij * f * gscale;
      axi += pf * dx;
      ayi += pf * dy;
      azi += pf * dz;
      // A wall carried by a structure hands the pair's reaction to it: the power that reaches
      // the structure, -(its force on i).w_j, is in the structure's energy, so the flow's side
      // of the budget takes the pair's terms on the velocity relative to the wall, v_i - w_j.
      const bool carried = budget && wall && P.id[j] >= carried_begin_ && P.id[j] < carried_end_;
      const double rvx = carried ? vxi - P.wx[j] : vxi, rvy = carried ? vyi - P.wy[j] : vyi,
                   rvz = carried ? vzi - P.wz[j] : vzi;
      if (budget) {
        // v_i . (this pair's terms); the wall pair's pressure work with its continuity share:
        // -m_j F g (p_w/rho_w^2 v_i.x_ij + p_i/rho_i^2 w_j.x_ij) (walls are not in the energy),
        // or for a carried wall -m_j F g p_w/rho_w^2 (v_i - w_j).x_ij.
        av_power += -mj * av * f * gscale * (rvx * dx + rvy * dy + rvz * dz);
        if (carried)
          wall_power += -mj * f * gscale * prho2[j] * (rvx * dx + rvy * dy + rvz * dz);
        else if (wall)
          wall_power += -mj * f * gscale *
                        (prho2[j] * (vxi * dx + vyi * dy + vzi * dz) + pi_term * (P.wx[j] * dx + P.wy[j] * dy + P.wz[j] * dz));
      }
      if (viscous) {
        // r^2 with its renormalisation, the pair's mean so that momentum is kept: the scalar
        // (3 / tr M) r^2, or the tensor's x^T A x.
        double weight;
        if (tensor) {
          const double qi = quadratic_form(lap_tensor + 6 * i, dx, dy, dz);
          weight = wall ? qi : 0.5 * (qi + quadratic_form(lap_tensor + 6 * static_cast<long>(j), dx, dy, dz));
        } else {
          weight = 0.5 * (li + (wall ? li : P.laplacian_scale[j])) * r2;
        }
        // Twice the pair's viscosity, the material's pair term (sph/viscoplastic_flow.hpp). A
        // wall takes i's.
        double mu2;
        if (wall) {
          mu2 = P.mu[i] + P.mu[i];
        } else if (pair_rate) {
          const double rate = pair_shear_rate(grad_v + 9 * i, grad_v + 9 * static_cast<long>(j), dx, dy, dz, r2,
                                              gvx[i] - gvx[j], gvy[i] - gvy[j], gvz[i] - gvz[j]);
          mu2 = material.pair_viscosity2_at_rate(rate, 0.5 * (P.p[i] + P.p[j]), implicit ? nullptr : &pair_mu_max);
        } else {
          mu2 = material.pair_viscosity2(P.mu[i], P.mu[j]);
        }
        const double vf = weight * mj * mu2 * f / (rhoi * rhoj * (r2 + eta2));
        if (implicit) {
          visc_col[slot] = j, visc_coef[slot] = -vf;  // a_i = sum_j (-vf) (v_j - v_i)
          ++slot;
        } else {
          axi += vf * vx;
          ayi += vf * vy;
          azi += vf * vz;
          if (budget) visc_power += vf * (rvx * vx + rvy * vy + rvz * vz);
        }
      }
      if (energy) dei += 0.5 * mj * pij * vdotr * f * gscale;
    });
    P.ax[i] = axi + g[0];
    P.ay[i] = ayi + g[1];
    P.az[i] = azi + g[2];
    P.de[i] = dei;
    if (fused) P.drho[i] = drho;
    if (budget) {
      const double m = P.mass[i];
      power_visc_[i] = m * visc_power;
      power_av_[i] = m * av_power;
      power_wall_[i] = m * wall_power;
      if (fused) power_delta_[i] = m * pi_term * ddelta;
    }
    pairs += count;
  }
  return {pairs, pair_mu_max};
}

template MomentumResult momentum(ParticleArrays&, const NeighbourGrid&, const CubicSplineKernel&, const RateTerms&,
                                 const ViscoplasticFlow&, const ViscousVelocity&, RateWork&);
template MomentumResult momentum(ParticleArrays&, const NeighbourGrid&, const WendlandC2Kernel&, const RateTerms&,
                                 const ViscoplasticFlow&, const ViscousVelocity&, RateWork&);

}  // namespace sphfdem
