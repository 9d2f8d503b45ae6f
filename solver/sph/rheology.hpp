#pragma once
// Shear viscosity of the flowing material as a function of the shear rate
// gamma_dot = sqrt(2 D:D).
//  - newtonian: mu.
//  - bingham: Bao et al. 2023 Eq. 21, Abaqus' Herschel-Bulkley form regularised by eta0:
//      eta = eta0                                         if eta0 gamma_dot < tau0
//      eta = (tau0 + k (gamma_dot^n - gamma_c^n)) / gamma_dot  otherwise, gamma_c = tau0 / eta0
//    which is continuous at gamma_c and is the paper's Eq. 21 for n = 1.
#include <string>

#include "scene/scene.hpp"

namespace sphfdem {

class Rheology {
 public:
  explicit Rheology(const MaterialParams& m);
  double viscosity(double shear_rate) const {
    if (!bingham_) return mu_;
    if (shear_rate <= gamma_c_) return eta0_;
    return (tau0_ + k_ * (power(shear_rate) - gamma_c_n_)) / shear_rate;
  }
  bool is_bingham() const { return bingham_; }
  double yield_shear_rate() const { return gamma_c_; }
  // An upper bound of the viscosity where one exists (for n <= 1), else the given fallback.
  double viscosity_bound(double fallback) const;

 private:
  double power(double x) const;
  bool bingham_;
  double mu_, tau0_, eta0_, k_, n_, gamma_c_, gamma_c_n_;
};

}  // namespace sphfdem
