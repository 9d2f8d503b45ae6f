#pragma once
// The equation of state per particle (Bao et al. 2023 Eq. 13-20 or Tait's): the fluid's
// pressures before the neighbour passes, and every particle's sound speed and p / rho^2 for
// the momentum pass (walls included, after their extrapolation).
#include <vector>

#include "sph/fluid_eos.hpp"
#include "sph/particle_arrays.hpp"

namespace sphfdem {

// p_i = p(rho_i, e_i) for the fluid. An inadmissible density gives NaN, which the run's health
// check reports with the particle's state (exceptions must not leave a parallel region).
void fluid_pressures(ParticleArrays& P, const FluidEos& eos);

// c_i and p_i / rho_i^2 for every particle (NaN where the density is not admissible).
void sound_speeds_and_pressure_terms(const ParticleArrays& P, const FluidEos& eos, std::vector<double>& sound,
                                     std::vector<double>& prho2);

}  // namespace sphfdem
