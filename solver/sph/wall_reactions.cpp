#include "sph/wall_reactions.hpp"

#include <cmath>

#include "sph/granular_flow.hpp"
#include "sph/kernel.hpp"
#include "sph/laplacian_correction.hpp"

namespace sphfdem {

int wall_group_of(const std::vector<WallGroup>& groups, std::int64_t id) {
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (id >= groups[g].id_begin && id < groups[g].id_end) return static_cast<int>(g);
  return -1;
}

template <class K>
void wall_reactions(const ParticleArrays& P, const NeighbourGrid& fluid_grid_,
                    const K& kernel, const RateTerms& terms, const RateWork& work, std::vector<WallGroup>& groups_,
                    std::vector<double>& wall_force_, std::vector<int>& wall_group_) {
  if (groups_.empty()) return;
  const long nf = static_cast<long>(P.fluid), n = static_cast<long>(P.size());
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  const double h = terms.h, eta2 = terms.eta2, alpha = terms.alpha;
  const bool viscous = terms.viscous, tensor = terms.tensor;
  const double* lap_tensor = work.lap_tensor.data();
  const double* sound = work.sound.data();
  const double* prho2 = work.prho2.data();
  // A soil's deviator (sph/granular_flow.hpp), the same pair term momentum.cpp gives the soil.
  const bool stress = terms.stress;
  const double* sterm = work.stress_term.data();
  const double* art = work.artificial.data();
  const bool artificial = stress && !work.artificial.empty();
  const std::uint8_t* tension = work.tension.data();
  const double art_n = terms.artificial_stress_exponent, inv_wdp = terms.w_dp > 0.0 ? 1.0 / terms.w_dp : 0.0;
  wall_force_.assign(3 * P.wall, 0.0);
  wall_group_.resize(P.wall);
#pragma omp parallel for schedule(static)
  for (long w = nf; w < n; ++w) {
    const int gr = wall_group_[w - nf] = wall_group_of(groups_, P.id[w]);
    if (gr < 0 || !fluid_grid_.occupied_near(x[w], y[w], z[w])) continue;
    const double rhow = P.rho[w], mw = P.mass[w], pw = prho2[w];
    double fx = 0.0, fy = 0.0, fz = 0.0;
    fluid_grid_.for_each_neighbour(x[w], y[w], z[w], x, y, z, [&](std::uint32_t j, double dx, double dy, double dz, double r2) {
      const double f = kernel.grad_factor(std::sqrt(r2));
      const double rx = -dx, ry = -dy, rz = -dz;  // x_j - x_w, as the fluid particle j sees the pair
      const double vx = P.vx[j] - P.vx[w], vy = P.vy[j] - P.vy[w], vz = P.vz[j] - P.vz[w];
      const double vdotr = vx * rx + vy * ry + vz * rz;
      double pij = prho2[j] + pw;
      if (alpha > 0.0 && vdotr < 0.0) pij += -alpha * sound[j] * (h * vdotr / (r2 + eta2)) / (0.5 * (P.rho[j] + rhow));
      const double pf = -mw * pij * f * P.gradient_scale[j];
      double ax = pf * rx, ay = pf * ry, az = pf * rz;
      if (stress) {
        const bool art_pair = artificial && tension[j];
        const double fn = art_pair ? std::pow(kernel.w(std::sqrt(r2)) * inv_wdp, art_n) : 0.0;
        double tr[3];
        soil_pair_traction(sterm + 6 * static_cast<long>(j), sterm + 6 * w,
                           art_pair ? art + 6 * static_cast<long>(j) : nullptr, nullptr, fn, rx, ry, rz, tr);
        const double c = mw * f * P.gradient_scale[j];
        ax += tr[0] * c;
        ay += tr[1] * c;
        az += tr[2] * c;
      }
      if (viscous) {
        const double weight =
            tensor ? quadratic_form(lap_tensor + 6 * static_cast<long>(j), rx, ry, rz) : P.laplacian_scale[j] * r2;
        const double vf = weight * mw * 2.0 * P.mu[j] * f / (P.rho[j] * rhow * (r2 + eta2));
        ax += vf * vx, ay += vf * vy, az += vf * vz;
      }
      fx -= P.mass[j] * ax, fy -= P.mass[j] * ay, fz -= P.mass[j] * az;
    });
    const std::size_t k = static_cast<std::size_t>(w - nf);
    wall_force_[3 * k] = fx, wall_force_[3 * k + 1] = fy, wall_force_[3 * k + 2] = fz;
  }
  // Totals in index order, serially: the same on any thread count.
  for (auto& gr : groups_) gr.force = Vec3::Zero();
  for (long w = nf; w < n; ++w) {
    const int gr = wall_group_[w - nf];
    if (gr < 0) continue;
    const std::size_t k = static_cast<std::size_t>(w - nf);
    groups_[gr].force += Vec3(wall_force_[3 * k], wall_force_[3 * k + 1], wall_force_[3 * k + 2]);
  }
}

template void wall_reactions(const ParticleArrays&, const NeighbourGrid&,
                             const CubicSplineKernel&, const RateTerms&, const RateWork&, std::vector<WallGroup>&,
                             std::vector<double>&, std::vector<int>&);
template void wall_reactions(const ParticleArrays&, const NeighbourGrid&,
                             const WendlandC2Kernel&, const RateTerms&, const RateWork&, std::vector<WallGroup>&,
                             std::vector<double>&, std::vector<int>&);

}  // namespace sphfdem
