#include "sph/velocity_gradient.hpp"

#include <cmath>

#include "sph/continuity.hpp"
#include "sph/kernel.hpp"
#include "sph/laplacian_correction.hpp"
#include "sph/pair_schedule.hpp"
#include "sph/pair_scalars.hpp"

namespace sphfdem {

namespace {

// Kernel corrections need a nearly full support: tr(B) is 3 inside the fluid and about 1.5 on a
// flat free surface.
constexpr double min_trace_for_correction = 2.4;


// The pass compiled with and without the tensor's moments and the density diffusion, the two
// terms that shape the pair body (constants there, not a test at every pair).
template <class K, bool tensor, bool diffusion>
long long gradient_pass(ParticleArrays& P, const PairGrids& grids, const K& kernel, const RateTerms& terms,
                        const ViscoplasticFlow& material, const ViscousVelocity& viscous_velocity, RateWork& work) {
  const long nf = static_cast<long>(P.fluid);
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  const double eta2 = terms.eta2;
  const Real3 g = terms.g;
  const double* gvx = viscous_velocity.x;
  const double* gvy = viscous_velocity.y;
  const double* gvz = viscous_velocity.z;
  const bool correct = terms.correct, implicit = terms.implicit, pair_rate = terms.pair_rate;
  const bool budget = terms.budget;
  if (tensor) work.lap_tensor.resize(6 * static_cast<std::size_t>(nf));
  double* lap_tensor = work.lap_tensor.data();
  const bool keep_gradient = pair_rate || terms.stress;  // a soil's stress follows it
  if (keep_gradient) work.grad_v.resize(9 * static_cast<std::size_t>(nf));
  double* grad_v = work.grad_v.data();
  ViscousCoupling& coupling_ = work.coupling;
  if (implicit) coupling_.start.assign(static_cast<std::size_t>(nf) + 1, 0);
  double* power_delta = work.power_delta.data();
  // 1. The sums, each fluid pair once (sph/pair_schedule.hpp): i's share in registers, j's
  // added to its record.
  work.sums.assign(static_cast<std::size_t>(nf), GradientSums{});
  if (tensor) work.moments.assign(static_cast<std::size_t>(nf), LaplacianMoments{});
  GradientSums* sums = work.sums.data();
  LaplacianMoments* moments_of = work.moments.data();
  const double* vx_ = P.vx.data();
  const double* vy_ = P.vy.data();
  const double* vz_ = P.vz.data();
  const double* rho_ = P.rho.data();
  const double* mass_ = P.mass.data();
  const double* volume = work.volume.data();
  const std::uint32_t* sorted = grids.fluid.sorted().data();
  const NeighbourGrid* wall_grid = grids.walls;
  // Sleeping deposits (rate_terms.hpp): a sleeper's corrections and viscosity are frozen, so
  // only its pairs with awake particles are summed, for their sake; an idle one has none.
  const std::uint8_t* asleep = work.asleep.empty() ? nullptr : work.asleep.data();
  const std::uint8_t* idle = work.idle.data();
  // The stencils of the last cell each slab visited, in the fluid's grid and the walls'.
  std::array<NeighbourGrid::StencilCache, PairSchedule::max_slabs> fluid_stencil, wall_stencil;
  const GradFactorConstants kernel_constants = grad_factor_constants(kernel);
  grids.schedule.run([&](std::uint32_t s, int slab) {
    const long i = sorted[s];
    const bool sleeper = asleep && asleep[i];
    if (sleeper && idle[i]) return;
    const double vxi = vx_[i], vyi = vy_[i], vzi = vz_[i], rhoi = rho_[i], mi = mass_[i], voli = volume[i];
    const double gxi = gvx[i], gyi = gvy[i], gzi = gvz[i];
    double drho = 0.0, g00 = 0, g01 = 0, g02 = 0, g10 = 0, g11 = 0, g12 = 0, g20 = 0, g21 = 0, g22 = 0;
    double b00 = 0, b01 = 0, b02 = 0, b11 = 0, b12 = 0, b22 = 0, lap = 0, ddelta = 0.0;
    LaplacianMoments moments;
    double count = 0;
    double pair_f[NeighbourGrid::buffer_capacity];
    // A buffer of neighbours at a time: their gradient factors in one vector loop
    // (sph/pair_scalars.hpp, kernel.grad_factor's bits), then the pairs in their order.
    grids.fluid.for_each_later_neighbour_batch(s, x, y, z, [&](int nb, const std::uint32_t* bq, const double* bx,
                                                               const double* by, const double* bz, const double* br2)
                                                               __attribute__((always_inline)) {
      gradient_factors(kernel_constants, br2, nb, pair_f);
      for (int t = 0; t < nb; ++t) {
        const std::uint32_t j = bq[t];
        if (sleeper && asleep[j]) continue;
        const double dx = bx[t], dy = by[t], dz = bz[t], r2 = br2[t];
        ++count;
        GradientSums& J = sums[j];
        J.count += 1.0;
        const double f = pair_f[t];
        const double volj = volume[j];
        // continuity: the same (v_i - v_j) . x_ij from either side
        const double dot = (vxi - vx_[j]) * dx + (vyi - vy_[j]) * dy + (vzi - vz_[j]) * dz;
        drho += mass_[j] * f * dot;
        J.drho += mi * f * dot;
        if (diffusion) {
          const double d = density_diffusion_pair(terms, g, rho_[j], rhoi, f, dx, dy, dz);  // -d from j's side
          const double ddi = d * volj, ddj = -d * voli;
          drho -= ddi, ddelta -= ddi;
          J.drho -= ddj, J.ddelta -= ddj;
        }
        // velocity gradient: (v_j - v_i) F (x) x_ij for i, (v_i - v_j) F (x) x_ji, the same, for j
        const double ux = (gvx[j] - gxi) * f, uy = (gvy[j] - gyi) * f, uz = (gvz[j] - gzi) * f;
        const double uxi = ux * volj, uyi = uy * volj, uzi = uz * volj;
        g00 += uxi * dx, g01 += uxi * dy, g02 += uxi * dz;
        g10 += uyi * dx, g11 += uyi * dy, g12 += uyi * dz;
        g20 += uzi * dx, g21 += uzi * dy, g22 += uzi * dz;
        const double uxj = ux * voli, uyj = uy * voli, uzj = uz * voli;
        J.g[0] += uxj * dx, J.g[1] += uxj * dy, J.g[2] += uxj * dz;
        J.g[3] += uyj * dx, J.g[4] += uyj * dy, J.g[5] += uyj * dz;
        J.g[6] += uzj * dx, J.g[7] += uzj * dy, J.g[8] += uzj * dz;
        const double xx = dx * dx, xy = dx * dy, xz = dx * dz, yy = dy * dy, yz = dy * dz, zz = dz * dz;
        const double vfi = -volj * f, vfj = -voli * f;
        b00 += vfi * xx, b01 += vfi * xy, b02 += vfi * xz, b11 += vfi * yy, b12 += vfi * yz, b22 += vfi * zz;
        J.b[0] += vfj * xx, J.b[1] += vfj * xy, J.b[2] += vfj * xz, J.b[3] += vfj * yy, J.b[4] += vfj * yz, J.b[5] += vfj * zz;
        const double l = r2 * r2 / (r2 + eta2);
        lap += vfi * l;
        J.lap += vfj * l;
        if (tensor) {
          moments.add(vfi / (r2 + eta2), dx, dy, dz);
          moments_of[j].add(vfj / (r2 + eta2), dx, dy, dz);
        }
      }
    }, &fluid_stencil[slab]);
    // Walls: i's share only (none for a sleeper).
    if (wall_grid && !sleeper && !wall_grid->surely_empty_near(x[i], y[i], z[i])) {
      wall_grid->for_each_neighbour(x[i], y[i], z[i], x + nf, y + nf, z + nf,
                                    [&](std::uint32_t jw, double dx, double dy, double dz, double r2)
                                        __attribute__((always_inline)) {
        const long j = nf + static_cast<long>(jw);
        ++count;
        const double f = kernel.grad_factor(std::sqrt(r2));
        // continuity: walls move with their prescribed velocity
        drho += continuity_pair(mass_[j], f, vxi - P.wx[j], vyi - P.wy[j], vzi - P.wz[j], dx, dy, dz);
        const double vol = volume[j];
        // velocity gradient: walls carry the mirrored no-slip velocity
        const double ux = (gvx[j] - gxi) * vol * f, uy = (gvy[j] - gyi) * vol * f, uz = (gvz[j] - gzi) * vol * f;
        g00 += ux * dx, g01 += ux * dy, g02 += ux * dz;
        g10 += uy * dx, g11 += uy * dy, g12 += uy * dz;
        g20 += uz * dx, g21 += uz * dy, g22 += uz * dz;
        const double vf = -vol * f;
        b00 += vf * dx * dx, b01 += vf * dx * dy, b02 += vf * dx * dz;
        b11 += vf * dy * dy, b12 += vf * dy * dz, b22 += vf * dz * dz;
        lap += vf * r2 * r2 / (r2 + eta2);
        if (tensor) moments.add(vf / (r2 + eta2), dx, dy, dz);
      }, &wall_stencil[slab]);
    }
    GradientSums& I = sums[i];
    I.count += count, I.drho += drho, I.ddelta += ddelta, I.lap += lap;
    I.g[0] += g00, I.g[1] += g01, I.g[2] += g02, I.g[3] += g10, I.g[4] += g11, I.g[5] += g12;
    I.g[6] += g20, I.g[7] += g21, I.g[8] += g22;
    I.b[0] += b00, I.b[1] += b01, I.b[2] += b02, I.b[3] += b11, I.b[4] += b12, I.b[5] += b22;
    if (tensor) moments_of[i].merge(moments);
  });
  // 2. Per particle: corrections, shear rate and viscosity.
  long long pairs = 0;
#pragma omp parallel for schedule(static) reduction(+ : pairs)
  for (long i = 0; i < nf; ++i) {
    if (asleep && asleep[i]) continue;  // keeps its corrections and viscosity; its rates are zero
    const GradientSums& S = work.sums[static_cast<std::size_t>(i)];
    const double rhoi = P.rho[i];
    const long count = static_cast<long>(S.count);
    const double drho = S.drho, ddelta = S.ddelta, lap = S.lap;
    double g00 = S.g[0], g01 = S.g[1], g02 = S.g[2], g10 = S.g[3], g11 = S.g[4], g12 = S.g[5], g20 = S.g[6],
           g21 = S.g[7], g22 = S.g[8];
    const double b00 = S.b[0], b01 = S.b[1], b02 = S.b[2], b11 = S.b[3], b12 = S.b[4], b22 = S.b[5];
    const LaplacianMoments& moments = tensor ? moments_of[i] : LaplacianMoments{};
    pairs += count;
    if (implicit) coupling_.start[i + 1] = static_cast<std::size_t>(count);
    // Corrections apply only where the kernel support is nearly full (tr B >= 2.4 of 3): near a
    // free surface B is far from I, its inverse would amplify noise, and the scalings would
    // push surface particles apart (seen as an instability of a thin inflow jet).
    const double trace_b = b00 + b11 + b22;
    const bool full = correct && trace_b >= min_trace_for_correction;
    if (full) {
      // G <- G B^-1 where B is symmetric.
      const double c00 = b11 * b22 - b12 * b12, c01 = b02 * b12 - b01 * b22, c02 = b01 * b12 - b02 * b11;
      const double det = b00 * c00 + b01 * c01 + b02 * c02;
      if (det > 0.0) {
        const double c11 = b00 * b22 - b02 * b02, c12 = b01 * b02 - b00 * b12, c22 = b00 * b11 - b01 * b01;
        const double id = 1.0 / det;
        const double i00 = c00 * id, i01 = c01 * id, i02 = c02 * id, i11 = c11 * id, i12 = c12 * id, i22 = c22 * id;
        const double h00 = g00 * i00 + g01 * i01 + g02 * i02, h01 = g00 * i01 + g01 * i11 + g02 * i12,
                     h02 = g00 * i02 + g01 * i12 + g02 * i22;
        const double h10 = g10 * i00 + g11 * i01 + g12 * i02, h11 = g10 * i01 + g11 * i11 + g12 * i12,
                     h12 = g10 * i02 + g11 * i12 + g12 * i22;
        const double h20 = g20 * i00 + g21 * i01 + g22 * i02, h21 = g20 * i01 + g21 * i11 + g22 * i12,
                     h22 = g20 * i02 + g21 * i12 + g22 * i22;
        g00 = h00, g01 = h01, g02 = h02, g10 = h10, g11 = h11, g12 = h12, g20 = h20, g21 = h21, g22 = h22;
      }
    }
    P.laplacian_scale[i] = full && lap > 0.0 ? 3.0 / lap : 1.0;
    if (tensor) {
      double* a = lap_tensor + 6 * i;
      if (!(full && laplacian_correction_tensor(moments, a))) {
        a[0] = a[1] = a[2] = P.laplacian_scale[i];
        a[3] = a[4] = a[5] = 0.0;
      }
    }
    // The same idea for first derivatives: tr(B) is 3 in the continuum; scaling the pressure
    // gradient and the velocity divergence by 3/tr(B) makes both exact for linear fields on a
    // uniform lattice, which sets the speed of sound waves (about 2% slow without it at h = 1.3 dp).
    P.gradient_scale[i] = full ? 3.0 / trace_b : 1.0;
    P.drho[i] = drho * P.gradient_scale[i];
    if (budget) power_delta[i] = P.mass[i] * P.p[i] / (rhoi * rhoi) * ddelta * P.gradient_scale[i];
    const double d01 = 0.5 * (g01 + g10), d02 = 0.5 * (g02 + g20), d12 = 0.5 * (g12 + g21);
    const double dd = g00 * g00 + g11 * g11 + g22 * g22 + 2.0 * (d01 * d01 + d02 * d02 + d12 * d12);
    P.shear_rate[i] = std::sqrt(2.0 * dd);
    P.mu[i] = material.viscosity(P.shear_rate[i], P.p[i]);
    if (keep_gradient) {
      double* gv = grad_v + 9 * i;
      gv[0] = g00, gv[1] = g01, gv[2] = g02, gv[3] = g10, gv[4] = g11, gv[5] = g12, gv[6] = g20, gv[7] = g21, gv[8] = g22;
    }
  }
  if (implicit) {
    // The coupling's rows: their lengths, counted above, become offsets for the momentum pass.
    for (long i = 0; i < nf; ++i) coupling_.start[i + 1] += coupling_.start[i];
    coupling_.col.resize(coupling_.start.back());
    coupling_.coef.resize(coupling_.start.back());
  }
  return pairs;
}

}  // namespace

template <class K>
long long velocity_gradient_and_continuity(ParticleArrays& P, const PairGrids& grids, const K& kernel,
                                           const RateTerms& terms, const ViscoplasticFlow& material,
                                           const ViscousVelocity& viscous_velocity, RateWork& work) {
  if (terms.fused) return 0;
  const bool diffusion = terms.delta_term > 0.0;
  if (terms.tensor)
    return diffusion ? gradient_pass<K, true, true>(P, grids, kernel, terms, material, viscous_velocity, work)
                     : gradient_pass<K, true, false>(P, grids, kernel, terms, material, viscous_velocity, work);
  return diffusion ? gradient_pass<K, false, true>(P, grids, kernel, terms, material, viscous_velocity, work)
                   : gradient_pass<K, false, false>(P, grids, kernel, terms, material, viscous_velocity, work);
}

template long long velocity_gradient_and_continuity(ParticleArrays&, const PairGrids&, const CubicSplineKernel&,
                                                    const RateTerms&, const ViscoplasticFlow&, const ViscousVelocity&, RateWork&);
template long long velocity_gradient_and_continuity(ParticleArrays&, const PairGrids&, const WendlandC2Kernel&,
                                                    const RateTerms&, const ViscoplasticFlow&, const ViscousVelocity&, RateWork&);

}  // namespace sphfdem
