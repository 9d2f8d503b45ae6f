#include "sph/momentum.hpp"

#include <algorithm>
#include <cmath>

#include "sph/continuity.hpp"
#include "sph/granular_flow.hpp"
#include "sph/kernel.hpp"
#include "sph/laplacian_correction.hpp"
#include "sph/pair_scalars.hpp"
#include "sph/pair_shear_rate.hpp"
#include "sph/wall_friction.hpp"

namespace sphfdem {

namespace {

// The pass compiled for each combination of the terms that shape the pair body most (the fused
// continuity, the viscous term and its tensor, the budget's powers): with them constants, the
// compiler drops what a scene does not use from the innermost loop instead of testing it at
// every pair.
template <class K, bool fused, bool viscous, bool tensor, bool budget, bool stress = false, bool friction = false>
MomentumResult momentum_pass(ParticleArrays& P, const PairGrids& grids, const K& kernel, const RateTerms& terms,
                             const ViscoplasticFlow& material, const ViscousVelocity& viscous_velocity, RateWork& work) {
  const long nf = static_cast<long>(P.fluid);
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  const double* vx_ = P.vx.data();
  const double* vy_ = P.vy.data();
  const double* vz_ = P.vz.data();
  const double* rho_ = P.rho.data();
  const double* mass_ = P.mass.data();
  const double* mu_ = P.mu.data();
  const double* p_ = P.p.data();
  const double* lscale_ = P.laplacian_scale.data();
  const double* gscale_ = P.gradient_scale.data();
  double* ax_ = P.ax.data();
  double* ay_ = P.ay.data();
  double* az_ = P.az.data();
  double* de_ = P.de.data();
  double* drho_ = P.drho.data();
  const double h = terms.h, eta2 = terms.eta2;
  const double alpha = terms.alpha;
  const double delta_term = terms.delta_term;
  const Real3 g = terms.g;
  const double* gvx = viscous_velocity.x;
  const double* gvy = viscous_velocity.y;
  const double* gvz = viscous_velocity.z;
  const bool implicit = terms.implicit;
  const bool pair_rate = terms.pair_rate, energy = terms.energy;
  const std::int64_t carried_begin_ = terms.carried_begin, carried_end_ = terms.carried_end;
  const double* lap_tensor = work.lap_tensor.data();
  const double* grad_v = work.grad_v.data();
  const double* sound = work.sound.data();
  const double* volume = work.volume.data();
  const double* prho2 = work.prho2.data();
  // A soil's deviator and artificial stress (sph/granular_flow.hpp).
  const double* sterm = work.stress_term.data();
  const double* art = work.artificial.data();
  const bool artificial = stress && !work.artificial.empty();
  const std::uint8_t* tension = work.tension.data();
  const double art_n = terms.artificial_stress_exponent, inv_wdp = terms.w_dp > 0.0 ? 1.0 / terms.w_dp : 0.0;
  // Coulomb walls (sph/wall_friction.hpp): mu per wall, and the friction's fields per particle.
  const double* wall_mu = work.wall_mu.data();
  double* fr[WallFrictionFields::count] = {};
  if (friction)
    for (std::size_t k = 0; k < WallFrictionFields::count; ++k) fr[k] = P.material[terms.friction_field + k].values.data();
  std::uint32_t* visc_col = work.coupling.col.data();
  double* visc_coef = work.coupling.coef.data();
  if (implicit) work.cursor.assign(work.coupling.start.begin(), work.coupling.start.end() - 1);
  std::size_t* cursor = work.cursor.data();
  double* power_visc_ = work.power_visc.data();
  double* power_av_ = work.power_av.data();
  double* power_wall_ = work.power_wall.data();
  double* power_delta_ = work.power_delta.data();
  const GradFactorConstants kernel_constants = grad_factor_constants(kernel);
  const NeighbourGrid& fluid_grid = grids.fluid;
  const NeighbourGrid* wall_grid = grids.walls;
  const std::uint32_t* sorted = fluid_grid.sorted().data();
  // Sleeping deposits (SphSystem::mark_sleepers): pairs of two sleepers are skipped (neither
  // moves), and an idle sleeper has no other pair.
  const std::uint8_t* asleep = work.asleep.empty() ? nullptr : work.asleep.data();
  const std::uint8_t* idle = work.idle.data();
  // What a pair reads of j, packed into one cache line, and what it adds to j, packed as well:
  // the pass reads j's fields from eight arrays otherwise, and their base pointers did not fit
  // the registers. The same values in the same order of operations: the same bits.
  work.pair_in.resize(static_cast<std::size_t>(nf));
  work.pair_out.resize(static_cast<std::size_t>(nf));
  PairIn* in = work.pair_in.data();
  PairOut* out = work.pair_out.data();
  // Both sides of a pair add to these: they start at zero.
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) {
    in[i] = {vx_[i], vy_[i], vz_[i], rho_[i], mass_[i], prho2[i], sound[i], volume[i]};
    out[i] = {0.0, 0.0, 0.0, 0.0};
    de_[i] = 0.0;
    if (fused) P.laplacian_scale[i] = P.gradient_scale[i] = 1.0;
  }
  // Per slab: the pairs counted, and the largest pair viscosity (pair_shear_rate) for the
  // explicit viscous step bound (an implicit run has no such bound and skips it): the larger of
  // the secant mu and the tangent d tau / d gamma_dot. A pair's force is then tau of its own
  // rate, whose stiffness is the tangent: with Eq. 21 above yield that is k, above the secant mu
  // where eta0 < k. Bounded by the secant alone, the paper-shape channel ran at 1.8 times its
  // stable viscous step and settled 1.3 % slow at 20 rows (0.74 % at a step 3 times smaller, as
  // the harmonic mean's 0.69 %).
  // A cache line each: the slabs running at once on other threads update theirs for every
  // particle, and packed side by side the lines went back and forth between the cores.
  struct alignas(64) SlabTally {
    long long pairs = 0;
    double mu = 0.0;
  };
  std::array<SlabTally, PairSchedule::max_slabs> slab_tally{};
  // The stencils of the last cell each slab visited, in the fluid's grid and the walls'.
  std::array<NeighbourGrid::StencilCache, PairSchedule::max_slabs> fluid_stencil, wall_stencil;
  grids.schedule.run([&](std::uint32_t s, int slab) {
    const long i = sorted[s];
    const bool sleeper = asleep && asleep[i];
    if (sleeper && idle[i]) return;
    const double vxi = vx_[i], vyi = vy_[i], vzi = vz_[i], rhoi = rho_[i], mi = mass_[i], voli = volume[i];
    const double pi_term = prho2[i], ci = sound[i], li = lscale_[i];  // p_i / rho_i^2, once per particle
    const double gi = gscale_[i];
    double axi = 0.0, ayi = 0.0, azi = 0.0, dei = 0.0, drho = 0.0;
    double visc_power = 0.0, av_power = 0.0, wall_power = 0.0, ddelta = 0.0;  // energy budget only
    long count = 0;
    double mu_max = 0.0;
    // Coulomb walls: their pairs' acceleration of i, the same times each wall's mu, the sum
    // |grad W| x_iw (the normal, from the walls to i) and the walls' velocity by that weight.
    double fwx = 0.0, fwy = 0.0, fwz = 0.0, mfx = 0.0, mfy = 0.0, mfz = 0.0, nx = 0.0, ny = 0.0, nz = 0.0;
    double nw = 0.0, wvx = 0.0, wvy = 0.0, wvz = 0.0;
    std::size_t slot = implicit ? cursor[i] : 0;
    double pair_f[NeighbourGrid::buffer_capacity], pair_vdotr[NeighbourGrid::buffer_capacity],
        pair_av[NeighbourGrid::buffer_capacity];
    // Fluid pairs, each once: i's share here, j's added to its arrays (j sorts after i), a
    // buffer of neighbours at a time: first the buffer's square roots and divisions in one
    // vector loop (sph/pair_scalars.hpp: F, v_ij . x_ij and Monaghan's term, the bits the pair
    // body computed itself before), then the pairs one by one in the neighbours' order.
    // always_inline: the pair body is large, and a call per pair costs a fifth of the step.
    fluid_grid.for_each_later_neighbour_batch(s, x, y, z, [&](int nb, const std::uint32_t* bq, const double* bx,
                                                              const double* by, const double* bz, const double* br2)
                                                              __attribute__((always_inline)) {
      pair_scalars({in, bq, bx, by, bz, br2, vxi, vyi, vzi, rhoi, ci, kernel_constants, alpha, h, eta2}, nb,
                   {pair_f, pair_vdotr, pair_av});
      for (int t = 0; t < nb; ++t) {
        const std::uint32_t j = bq[t];
        if (sleeper && asleep[j]) continue;
        const double dx = bx[t], dy = by[t], dz = bz[t], r2 = br2[t];
        const PairIn& J = in[j];
        PairOut& O = out[j];
        const double f = pair_f[t];
        const double rhoj = J.rho, mj = J.m;
        const double vx = vxi - J.vx, vy = vyi - J.vy, vz = vzi - J.vz;
        const double vdotr = pair_vdotr[t];  // the same from j's side: v_ji . x_ji
        if (fused) {
          count += 2;
          drho += mj * f * vdotr;
          O.drho += mi * f * vdotr;
          if (delta_term > 0.0) {
            // antisymmetric: j's difference is -d, exactly
            const double d = density_diffusion_pair(terms, g, rhoj, rhoi, f, dx, dy, dz);
            const double ddi = d * J.vol, ddj = -d * voli;
            drho -= ddi;
            O.drho -= ddj;
            if (budget) {
              ddelta -= ddi;
              power_delta_[j] -= mj * J.prho2 * ddj;
            }
          }
        }
        double pij = pi_term + J.prho2;
        double av = 0.0;
        if (alpha > 0.0) {
          // Monaghan's term acts on approaching pairs only. Half the pairs approach, at random, so
          // a branch on vdotr < 0 mispredicts often; min(vdotr, 0) gives the term exactly zero
          // (and pij unchanged) for the others without one.
          // -alpha cbar mu_ij / rhobar, mu_ij = h min(v.x, 0) / (r^2 + eta^2), in one division
          // (sph/pair_scalars_loop.inc)
          av = pair_av[t];
          pij += av;
        }
        // symmetric: momentum kept. The fused pass has no corrections (every scale is 1, and so
        // is their mean, exactly): it skips the load.
        const double gscale = fused ? 1.0 : 0.5 * (gi + gscale_[j]);
        const double q = pij * f * gscale;
        const double pfi = -mj * q, pfj = mi * q;  // along x_ij; x_ji = -x_ij for j
        axi += pfi * dx;
        ayi += pfi * dy;
        azi += pfi * dz;
        O.ax += pfj * dx;
        O.ay += pfj * dy;
        O.az += pfj * dz;
        if (stress) {
          // (s_i / rho_i^2 + s_j / rho_j^2 + (R_i + R_j) f^n) . grad W, Bui et al. 2008 Eq. 25
          const bool art_pair = artificial && (tension[i] | tension[j]);
          const double fn = art_pair ? std::pow(kernel.w(std::sqrt(r2)) * inv_wdp, art_n) : 0.0;
          double tr[3];
          soil_pair_traction(sterm + 6 * i, sterm + 6 * static_cast<long>(j), art_pair ? art + 6 * i : nullptr,
                             art_pair ? art + 6 * static_cast<long>(j) : nullptr, fn, dx, dy, dz, tr);
          const double c = f * gscale;
          const double tx = tr[0] * c, ty = tr[1] * c, tz = tr[2] * c;
          axi += mj * tx;
          ayi += mj * ty;
          azi += mj * tz;
          O.ax -= mi * tx;
          O.ay -= mi * ty;
          O.az -= mi * tz;
        }
        if (budget && asleep && (sleeper || asleep[j])) {
          // A sleeper's density does not change: the pressure work through it on the awake one is
          // booked as a boundary's, -m_a m_s p_s / rho_s^2 F g v_a . x_as, as a fixed wall's
          // (its continuity share on the awake side is in the awake one's density).
          if (sleeper)
            power_wall_[j] += mj * mi * pi_term * f * gscale * (J.vx * dx + J.vy * dy + J.vz * dz);
          else
            wall_power += -mj * f * gscale * J.prho2 * (vxi * dx + vyi * dy + vzi * dz);
        }
        if (budget) {
          // v . (this pair's artificial term) for each side
          const double avq = av * f * gscale;
          av_power += -mj * avq * (vxi * dx + vyi * dy + vzi * dz);
          power_av_[j] += mj * mi * avq * (J.vx * dx + J.vy * dy + J.vz * dz);
        }
        if (viscous) {
          // r^2 with its renormalisation, the pair's mean so that momentum is kept: the scalar
          // (3 / tr M) r^2, or the tensor's x^T A x.
          const double weight =
              tensor ? 0.5 * (quadratic_form(lap_tensor + 6 * i, dx, dy, dz) +
                              quadratic_form(lap_tensor + 6 * static_cast<long>(j), dx, dy, dz))
                     : 0.5 * (li + lscale_[j]) * r2;
          // Twice the pair's viscosity, the material's pair term (sph/viscoplastic_flow.hpp).
          double mu2;
          if (pair_rate) {
            const double rate = pair_shear_rate(grad_v + 9 * i, grad_v + 9 * static_cast<long>(j), dx, dy, dz, r2,
                                                gvx[i] - gvx[j], gvy[i] - gvy[j], gvz[i] - gvz[j]);
            mu2 = material.pair_viscosity2_at_rate(rate, 0.5 * (p_[i] + p_[j]), implicit ? nullptr : &mu_max);
          } else {
            mu2 = material.pair_viscosity2(mu_[i], mu_[j]);
          }
          const double c = weight * mu2 * f / (rhoi * rhoj * (r2 + eta2));
          const double vfi = c * mj, vfj = c * mi;
          if (implicit) {
            // a_i = sum_j (-vf) (v_j - v_i), and the same in j's row
            visc_col[slot] = j, visc_coef[slot] = -vfi;
            ++slot;
            const std::size_t sj = cursor[j]++;
            visc_col[sj] = static_cast<std::uint32_t>(i), visc_coef[sj] = -vfj;
          } else {
            axi += vfi * vx;
            ayi += vfi * vy;
            azi += vfi * vz;
            O.ax -= vfj * vx;
            O.ay -= vfj * vy;
            O.az -= vfj * vz;
            if (budget) {
              visc_power += vfi * (vxi * vx + vyi * vy + vzi * vz);
              power_visc_[j] -= J.m * vfj * (J.vx * vx + J.vy * vy + J.vz * vz);
            }
          }
        }
        if (energy) {
          const double e = 0.5 * pij * vdotr * f * gscale;
          dei += mj * e;
          de_[j] += mi * e;
        }
      }
    }, &fluid_stencil[slab]);
    // Wall pairs: i's share only (walls take no rates; their reactions are wall_reactions'). A
    // sleeper takes none: its rates are set to zero.
    if (wall_grid && !sleeper && !wall_grid->surely_empty_near(x[i], y[i], z[i])) {
      // a buffer at a time, the gradient factors in one vector loop, as for the fluid pairs
      wall_grid->for_each_neighbour_batch(x[i], y[i], z[i], x + nf, y + nf, z + nf,
                                          [&](int nb, const std::uint32_t* bq, const double* bx, const double* by,
                                              const double* bz, const double* br2) __attribute__((always_inline)) {
        gradient_factors(kernel_constants, br2, nb, pair_f);
        for (int t = 0; t < nb; ++t) {
          const std::uint32_t jw = bq[t];
          const double dx = bx[t], dy = by[t], dz = bz[t], r2 = br2[t];
          const long j = nf + static_cast<long>(jw);
          const double f = pair_f[t];
          const double rhoj = rho_[j], mj = mass_[j];
          if (fused) {
            ++count;
            drho += continuity_pair(mj, f, vxi - P.wx[j], vyi - P.wy[j], vzi - P.wz[j], dx, dy, dz);
          }
          const double vx = vxi - vx_[j], vy = vyi - vy_[j], vz = vzi - vz_[j];
          const double vdotr = vx * dx + vy * dy + vz * dz;
          double pij = pi_term + prho2[j];
          double av = 0.0;
          if (alpha > 0.0) {
            av = -alpha * ci * h * std::min(vdotr, 0.0) / ((r2 + eta2) * (0.5 * (rhoi + rhoj)));  // a wall takes i's c
            pij += av;
          }
          const double gscale = fused ? 1.0 : gi;  // a wall takes i's correction
          const double pf = -mj * pij * f * gscale;
          axi += pf * dx;
          ayi += pf * dy;
          azi += pf * dz;
          if (stress) {
            // the wall's deviator is the soil's nearby (granular_flow.cpp); no artificial stress of its own
            const bool art_pair = artificial && tension[i];
            const double fn = art_pair ? std::pow(kernel.w(std::sqrt(r2)) * inv_wdp, art_n) : 0.0;
            double tr[3];
            soil_pair_traction(sterm + 6 * i, sterm + 6 * j, art_pair ? art + 6 * i : nullptr, nullptr, fn, dx, dy, dz, tr);
            const double c = mj * f * gscale;
            axi += tr[0] * c;
            ayi += tr[1] * c;
            azi += tr[2] * c;
            if (friction) {
              const double mu = wall_mu[jw];
              if (mu >= 0.0) {
                const double px = pf * dx + tr[0] * c, py = pf * dy + tr[1] * c, pz = pf * dz + tr[2] * c;
                fwx += px, fwy += py, fwz += pz;
                mfx += mu * px, mfy += mu * py, mfz += mu * pz;
                const double wgt = -f;  // |grad W| / r
                nx += wgt * dx, ny += wgt * dy, nz += wgt * dz;
                nw += wgt, wvx += wgt * P.wx[j], wvy += wgt * P.wy[j], wvz += wgt * P.wz[j];
              }
            }
          }
          // A wall carried by a structure hands the pair's reaction to it: the power that reaches
          // the structure, -(its force on i).w_j, is in the structure's energy, so the flow's side
          // of the budget takes the pair's terms on the velocity relative to the wall, v_i - w_j.
          const bool carried = budget && P.id[j] >= carried_begin_ && P.id[j] < carried_end_;
          const double rvx = carried ? vxi - P.wx[j] : vxi, rvy = carried ? vyi - P.wy[j] : vyi,
                       rvz = carried ? vzi - P.wz[j] : vzi;
          if (budget) {
            // v_i . (this pair's terms); the wall pair's pressure work with its continuity share:
            // -m_j F g (p_w/rho_w^2 v_i.x_ij + p_i/rho_i^2 w_j.x_ij) (walls are not in the energy),
            // or for a carried wall -m_j F g p_w/rho_w^2 (v_i - w_j).x_ij.
            av_power += -mj * av * f * gscale * (rvx * dx + rvy * dy + rvz * dz);
            if (carried)
              wall_power += -mj * f * gscale * prho2[j] * (rvx * dx + rvy * dy + rvz * dz);
            else
              wall_power += -mj * f * gscale *
                            (prho2[j] * (vxi * dx + vyi * dy + vzi * dz) + pi_term * (P.wx[j] * dx + P.wy[j] * dy + P.wz[j] * dz));
          }
          if (viscous) {
            const double weight = tensor ? quadratic_form(lap_tensor + 6 * i, dx, dy, dz) : li * r2;
            const double mu2 = mu_[i] + mu_[i];  // a wall takes i's viscosity
            const double vf = weight * mj * mu2 * f / (rhoi * rhoj * (r2 + eta2));
            if (implicit) {
              visc_col[slot] = static_cast<std::uint32_t>(j), visc_coef[slot] = -vf;
              ++slot;
            } else {
              axi += vf * vx;
              ayi += vf * vy;
              azi += vf * vz;
              if (budget) visc_power += vf * (rvx * vx + rvy * vy + rvz * vz);
            }
          }
          if (energy) dei += 0.5 * mj * pij * vdotr * f * gscale;
        }
      }, &wall_stencil[slab]);
    }
    if (friction) {
      // mu N / m: the walls' push along the normal; a wall that pulls holds nothing by friction.
      const double nn = std::sqrt(nx * nx + ny * ny + nz * nz);
      const double ux = nn > 0.0 ? nx / nn : 0.0, uy = nn > 0.0 ? ny / nn : 0.0, uz = nn > 0.0 ? nz / nn : 0.0;
      fr[0][i] = ux, fr[1][i] = uy, fr[2][i] = uz;
      const double along = fwx * ux + fwy * uy + fwz * uz;
      fr[3][i] = along > 0.0 ? std::max(0.0, mfx * ux + mfy * uy + mfz * uz) : 0.0;
      fr[4][i] = nw > 0.0 ? wvx / nw : 0.0, fr[5][i] = nw > 0.0 ? wvy / nw : 0.0, fr[6][i] = nw > 0.0 ? wvz / nw : 0.0;
    }
    if (implicit) cursor[i] = slot;
    out[i].ax += axi;
    out[i].ay += ayi;
    out[i].az += azi;
    de_[i] += dei;
    if (fused) out[i].drho += drho;
    if (budget) {
      power_visc_[i] += mi * visc_power;
      power_av_[i] += mi * av_power;
      power_wall_[i] += mi * wall_power;
      if (fused) power_delta_[i] += mi * pi_term * ddelta;
    }
    slab_tally[slab].pairs += count;
    slab_tally[slab].mu = std::max(slab_tally[slab].mu, mu_max);
  });
  const double zeta = terms.damping;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) {
    ax_[i] = out[i].ax, ay_[i] = out[i].ay, az_[i] = out[i].az;
    if (fused) drho_[i] = out[i].drho;
    ax_[i] += g[0];
    ay_[i] += g[1];
    az_[i] += g[2];
    if (zeta > 0.0) ax_[i] -= zeta * vx_[i], ay_[i] -= zeta * vy_[i], az_[i] -= zeta * vz_[i];
  }
  MomentumResult r;
  for (std::size_t k = 0; k < grids.schedule.slabs(); ++k) {
    r.pairs += slab_tally[k].pairs;
    r.pair_mu_max = std::max(r.pair_mu_max, slab_tally[k].mu);
  }
  return r;
}

}  // namespace

template <class K>
MomentumResult momentum(ParticleArrays& P, const PairGrids& grids, const K& kernel, const RateTerms& terms,
                        const ViscoplasticFlow& material, const ViscousVelocity& viscous_velocity, RateWork& work) {
  const auto pass = [&]<bool fused, bool viscous, bool tensor>() {
    return terms.budget ? momentum_pass<K, fused, viscous, tensor, true>(P, grids, kernel, terms, material, viscous_velocity, work)
                        : momentum_pass<K, fused, viscous, tensor, false>(P, grids, kernel, terms, material, viscous_velocity, work);
  };
  if (terms.stress) {
    // A soil: inviscid, with the deviator's term; kernel correction as the scene says (the
    // velocity gradient the stress follows needs the gradient pass anyway).
    if (terms.wall_friction)
      return terms.budget ? momentum_pass<K, false, false, false, true, true, true>(P, grids, kernel, terms, material, viscous_velocity, work)
                          : momentum_pass<K, false, false, false, false, true, true>(P, grids, kernel, terms, material, viscous_velocity, work);
    return terms.budget ? momentum_pass<K, false, false, false, true, true>(P, grids, kernel, terms, material, viscous_velocity, work)
                        : momentum_pass<K, false, false, false, false, true>(P, grids, kernel, terms, material, viscous_velocity, work);
  }
  if (terms.fused) return pass.template operator()<true, false, false>();
  if (!terms.viscous) return pass.template operator()<false, false, false>();
  if (!terms.tensor) return pass.template operator()<false, true, false>();
  return pass.template operator()<false, true, true>();
}

template MomentumResult momentum(ParticleArrays&, const PairGrids&, const CubicSplineKernel&, const RateTerms&,
                                 const ViscoplasticFlow&, const ViscousVelocity&, RateWork&);
template MomentumResult momentum(ParticleArrays&, const PairGrids&, const WendlandC2Kernel&, const RateTerms&,
                                 const ViscoplasticFlow&, const ViscousVelocity&, RateWork&);

}  // namespace sphfdem
