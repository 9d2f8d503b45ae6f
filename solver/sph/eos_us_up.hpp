#pragma once
// Linear Us-Up Mie-Grueneisen equation of state, Bao et al. 2023, Eq. 13-20 (the form of the
// Abaqus/Explicit manual, "Mie-Grueneisen equations of state"):
//   eta = 1 - rho0/rho,  p_H = rho0 c0^2 eta / (1 - s eta)^2,
//   p = p_H (1 - Gamma0 eta / 2) + Gamma0 rho0 E_m.
// p is positive in compression. The Hugoniot p_H is singular at eta = 1/s, i.e. at the
// density rho0 s/(s - 1) when s > 1: states at or beyond it are rejected with an error that
// names the density and the limit, never a NaN or an infinity.
#include <string>

namespace sphfdem {

struct UsUpParams {
  double reference_density = 0.0;  // rho0 [kg/m^3]
  double sound_speed = 0.0;        // c0 [m/s]
  double slope = 0.0;              // s [1]
  double gamma0 = 0.0;             // Gamma0 [1]
};

class UsUpEos {
 public:
  explicit UsUpEos(const UsUpParams& params);

  // True when rho is below the singular compression (always true for s <= 1).
  bool admissible(double rho) const;
  // Largest admissible density, or +infinity when s <= 1.
  double singular_density() const;

  // Pressure [Pa] at density rho [kg/m^3] and specific internal energy e [J/kg]. Throws
  // Error(instability) for an inadmissible state.
  double pressure(double rho, double e) const;
  // Isentropic sound speed [m/s]: c^2 = dp/drho|_e + (p/rho^2) dp/de|_rho. Throws for an
  // inadmissible state or one where c^2 <= 0 (extreme tension).
  double sound_speed(double rho, double e) const;
  // Does the pressure depend on the internal energy? If not, the energy equation (Eq. 12) need
  // not be integrated.
  bool depends_on_energy() const { return p_.gamma0 != 0.0; }

  const UsUpParams& params() const { return p_; }

 private:
  double eta(double rho) const { return (rho - p_.reference_density) / rho; }
  void check(double rho) const;
  UsUpParams p_;
};

}  // namespace sphfdem
