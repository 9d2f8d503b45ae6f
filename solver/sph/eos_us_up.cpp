#include "sph/eos_us_up.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace sphfdem {

UsUpEos::UsUpEos(const UsUpParams& params) : p_(params) {
  SPHFDEM_REQUIRE(input, p_.reference_density > 0.0 && std::isfinite(p_.reference_density),
                  "Us-Up EOS: reference density must be > 0 kg/m^3, got " << p_.reference_density);
  SPHFDEM_REQUIRE(input, p_.sound_speed > 0.0 && std::isfinite(p_.sound_speed),
                  "Us-Up EOS: sound speed c0 must be > 0 m/s, got " << p_.sound_speed);
  SPHFDEM_REQUIRE(input, p_.slope >= 0.0 && std::isfinite(p_.slope),
                  "Us-Up EOS: slope s must be >= 0, got " << p_.slope);
  SPHFDEM_REQUIRE(input, p_.gamma0 >= 0.0 && std::isfinite(p_.gamma0),
                  "Us-Up EOS: Gamma0 must be >= 0, got " << p_.gamma0);
}

double UsUpEos::singular_density() const {
  if (p_.slope <= 1.0) return std::numeric_limits<double>::infinity();
  return p_.reference_density * p_.slope / (p_.slope - 1.0);
}

bool UsUpEos::admissible(double rho) const {
  if (!(rho > 0.0) || !std::isfinite(rho)) return false;
  return 1.0 - p_.slope * eta(rho) > 0.0;
}

void UsUpEos::check(double rho) const {
  SPHFDEM_REQUIRE(instability, admissible(rho),
                  "Us-Up EOS: density " << rho << " kg/m^3 (eta = " << (rho > 0 ? eta(rho) : NAN)
                                        << ") is at or beyond the singular compression eta = 1/s = "
                                        << (p_.slope > 0 ? 1.0 / p_.slope : INFINITY) << " (density "
                                        << singular_density() << " kg/m^3); the state is not admissible");
}

double UsUpEos::pressure(double rho, double e) const {
  check(rho);
  const double x = eta(rho);
  const double denom = 1.0 - p_.slope * x;
  const double p_h = p_.reference_density * p_.sound_speed * p_.sound_speed * x / (denom * denom);
  return p_h * (1.0 - 0.5 * p_.gamma0 * x) + p_.gamma0 * p_.reference_density * e;
}

double UsUpEos::sound_speed(double rho, double e) const {
  check(rho);
  const double rho0 = p_.reference_density;
  const double c0sq = p_.sound_speed * p_.sound_speed;
  const double x = eta(rho);
  const double denom = 1.0 - p_.slope * x;
  const double p_h = rho0 * c0sq * x / (denom * denom);
  const double dph_deta = rho0 * c0sq * (1.0 + p_.slope * x) / (denom * denom * denom);
  const double dp_deta = dph_deta * (1.0 - 0.5 * p_.gamma0 * x) - 0.5 * p_.gamma0 * p_h;
  const double deta_drho = rho0 / (rho * rho);
  const double p = p_h * (1.0 - 0.5 * p_.gamma0 * x) + p_.gamma0 * rho0 * e;
  const double c2 = dp_deta * deta_drho + p / (rho * rho) * p_.gamma0 * rho0;
  SPHFDEM_REQUIRE(instability, c2 > 0.0 && std::isfinite(c2),
                  "Us-Up EOS: no real sound speed at density " << rho << " kg/m^3 and energy " << e
                                                               << " J/kg (c^2 = " << c2 << " m^2/s^2)");
  return std::sqrt(c2);
}

}  // namespace sphfdem
