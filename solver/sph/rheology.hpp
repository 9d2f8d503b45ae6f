#pragma once
// Shear viscosity of the flowing material as a function of the shear rate
// gamma_dot = sqrt(2 D:D).
//  - newtonian: mu.
//  - bingham: Bao et al. 2023 Eq. 21, Abaqus' Herschel-Bulkley form regularised by eta0:
//      eta = eta0                                         if eta0 gamma_dot < tau0
//      eta = (tau0 + k (gamma_dot^n - gamma_c^n)) / gamma_dot  otherwise, gamma_c = tau0 / eta0
//    which is continuous at gamma_c and is the paper's Eq. 21 for n = 1.
//  - bingham with a friction angle phi > 0: the yield stress grows with the pressure,
//      tau_y = tau0 + max(p, 0) tan(phi)
//    (Mohr-Coulomb yield in a Bingham fluid, as Moriguchi et al. 2009, Acta Geotech. 4:57, model
//    dry sand with tau0 = cohesion), then Eq. 21 with tau_y in place of tau0.
#include <algorithm>
#include <cmath>
#include <string>

#include "sph/flow_params.hpp"

namespace sphfdem {

class Rheology {
 public:
  explicit Rheology(const MaterialParams& m);
  double viscosity(double shear_rate) const {
    if (!bingham_) return mu_;
    if (shear_rate <= gamma_c_) return eta0_;
    return (tau0_ + k_ * (power(shear_rate) - gamma_c_n_)) / shear_rate;
  }
  // With a pressure-dependent yield stress (friction angle > 0); the plain form otherwise.
  double viscosity(double shear_rate, double pressure) const {
    if (!pressure_dependent_) return viscosity(shear_rate);
    const double tau = yield_stress(pressure);
    const double gc = tau / eta0_;
    if (shear_rate <= gc) return eta0_;
    return (tau + k_ * (power(shear_rate) - power(gc))) / shear_rate;
  }
  // d tau / d gamma_dot, tau = viscosity * gamma_dot: the stiffness of a stress that follows
  // its own shear rate (sph_system.cpp, pair_shear_rate). eta0 below yield, k n gamma_dot^(n-1)
  // above.
  double tangent_viscosity(double shear_rate, double pressure) const {
    if (!bingham_) return mu_;
    if (shear_rate <= yield_stress(pressure) / eta0_) return eta0_;
    return n_ == 1.0 ? k_ : k_ * n_ * std::pow(shear_rate, n_ - 1.0);
  }
  // The yield stress at a pressure: tau0, plus p tan(phi) with a friction angle.
  double yield_stress(double pressure) const {
    return pressure_dependent_ ? tau0_ + std::max(pressure, 0.0) * tan_phi_ : tau0_;
  }
  bool is_bingham() const { return bingham_; }
  bool pressure_dependent() const { return pressure_dependent_; }
  double yield_shear_rate() const { return gamma_c_; }
  // An upper bound of the viscosity where one exists (for n <= 1), else the given fallback.
  double viscosity_bound(double fallback) const;

 private:
  double power(double x) const;
  bool bingham_, pressure_dependent_ = false;
  double mu_, tau0_, eta0_, k_, n_, gamma_c_, gamma_c_n_, tan_phi_ = 0.0;
};

}  // namespace sphfdem
