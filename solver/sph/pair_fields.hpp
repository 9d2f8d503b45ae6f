#pragma once
// The momentum pass's packed copies of a fluid particle's fields that its pairs read (velocity,
// density, mass, p / rho^2, sound speed, volume), one cache line each, and of the sums its
// pairs add to (acceleration, and the density rate of the fused pass). Apart from
// rate_terms.hpp so that the AVX-512 file of sph/pair_scalars.hpp can read them without Eigen.
namespace sphfdem {

struct alignas(64) PairIn {
  double vx, vy, vz, rho, m, prho2, c, vol;
};
struct alignas(32) PairOut {
  double ax, ay, az, drho;
};

}  // namespace sphfdem
