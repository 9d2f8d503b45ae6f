// Us-Up Mie-Grueneisen EOS (Eq. 13-20): Hugoniot identity, sound speed, singular guard.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "sph/eos_us_up.hpp"

namespace sphfdem {
namespace {

constexpr double rho0 = 1000.0, c0 = 1480.0, s = 1.79;

TEST(UsUpEos, HugoniotStateGivesRankineHugoniotPressureForAnyGamma) {
  for (double g : {0.0, 0.3, 1.0, 2.0, 4.0}) {
    const UsUpEos eos({rho0, c0, s, g});
    for (double up : {0.1, 10.0, 100.0, 500.0}) {
      const double us = c0 + s * up;
      const double rho = rho0 * us / (us - up);
      // The state itself carries a round-off of ~eps in rho, i.e. ~eps/eta in eta = Up/Us:
      // that, not the EOS, bounds the agreement at small Up.
      const double conditioning = 8e-16 * us / up;
      EXPECT_NEAR(eos.pressure(rho, 0.5 * up * up), rho0 * us * up,
                  std::max(1e-12, conditioning) * rho0 * us * up)
          << "Gamma0 " << g << " Up " << up;
    }
  }
}

TEST(UsUpEos, ZeroPressureAtReferenceState) {
  const UsUpEos eos({rho0, c0, s, 2.0});
  EXPECT_EQ(eos.pressure(rho0, 0.0), 0.0);
}

TEST(UsUpEos, PressureIsLinearInEnergyWithSlopeGammaRho0) {
  const UsUpEos eos({rho0, c0, s, 0.7});
  const double rho = 1010.0;
  EXPECT_NEAR(eos.pressure(rho, 1000.0) - eos.pressure(rho, 0.0), 0.7 * rho0 * 1000.0, 1e-6);
  EXPECT_TRUE(eos.depends_on_energy());
  EXPECT_FALSE(UsUpEos({rho0, c0, s, 0.0}).depends_on_energy());
}

TEST(UsUpEos, SoundSpeedAtRestIsC0) {
  for (double g : {0.0, 0.5, 2.0}) {
    EXPECT_NEAR(UsUpEos({rho0, c0, s, g}).sound_speed(rho0, 0.0), c0, 1e-9 * c0);
  }
}

TEST(UsUpEos, SoundSpeedMatchesFiniteDifferenceAwayFromRest) {
  const UsUpEos eos({rho0, c0, s, 0.0});  // Gamma0 = 0: isentropes are lines of any E
  const double rho = 1100.0, h = 1e-3;
  const double fd = (eos.pressure(rho + h, 0.0) - eos.pressure(rho - h, 0.0)) / (2.0 * h);
  EXPECT_NEAR(eos.sound_speed(rho, 0.0), std::sqrt(fd), 1e-6 * std::sqrt(fd));
}

TEST(UsUpEos, SingularCompressionIsAClearError) {
  const UsUpEos eos({rho0, c0, s, 0.5});
  const double rho_singular = rho0 * s / (s - 1.0);
  EXPECT_NEAR(eos.singular_density(), rho_singular, 1e-9);
  EXPECT_FALSE(eos.admissible(rho_singular));
  EXPECT_FALSE(eos.admissible(1.1 * rho_singular));
  EXPECT_TRUE(eos.admissible(0.999 * rho_singular));
  for (double rho : {rho_singular, 1.2 * rho_singular}) {
    try {
      (void)eos.pressure(rho, 0.0);
      FAIL() << "no error at rho = " << rho;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::instability);
      EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos);
    }
  }
  EXPECT_THROW((void)eos.sound_speed(rho_singular, 0.0), Error);
}

TEST(UsUpEos, SlopeAtMostOneIsNeverSingular) {
  const UsUpEos eos({rho0, c0, 1.0, 0.0});
  EXPECT_TRUE(std::isinf(eos.singular_density()));
  EXPECT_TRUE(std::isfinite(eos.pressure(1e6, 0.0)));
}

TEST(UsUpEos, NonPositiveOrNonFiniteDensityIsRejected) {
  const UsUpEos eos({rho0, c0, s, 0.0});
  EXPECT_THROW((void)eos.pressure(0.0, 0.0), Error);
  EXPECT_THROW((void)eos.pressure(-5.0, 0.0), Error);
  EXPECT_THROW((void)eos.pressure(NAN, 0.0), Error);
}

TEST(UsUpEos, BadParametersAreInputErrors) {
  try {
    UsUpEos eos({-1.0, c0, s, 0.0});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
  }
}

}  // namespace
}  // namespace sphfdem
