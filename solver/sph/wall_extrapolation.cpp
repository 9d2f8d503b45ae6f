#include "sph/wall_extrapolation.hpp"

#include <algorithm>
#include <cmath>

#include "sph/kernel.hpp"
#include "sph/pair_scalars.hpp"

namespace sphfdem {

template <class K>
void extrapolate_walls(ParticleArrays& P, const NeighbourGrid& fluid_grid_, const K& kernel,
                       const RateTerms& terms, const FluidEos& eos_, const MirroredVelocity* start_velocity,
                       const double* wall_mu, double* wall_normal) {
  const long nf = static_cast<long>(P.fluid), n = static_cast<long>(P.size());
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  const Real3 g = terms.g;
  const double background = terms.background_pressure;
  const bool start = start_velocity != nullptr;
  double* svx_all = start ? start_velocity->x : P.vx.data();
  double* svy_all = start ? start_velocity->y : P.vy.data();
  double* svz_all = start ? start_velocity->z : P.vz.data();
  const KernelValueConstants kernel_constants = kernel_value_constants(kernel);
#pragma omp parallel for schedule(static)
  for (long w = nf; w < n; ++w) {
    // A wall with no fluid within reach is not seen by any fluid particle: skip its sums.
    if (!fluid_grid_.occupied_near(x[w], y[w], z[w])) {
      P.p[w] = background;
      P.vx[w] = P.wx[w], P.vy[w] = P.wy[w], P.vz[w] = P.wz[w];
      if (start) svx_all[w] = P.wx[w], svy_all[w] = P.wy[w], svz_all[w] = P.wz[w];
      P.rho[w] = terms.rho0;
      continue;
    }
    double sw = 0.0, svx = 0.0, svy = 0.0, svz = 0.0, sp = 0.0, srho_r = 0.0, s0x = 0.0, s0y = 0.0, s0z = 0.0;
    double cx = 0.0, cy = 0.0, cz = 0.0;  // a Coulomb wall's sum W (x_j - x_w): towards the fluid
    const bool coulomb = wall_mu && wall_mu[w - nf] >= 0.0;
    // A buffer of neighbours at a time: first their kernel values in one vector loop
    // (sph/pair_scalars.hpp: the square root and the branch on q of every pair, eight at a time),
    // then the sums in the neighbours' order, as before.
    fluid_grid_.for_each_neighbour_batch(x[w], y[w], z[w], x, y, z, [&](int nb, const std::uint32_t* bq, const double* bx,
                                                                        const double* by, const double* bz, const double* br2) {
      double wv[NeighbourGrid::buffer_capacity];
      kernel_values(kernel_constants, br2, nb, wv);
      for (int t = 0; t < nb; ++t) {
        const std::uint32_t j = bq[t];
        const double dx = bx[t], dy = by[t], dz = bz[t], wgt = wv[t];
        sw += wgt;
        if (coulomb) cx -= wgt * dx, cy -= wgt * dy, cz -= wgt * dz;
        svx += P.vx[j] * wgt, svy += P.vy[j] * wgt, svz += P.vz[j] * wgt;
        if (start) s0x += svx_all[j] * wgt, s0y += svy_all[j] * wgt, s0z += svz_all[j] * wgt;
        sp += P.p[j] * wgt;
        srho_r += P.rho[j] * (g[0] * dx + g[1] * dy + g[2] * dz) * wgt;
      }
    });
    if (sw > 0.0) {
      P.p[w] = (sp + srho_r) / sw;
      if (!terms.wall_tension) P.p[w] = std::max(P.p[w], background);
      P.vx[w] = 2.0 * P.wx[w] - svx / sw;
      P.vy[w] = 2.0 * P.wy[w] - svy / sw;
      P.vz[w] = 2.0 * P.wz[w] - svz / sw;
      if (start) {
        svx_all[w] = 2.0 * P.wx[w] - s0x / sw;
        svy_all[w] = 2.0 * P.wy[w] - s0y / sw;
        svz_all[w] = 2.0 * P.wz[w] - s0z / sw;
      }
      const double cn = std::sqrt(cx * cx + cy * cy + cz * cz);
      if (coulomb && cn > 0.0) {
        // Free slip: the fluid's tangential velocity, its normal velocity mirrored about the wall's.
        const double n[3] = {cx / cn, cy / cn, cz / cn};
        double* out = wall_normal + 3 * (w - nf);
        out[0] = n[0], out[1] = n[1], out[2] = n[2];
        auto slip = [&](double& vx, double& vy, double& vz, double mx, double my, double mz) {
          const double vn = (mx - P.wx[w]) * n[0] + (my - P.wy[w]) * n[1] + (mz - P.wz[w]) * n[2];
          vx = mx - 2.0 * vn * n[0], vy = my - 2.0 * vn * n[1], vz = mz - 2.0 * vn * n[2];
        };
        slip(P.vx[w], P.vy[w], P.vz[w], svx / sw, svy / sw, svz / sw);
        if (start) slip(svx_all[w], svy_all[w], svz_all[w], s0x / sw, s0y / sw, s0z / sw);
      }
    } else {
      P.p[w] = background;
      P.vx[w] = P.wx[w], P.vy[w] = P.wy[w], P.vz[w] = P.wz[w];
      if (start) svx_all[w] = P.wx[w], svy_all[w] = P.wy[w], svz_all[w] = P.wz[w];
    }
    P.rho[w] = eos_.density_from_pressure(P.p[w]);
  }
}

template void extrapolate_walls(ParticleArrays&, const NeighbourGrid&, const CubicSplineKernel&,
                                const RateTerms&, const FluidEos&, const MirroredVelocity*, const double*, double*);
template void extrapolate_walls(ParticleArrays&, const NeighbourGrid&, const WendlandC2Kernel&,
                                const RateTerms&, const FluidEos&, const MirroredVelocity*, const double*, double*);

}  // namespace sphfdem
