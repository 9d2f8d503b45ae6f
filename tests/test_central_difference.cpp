// Central-difference integrator (Eq. 28-31) on closed-form problems.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "fdem/lumped_bar.hpp"
#include "fdem/spring_mass.hpp"
#include "time/central_difference.hpp"

namespace sphfdem {
namespace {

TEST(CentralDifference, SpringMassFollowsTheExactDiscreteSolution) {
  // With v_{1/2} = v_0 + dt/2 a_0 and v_0 = 0 the scheme gives x_n = x0 cos(n Omega dt) with
  // sin(Omega dt / 2) = omega dt / 2, exactly.
  const double m = 2.0, k = 800.0, x0 = 0.01;
  SpringMass spring(m, k);
  const double omega = std::sqrt(k / m), dt = 0.3 * spring.stable_step();
  const double big_omega = 2.0 * std::asin(0.5 * omega * dt) / dt;
  CentralDifference cd(spring, {x0}, {0.0}, dt);
  for (int n = 1; n <= 2000; ++n) {
    cd.step();
    ASSERT_NEAR(cd.displacement()[0], x0 * std::cos(n * big_omega * dt), 1e-12) << "step " << n;
  }
}

TEST(CentralDifference, TimeIsStepCountTimesDtWithoutDrift) {
  SpringMass spring(1.0, 1.0);
  const double dt = 0.1;
  CentralDifference cd(spring, {1.0}, {0.0}, dt);
  for (int n = 0; n < 100000; ++n) cd.step();
  EXPECT_EQ(cd.time(), 100000 * dt);
  EXPECT_EQ(cd.step_index(), 100000);
}

TEST(CentralDifference, SpringMassStableStepIsTwoOverOmega) {
  EXPECT_DOUBLE_EQ(SpringMass(4.0, 100.0).stable_step(), 2.0 * std::sqrt(4.0 / 100.0));
}

TEST(CentralDifference, SaveAndRestoreReproduceTheTrajectory) {
  LumpedBar bar({1.0, 1e-4, 7800.0, 2e11, 8, true, false});
  std::vector<double> u0(9, 0.0);
  u0[8] = 1e-3;
  CentralDifference a(bar, u0, std::vector<double>(9, 0.0), 0.5 * bar.stable_step());
  for (int n = 0; n < 50; ++n) a.step();
  IntegratorState saved;
  a.save(saved);
  const auto v = a.velocity(saved);
  for (int n = 0; n < 50; ++n) a.step();
  CentralDifference b(bar, u0, std::vector<double>(9, 0.0), 0.5 * bar.stable_step());
  b.restore(saved.step, saved.u, v);
  for (int n = 0; n < 50; ++n) b.step();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(a.displacement()[i], b.displacement()[i], 1e-15);
}

TEST(LumpedBar, MassForcesAndStableStep) {
  const LumpedBarParams p{2.0, 1e-3, 2500.0, 3.8e10, 10, false, false};
  LumpedBar bar(p);
  // Total lumped mass equals rho A L.
  double mass = 0.0;
  for (double im : bar.inverse_mass()) mass += 1.0 / im;
  EXPECT_NEAR(mass, 2500.0 * 1e-3 * 2.0, 1e-12);
  // Internal forces sum to zero (momentum is conserved) for any displacement.
  std::vector<double> u(11), f(11);
  for (int i = 0; i < 11; ++i) u[i] = 1e-4 * std::sin(1.3 * i);
  bar.forces(u, f);
  EXPECT_NEAR(std::accumulate(f.begin(), f.end(), 0.0), 0.0, 1e-9);
  // A uniform stretch: strain energy E A L eps^2 / 2, end forces +-E A eps.
  const double eps = 1e-4;
  for (int i = 0; i < 11; ++i) u[i] = eps * 0.2 * i;
  bar.forces(u, f);
  EXPECT_NEAR(f[0], 3.8e10 * 1e-3 * eps, 1e-6);
  EXPECT_NEAR(f[10], -3.8e10 * 1e-3 * eps, 1e-6);
  EXPECT_NEAR(f[5], 0.0, 1e-6);
  EXPECT_NEAR(bar.strain_energy(u), 0.5 * 3.8e10 * 1e-3 * 2.0 * eps * eps, 1e-9);
  // Eq. 32 in 1D.
  EXPECT_DOUBLE_EQ(bar.stable_step(), 0.2 * std::sqrt(2500.0 / 3.8e10));
}

TEST(LumpedBar, FixedEndsDoNotMove) {
  LumpedBar bar({1.0, 1e-4, 7800.0, 2e11, 4, true, true});
  EXPECT_TRUE(bar.is_fixed(0));
  EXPECT_TRUE(bar.is_fixed(4));
  std::vector<double> u0 = {0.0, 1e-4, -2e-4, 1e-4, 0.0};
  CentralDifference cd(bar, u0, std::vector<double>(5, 0.0), 0.5 * bar.stable_step());
  for (int n = 0; n < 200; ++n) cd.step();
  EXPECT_EQ(cd.displacement()[0], 0.0);
  EXPECT_EQ(cd.displacement()[4], 0.0);
}

}  // namespace
}  // namespace sphfdem
