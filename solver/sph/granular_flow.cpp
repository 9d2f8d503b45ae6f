#include "sph/granular_flow.hpp"

#include <cmath>

#include "sph/kernel.hpp"

namespace sphfdem {

namespace {

MaterialParams inviscid(MaterialParams m) {
  // The shared passes see a fluid without a viscous term or a yield stress: the soil's shear
  // resistance is its stress tensor's.
  m.rheology = RheologyModel::newtonian;
  m.dynamic_viscosity = 0.0;
  m.friction_angle = 0.0;
  return m;
}

DruckerPragerParams law_params(const MaterialParams& m) {
  const double deg = std::acos(-1.0) / 180.0;
  DruckerPragerParams p;
  p.youngs_modulus = m.youngs_modulus;
  p.poisson_ratio = m.poisson_ratio;
  p.friction_angle = m.friction_angle * deg;
  p.cohesion = m.cohesion;
  p.dilatancy_angle = m.dilatancy_angle * deg;
  p.match = m.cone_match == ConeMatch::outer_cone   ? MohrCoulombMatch::outer_cone
            : m.cone_match == ConeMatch::inner_cone ? MohrCoulombMatch::inner_cone
                                                    : MohrCoulombMatch::plane_strain;
  return p;
}

}  // namespace

GranularFlow::GranularFlow(const MaterialParams& m)
    : passes_(inviscid(m)),
      law_(law_params(m)),
      epsilon_(m.artificial_stress),
      exponent_(m.artificial_stress_exponent),
      zeta_(m.stress_diffusion),
      constant_density_(m.soil_density == SoilDensity::constant) {}

std::vector<MaterialFieldSpec> GranularFlow::state_fields() const {
  constexpr unsigned s = field_snapshot, c = field_checkpoint, h = field_hash;
  std::vector<MaterialFieldSpec> f;
  for (const char* a : {"xx", "yy", "zz", "xy", "xz", "yz"}) f.push_back({std::string("stress_") + a, "Pa", s | c | h, 0.0});
  for (const char* a : {"xx", "yy", "zz", "xy", "xz", "yz"}) f.push_back({std::string("stress_rate_") + a, "Pa/s", c, 0.0});
  f.push_back({"plastic_dissipation", "J", s | c, 0.0});
  return f;
}

double GranularFlow::stable_step(const FlowStepInputs&) const {
  // The elastic waves are the CFL bound's (sound_speed is the P-wave speed); no other.
  return INFINITY;
}

void GranularFlow::pressures(ParticleArrays& P) {
  const long nf = static_cast<long>(P.fluid);
  const double* sxx = P.material[stress + 0].values.data();
  const double* syy = P.material[stress + 1].values.data();
  const double* szz = P.material[stress + 2].values.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) P.p[i] = -(sxx[i] + syy[i] + szz[i]) / 3.0;
}

void GranularFlow::stress_rates(ParticleArrays& P, RateWork& work) const {
  const long nf = static_cast<long>(P.fluid), n = static_cast<long>(P.size());
  work.stress_term.resize(6 * static_cast<std::size_t>(n));
  work.artificial.assign(epsilon_ > 0.0 ? 6 * static_cast<std::size_t>(nf) : 0, 0.0);
  work.tension.assign(epsilon_ > 0.0 ? static_cast<std::size_t>(nf) : 0, 0);
  std::uint8_t* tension = work.tension.data();
  const double* L = work.grad_v.data();
  double* term = work.stress_term.data();
  double* art = work.artificial.data();
  const double* wall_dev = work.wall_deviator.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) {
    double sigma[6], rate[6];
    for (int a = 0; a < 6; ++a) sigma[a] = P.material[stress + a].values[i];
    law_.elastic_rate(sigma, L + 9 * i, rate);
    for (int a = 0; a < 6; ++a) P.material[stress_rate + a].values[i] = rate[a];
    const double mean = (sigma[0] + sigma[1] + sigma[2]) / 3.0, r2 = 1.0 / (P.rho[i] * P.rho[i]);
    double* t = term + 6 * i;
    for (int a = 0; a < 3; ++a) t[a] = (sigma[a] - mean) * r2;
    for (int a = 3; a < 6; ++a) t[a] = sigma[a] * r2;
    if (epsilon_ > 0.0) tension[i] = sphfdem::artificial_stress(sigma, P.rho[i], epsilon_, art + 6 * i) ? 1 : 0;
    // soil_density = constant: the particle keeps its volume m / rho0 (its elastic volume
    // change is in the stress's trace). With continuity, a cohesionless soil stretched to its
    // tension cut-off has no stress left to hold it together and its density falls without
    // limit: the flume's sand fell to 0.62 rho0 on average by 0.6 s (moriguchi_flume README).
    if (constant_density_) P.drho[i] = 0.0;
  }
#pragma omp parallel for schedule(static)
  for (long w = nf; w < n; ++w) {
    const double r2 = 1.0 / (P.rho[w] * P.rho[w]);
    for (int a = 0; a < 6; ++a) term[6 * w + a] = wall_dev[6 * (w - nf) + a] * r2;
  }
}

std::size_t GranularFlow::advance_stress(ParticleArrays& P, double dt, double* dissipated) const {
  const long nf = static_cast<long>(P.fluid);
  double* work = P.material[plastic_work].values.data();
  std::size_t yielded = 0;
  double added = 0.0;
  // Serial in particle order: the dissipation's sum must not depend on the thread count, and
  // the return is cheap beside the pair passes.
  for (long i = 0; i < nf; ++i) {
    double sigma[6];
    for (int a = 0; a < 6; ++a) sigma[a] = P.material[stress + a].values[i] + dt * P.material[stress_rate + a].values[i];
    const StressUpdate u = law_.return_to_cone(sigma);
    for (int a = 0; a < 6; ++a) P.material[stress + a].values[i] = sigma[a];
    if (u.yielded || u.cracked) {
      ++yielded;
      const double joules = u.plastic_work * P.mass[i] / P.rho[i];
      work[i] += joules;
      added += joules;
    }
  }
  if (dissipated) *dissipated += added;
  return yielded;
}

void reflect_in_plane(const double* n, double* t) {
  // R t R with R = I - 2 n n^T (n a unit vector; zero: no normal, t unchanged). t: xx, yy, zz,
  // xy, xz, yz.
  if (!(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] > 0.0)) return;
  const double T[3][3] = {{t[0], t[3], t[4]}, {t[3], t[1], t[5]}, {t[4], t[5], t[2]}};
  double R[3][3], RT[3][3] = {}, out[3][3] = {};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) R[a][b] = (a == b ? 1.0 : 0.0) - 2.0 * n[a] * n[b];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 3; ++c) RT[a][b] += R[a][c] * T[c][b];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = 0; c < 3; ++c) out[a][b] += RT[a][c] * R[c][b];
  t[0] = out[0][0], t[1] = out[1][1], t[2] = out[2][2], t[3] = out[0][1], t[4] = out[0][2], t[5] = out[1][2];
}

template <class K>
void add_stress_diffusion(ParticleArrays& P, const NeighbourGrid& fluid_grid, const K& kernel, double zeta_h_c0,
                          const double* volume) {
  const long nf = static_cast<long>(P.fluid);
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  const double* s[6];
  double* rate[6];
  for (int a = 0; a < 6; ++a) {
    s[a] = P.material[GranularFlow::stress + a].values.data();
    rate[a] = P.material[GranularFlow::stress_rate + a].values.data();
  }
  // Every sum reads the stresses only and writes its own particle's rate: no pair is shared.
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) {
    double sum[6] = {};
    fluid_grid.for_each_neighbour(x[i], y[i], z[i], x, y, z, [&](std::uint32_t j, double, double, double, double r2) {
      const double fv = kernel.grad_factor(std::sqrt(r2)) * volume[j];
      for (int a = 0; a < 6; ++a) sum[a] += (s[a][j] - s[a][i]) * fv;
    });
    for (int a = 0; a < 6; ++a) rate[a][i] -= 2.0 * zeta_h_c0 * sum[a];
  }
}

template void add_stress_diffusion(ParticleArrays&, const NeighbourGrid&, const CubicSplineKernel&, double, const double*);
template void add_stress_diffusion(ParticleArrays&, const NeighbourGrid&, const WendlandC2Kernel&, double, const double*);

template <class K>
void extrapolate_wall_deviator(const ParticleArrays& P, const NeighbourGrid& fluid_grid, const K& kernel,
                               RateWork& work) {
  const long nf = static_cast<long>(P.fluid), n = static_cast<long>(P.size());
  work.wall_deviator.assign(6 * static_cast<std::size_t>(n - nf), 0.0);
  double* out = work.wall_deviator.data();
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  const double* s[6];
  for (int a = 0; a < 6; ++a) s[a] = P.material[GranularFlow::stress + a].values.data();
  const double* coulomb = work.wall_mu.empty() ? nullptr : work.wall_mu.data();  // sph/wall_friction.hpp
  const double* normal = work.wall_normal.data();
#pragma omp parallel for schedule(static)
  for (long w = nf; w < n; ++w) {
    if (!fluid_grid.occupied_near(x[w], y[w], z[w])) continue;
    double sw = 0.0, sum[6] = {};
    fluid_grid.for_each_neighbour(x[w], y[w], z[w], x, y, z, [&](std::uint32_t j, double, double, double, double r2) {
      const double wgt = kernel.w(std::sqrt(r2));
      sw += wgt;
      const double mean = (s[0][j] + s[1][j] + s[2][j]) / 3.0;
      for (int a = 0; a < 3; ++a) sum[a] += (s[a][j] - mean) * wgt;
      for (int a = 3; a < 6; ++a) sum[a] += s[a][j] * wgt;
    });
    if (!(sw > 0.0)) continue;
    double* o = out + 6 * (w - nf);
    for (int a = 0; a < 6; ++a) o[a] = sum[a] / sw;
    if (coulomb && coulomb[w - nf] >= 0.0) reflect_in_plane(normal + 3 * (w - nf), o);
  }
}

template void extrapolate_wall_deviator(const ParticleArrays&, const NeighbourGrid&, const CubicSplineKernel&, RateWork&);
template void extrapolate_wall_deviator(const ParticleArrays&, const NeighbourGrid&, const WendlandC2Kernel&, RateWork&);

}  // namespace sphfdem
