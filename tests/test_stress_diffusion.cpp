// [material] stress_diffusion (sph/granular_flow.hpp, add_stress_diffusion): the delta-SPH form
// applied to the stress tensor moves stress between particles without creating any, leaves a
// linear stress field alone where the support is full, flows from high to low, and does not
// depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "core/random.hpp"
#include "core/threads.hpp"
#include "sph/granular_flow.hpp"
#include "sph/kernel.hpp"
#include "sph/neighbour_grid.hpp"

namespace sphfdem {
namespace {

// A lattice of n^3 soil particles, spacing dp, jittered by `jitter` dp, with the granular
// fields (stress, stress rate, plastic work) and unit density.
struct Soil {
  static constexpr double dp = 0.01, h = 1.3 * dp;
  int n;
  ParticleArrays P;
  std::vector<double> volume;
  Soil(int n_, double jitter, std::uint64_t seed) : n(n_) {
    Random rng(seed);
    const std::size_t count = static_cast<std::size_t>(n) * n * n;
    P.fluid = count;
    P.resize(count);
    for (int k = 0, q = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i, ++q) {
          P.x[q] = (i + 0.5 + jitter * rng.uniform(-1, 1)) * dp;
          P.y[q] = (j + 0.5 + jitter * rng.uniform(-1, 1)) * dp;
          P.z[q] = (k + 0.5 + jitter * rng.uniform(-1, 1)) * dp;
          P.rho[q] = 1500.0, P.mass[q] = 1500.0 * dp * dp * dp;
        }
    // GranularFlow::state_fields()'s order: stress (6), stress rate (6), plastic dissipation.
    for (const char* name : {"s0", "s1", "s2", "s3", "s4", "s5", "r0", "r1", "r2", "r3", "r4", "r5", "w"})
      P.add_material_field({name, "", 0, 0.0});
    volume.assign(count, dp * dp * dp);
  }
  double& stress(int a, std::size_t i) { return P.material[GranularFlow::stress + a].values[i]; }
  double rate(int a, std::size_t i) const { return P.material[GranularFlow::stress_rate + a].values[i]; }
  void diffuse(double zeta_h_c0) {
    NeighbourGrid grid({0.0, 0.0, 0.0}, {n * dp, n * dp, n * dp}, {false, false, false}, 2.0 * h);
    grid.build(P.x.data(), P.y.data(), P.z.data(), P.fluid, P.fluid);
    add_stress_diffusion(P, grid, CubicSplineKernel(h), zeta_h_c0, volume.data());
  }
};

TEST(StressDiffusion, MovesStressWithoutCreatingAny) {
  Soil s(10, 0.2, 3);
  Random rng(5);
  for (std::size_t i = 0; i < s.P.fluid; ++i)
    for (int a = 0; a < 6; ++a) s.stress(a, i) = rng.uniform(-1e4, 1e3);
  s.diffuse(0.04);
  for (int a = 0; a < 6; ++a) {
    double total = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < s.P.fluid; ++i) total += s.volume[i] * s.rate(a, i), scale += s.volume[i] * std::fabs(s.rate(a, i));
    ASSERT_GT(scale, 0.0);
    EXPECT_LT(std::fabs(total), 1e-12 * scale) << "component " << a;
  }
}

TEST(StressDiffusion, LeavesALinearFieldAloneWhereTheSupportIsFull) {
  Soil s(12, 0.0, 1);
  // sigma_zz = -rho g depth, the lateral stresses K0 of it: a geostatic state.
  for (std::size_t i = 0; i < s.P.fluid; ++i) {
    const double szz = -1500.0 * 9.81 * (0.12 - s.P.z[i]);
    s.stress(2, i) = szz, s.stress(0, i) = s.stress(1, i) = 0.43 * szz;
  }
  s.diffuse(0.04);
  const double support = 2.0 * Soil::h, side = 12 * Soil::dp;
  long interior = 0;
  double edge = 0.0;
  for (std::size_t i = 0; i < s.P.fluid; ++i) {
    const double x = s.P.x[i], y = s.P.y[i], z = s.P.z[i];
    const bool inside = std::min({x, y, z, side - x, side - y, side - z}) > support;
    for (int a = 0; a < 6; ++a) {
      if (inside)
        EXPECT_NEAR(s.rate(a, i), 0.0, 1e-6) << i << " component " << a;  // Pa/s, against terms of 1e5
      else
        edge = std::max(edge, std::fabs(s.rate(a, i)));
    }
    interior += inside ? 1 : 0;
  }
  EXPECT_GT(interior, 100);
  // Near a face the support is cut and the sum is not zero: the term's known edge effect.
  EXPECT_GT(edge, 1.0);
}

TEST(StressDiffusion, AHighStressSpreadsToItsNeighbours) {
  Soil s(9, 0.0, 1);
  const std::size_t centre = (4 * 9 + 4) * 9 + 4;
  s.stress(3, centre) = 1e3;  // a shear stress on one particle
  s.diffuse(0.04);
  EXPECT_LT(s.rate(3, centre), 0.0);
  const std::size_t right = centre + 1, above = centre + 81;
  EXPECT_GT(s.rate(3, right), 0.0);
  EXPECT_GT(s.rate(3, above), 0.0);
  EXPECT_EQ(s.rate(0, centre), 0.0);  // the other components had nothing to diffuse
}

TEST(StressDiffusion, IsTheSameOnOneAndTwoThreads) {
  std::vector<double> rates[2];
  for (int t = 0; t < 2; ++t) {
    const ThreadScope scope(t + 1);
    Soil s(10, 0.3, 8);
    Random rng(9);
    for (std::size_t i = 0; i < s.P.fluid; ++i)
      for (int a = 0; a < 6; ++a) s.stress(a, i) = rng.uniform(-1e4, 1e3);
    s.diffuse(0.04);
    for (int a = 0; a < 6; ++a)
      for (std::size_t i = 0; i < s.P.fluid; ++i) rates[t].push_back(s.rate(a, i));
  }
  EXPECT_EQ(rates[0], rates[1]);
}

}  // namespace
}  // namespace sphfdem
