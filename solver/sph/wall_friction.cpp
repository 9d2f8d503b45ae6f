#include "sph/wall_friction.hpp"

#include <cmath>

#include "contact/coulomb_friction.hpp"
#include "core/fixed_order_sum.hpp"

namespace sphfdem {

std::vector<MaterialFieldSpec> wall_friction_field_specs() {
  constexpr unsigned c = field_checkpoint;
  return {{"wall_normal_x", "1", c, 0.0},        {"wall_normal_y", "1", c, 0.0},
          {"wall_normal_z", "1", c, 0.0},        {"wall_friction_capacity", "m/s^2", c, 0.0},
          {"friction_wall_velocity_x", "m/s", c, 0.0}, {"friction_wall_velocity_y", "m/s", c, 0.0},
          {"friction_wall_velocity_z", "m/s", c, 0.0}};
}

void coulomb_wall_coefficients(const ParticleArrays& P, const std::vector<CoulombWallGroup>& groups,
                               std::vector<double>& mu) {
  mu.assign(P.wall, -1.0);
  for (std::size_t k = 0; k < P.wall; ++k) {
    const std::int64_t id = P.id[P.fluid + k];
    for (const auto& g : groups)
      if (id >= g.id_begin && id < g.id_end) mu[k] = g.friction;
  }
}

double apply_wall_friction(ParticleArrays& P, std::size_t first, double dt, const double* guided_until, double t,
                           std::vector<double>& scratch) {
  const long nf = static_cast<long>(P.fluid);
  scratch.assign(P.fluid, 0.0);
  if (!(dt > 0.0)) return 0.0;
  const double* n[3] = {P.material[first].values.data(), P.material[first + 1].values.data(),
                        P.material[first + 2].values.data()};
  const double* cap = P.material[first + WallFrictionFields::capacity].values.data();
  const double* w[3] = {P.material[first + 4].values.data(), P.material[first + 5].values.data(),
                        P.material[first + 6].values.data()};
  double* work = scratch.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) {
    if (!(cap[i] > 0.0) || (guided_until && t < guided_until[i])) continue;
    const Vec3 n_i(n[0][i], n[1][i], n[2][i]);
    const Vec3 dv = coulomb_kick(Vec3(P.vx[i] - w[0][i], P.vy[i] - w[1][i], P.vz[i] - w[2][i]), n_i, cap[i] * dt);
    if (dv.isZero(0.0)) continue;
    const double before = P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i] + P.vz[i] * P.vz[i];
    P.vx[i] += dv.x(), P.vy[i] += dv.y(), P.vz[i] += dv.z();
    // The kinetic energy taken, in the frame of the budget (on a fixed wall, 1/2 m (|v_t|^2 -
    // |v_t'|^2); on a moving one it holds the wall's work as well).
    work[i] = 0.5 * P.mass[i] * (before - (P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i] + P.vz[i] * P.vz[i]));
  }
  return pairwise_sum(scratch);
}

}  // namespace sphfdem
