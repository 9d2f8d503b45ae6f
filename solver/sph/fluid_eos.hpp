#pragma once
// The EOS of an SPH material, one of the models the scene can name: Tait or Us-Up
// Mie-Grueneisen. Evaluated once per particle per step, never per pair.
#include <variant>

#include "sph/flow_params.hpp"
#include "sph/eos_tait.hpp"
#include "sph/eos_us_up.hpp"

namespace sphfdem {

class FluidEos {
 public:
  explicit FluidEos(const MaterialParams& m);
  double pressure(double rho, double e) const;
  double sound_speed(double rho, double e) const;
  double density_from_pressure(double p) const;  // at e = 0, for wall particles
  bool admissible(double rho) const;
  bool depends_on_energy() const;
  // Specific energy stored by compression [J/kg]: int_rho0^rho p / rho'^2 drho' for a
  // barotropic EOS (5-point Gauss-Legendre), e itself for an energy-dependent one.
  double stored_energy(double rho, double e) const;
  double reference_density() const { return rho0_; }
  double reference_sound_speed() const { return c0_; }

 private:
  std::variant<TaitEos, UsUpEos> model_;
  double rho0_, c0_, background_;
};

}  // namespace sphfdem
