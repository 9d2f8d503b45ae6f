#pragma once
// Which terms of the SPH operator a scene uses, decided once from its parameters before the
// first step (sph_system.cpp, SphSystem::rate_terms), and the per-particle work arrays the parts
// of the operator share. Every part (particle_eos, wall_extrapolation, velocity_gradient,
// momentum, wall_reactions) reads these instead of the scene, so a term a scene does not use
// costs a predictable branch and nothing else.
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "sph/implicit_viscosity.hpp"
#include "sph/laplacian_correction.hpp"
#include "sph/pair_fields.hpp"

namespace sphfdem {

struct RateTerms {
  double h = 0.0;       // smoothing length [m]
  double eta2 = 0.0;    // Morris' regulariser 0.01 h^2 [m^2]
  double alpha = 0.0;   // Monaghan's artificial viscosity [1]; 0: none
  double delta_term = 0.0;  // delta-SPH density diffusion, delta h c0 [m^2/s]; 0: none
  double k_h = 0.0;     // Fourtakas et al. 2019's hydrostatic part, rho0 / c0^2 [s^2/m^2]; 0: plain delta-SPH
  Real3 g{};            // body force [m/s^2]
  double rho0 = 0.0;    // reference density [kg/m^3]
  double background_pressure = 0.0;  // [Pa]
  bool wall_tension = false;  // walls may take pressures below the background
  bool correct = false;   // kernel correction (Bonet & Lok 1999) and the Laplacian's renormalisation
  bool viscous = false;   // the material has a laminar viscous term (Eq. 21, or Newtonian mu > 0)
  bool fused = false;     // inviscid and uncorrected: continuity runs inside the momentum pass
  bool tensor = false;    // the Laplacian's tensor renormalisation (correct && viscous)
  bool implicit = false;  // the viscous term goes into the implicit step's coupling, not the force
  bool pair_rate = false; // Eq. 21 at each pair's own shear rate
  bool budget = false;    // per-particle powers of the energy budget
  bool energy = false;    // the EOS depends on the internal energy (Eq. 12 is integrated)
  bool stress = false;    // a soil's stress tensor (sph/granular_flow.hpp): its deviator in momentum
  bool wall_friction = false;  // a soil beside Coulomb walls (sph/wall_friction.hpp)
  std::size_t friction_field = 0;  // the index of the friction's first field in P.material
  double artificial_stress_exponent = 0.0;  // n of (W_ij / W(dp))^n; 0: no artificial stress
  double w_dp = 0.0;      // W(dp) [1/m^3]
  double damping = 0.0;   // [sph] velocity_damping [1/s]: a = ... - zeta v (bringing states to rest)
  std::int64_t carried_begin = 0, carried_end = 0;  // ids of the walls a structure carries
};

// A fluid particle's sums over its neighbours in the velocity-gradient pass, which both
// particles of a pair add to (sph/velocity_gradient.cpp).
struct GradientSums {
  double drho = 0, ddelta = 0, count = 0;
  double g[9] = {};  // sum V_j F (v_j - v_i) (x) x_ij, row-major
  double b[6] = {};  // -sum V_j F x_ij (x) x_ij: xx, xy, xz, yy, yz, zz
  double lap = 0;    // -sum V_j F r^4 / (r^2 + eta^2)
};

// Work arrays of one evaluation of the rates; sized by the parts that fill them.

struct RateWork {
  std::vector<GradientSums> sums;  // per fluid particle (the velocity-gradient pass)
  std::vector<LaplacianMoments> moments;  // per fluid particle, the same pass (terms.tensor)
  std::vector<double> volume;      // m / rho per particle [m^3] (once per particle, not per pair)
  std::vector<double> sound;       // sound speed per particle [m/s]
  std::vector<double> prho2;       // p / rho^2 per particle
  std::vector<PairIn> pair_in;     // per fluid particle (the momentum pass)
  std::vector<PairOut> pair_out;
  std::vector<double> lap_tensor;  // 6 per fluid particle: the viscous term's correction tensor
  std::vector<double> grad_v;      // 9 per fluid particle: the velocity gradient (pair_rate)
  ViscousCoupling coupling;        // the viscous pair coefficients (implicit)
  std::vector<std::size_t> cursor; // per fluid particle: the next free slot of its coupling row (implicit)
  std::vector<double> power_visc, power_av, power_delta, power_wall;  // [W] per fluid particle (budget)
  // A soil (sph/granular_flow.hpp): s / rho^2 per particle, fluid and walls (6 each); the
  // artificial stress per fluid particle (6); the walls' extrapolated deviator (6 per wall);
  // per fluid particle, 1 where its artificial stress is nonzero (in tension): a pair with none
  // on either side skips the weight (W_ij / W(dp))^n, a pow that was a third of a soil's step.
  std::vector<double> stress_term, artificial, wall_deviator;
  std::vector<std::uint8_t> tension;
  // Coulomb walls (sph/wall_friction.hpp): mu per wall (-1: no-slip), and each Coulomb wall's
  // normal towards the soil near it (3 per wall; zero for the others and where no soil is near).
  std::vector<double> wall_mu, wall_normal;
  // Sleeping deposits (SphSystem::mark_sleepers), per fluid particle; empty when the scene has
  // none. asleep: 1 for a sleeper (its state and corrections are frozen: the passes compute
  // only its pairs with awake particles, for their sake). idle: 1 for a sleeper with no awake
  // particle in its stencil: it has no such pair, and the passes skip it. awake: the marks of
  // the grid for that test.
  std::vector<std::uint8_t> asleep, idle, awake;
};

// The velocity the viscous rates see: the step's start velocity with implicit viscosity
// (SphSystem::mark_step_start), otherwise the particles' own.
struct ViscousVelocity {
  const double* x = nullptr;
  const double* y = nullptr;
  const double* z = nullptr;
};

}  // namespace sphfdem
