#include "sph/eos_tait.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace sphfdem {

TaitEos::TaitEos(const TaitParams& p) : p_(p), b_(p.reference_density * p.sound_speed * p.sound_speed / p.gamma) {
  SPHFDEM_REQUIRE(input, p.reference_density > 0.0 && p.sound_speed > 0.0 && p.gamma >= 1.0,
                  "Tait EOS needs rho0 > 0, c0 > 0 and gamma >= 1");
}

double TaitEos::pressure(double rho) const {
  return b_ * (std::pow(rho / p_.reference_density, p_.gamma) - 1.0) + p_.background_pressure;
}

double TaitEos::sound_speed(double rho) const {
  return p_.sound_speed * std::pow(rho / p_.reference_density, 0.5 * (p_.gamma - 1.0));
}

double TaitEos::density_from_pressure(double p) const {
  // Clamped so that a strongly negative extrapolated wall pressure gives a small positive
  // density, not a NaN.
  const double base = std::max((p - p_.background_pressure) / b_ + 1.0, 1e-6);
  return p_.reference_density * std::pow(base, 1.0 / p_.gamma);
}

}  // namespace sphfdem
