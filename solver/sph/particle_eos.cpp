#include "sph/particle_eos.hpp"

#include <cmath>

#include "core/error.hpp"

namespace sphfdem {

void fluid_pressures(ParticleArrays& P, const FluidEos& eos) {
  const long nf = static_cast<long>(P.fluid);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) {
    try {
      P.p[i] = eos.admissible(P.rho[i]) ? eos.pressure(P.rho[i], P.e[i]) : NAN;
    } catch (const Error&) {
      P.p[i] = NAN;
    }
  }
}

void sound_speeds_and_pressure_terms(const ParticleArrays& P, const FluidEos& eos, std::vector<double>& sound,
                                     std::vector<double>& prho2_vector) {
  const long n = static_cast<long>(P.size());
  sound.resize(static_cast<std::size_t>(n));
  prho2_vector.resize(static_cast<std::size_t>(n));
  double* prho2 = prho2_vector.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    prho2[i] = P.p[i] / (P.rho[i] * P.rho[i]);  // p / rho^2, once per particle instead of per pair
    try {
      sound[i] = eos.admissible(P.rho[i]) ? eos.sound_speed(P.rho[i], P.e[i]) : NAN;
    } catch (const Error&) {
      sound[i] = NAN;
    }
  }
}

}  // namespace sphfdem
