#pragma once
// Fixed and moving no-slip walls of particles, after Adami, Hu & Adams 2012 (J. Comput. Phys.
// 231:7057-7075), Eq. 22-28: each wall particle takes the Shepard average of the fluid around it
// for its pressure, with the body force's hydrostatic part (Eq. 27), and the mirror of the
// fluid's velocity about its prescribed one for no-slip (Eq. 22-23); its density follows from
// its pressure through the EOS. The pressure is clipped at the background unless the scene
// allows wall tension.
#include "sph/fluid_eos.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/particle_arrays.hpp"
#include "sph/rate_terms.hpp"

namespace sphfdem {

// Extrapolates every wall particle (indices fluid..size-1). `fluid_grid` holds the fluid alone,
// every particle marked (walls far from any fluid are skipped). With start != nullptr (implicit viscosity),
// the walls mirror the fluid's start velocity too, into start->[xyz][w] for the viscous rates.
// With wall_mu != nullptr (Coulomb walls, sph/wall_friction.hpp), a wall of mu >= 0 mirrors
// free-slip instead, v_w = v - 2 ((v - w_w) . n) n about its normal n (the direction to the
// fluid near it, weighted by W), which goes into wall_normal (3 per wall).
struct MirroredVelocity {
  double* x;
  double* y;
  double* z;
};
template <class K>
void extrapolate_walls(ParticleArrays& P, const NeighbourGrid& fluid_grid, const K& kernel,
                       const RateTerms& terms, const FluidEos& eos, const MirroredVelocity* start,
                       const double* wall_mu = nullptr, double* wall_normal = nullptr);

}  // namespace sphfdem
