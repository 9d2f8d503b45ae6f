#include "sph/rheology.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace sphfdem {

Rheology::Rheology(const MaterialParams& m)
    : bingham_(m.rheology == RheologyModel::bingham),
      mu_(m.dynamic_viscosity),
      tau0_(m.yield_stress),
      eta0_(m.eta0),
      k_(m.consistency),
      n_(m.flow_index),
      gamma_c_(bingham_ && m.eta0 > 0.0 ? m.yield_stress / m.eta0 : 0.0),
      gamma_c_n_(0.0) {
  if (bingham_) {
    SPHFDEM_REQUIRE(input, eta0_ > 0.0 && k_ > 0.0, "Bingham rheology needs eta0 > 0 and consistency > 0");
    gamma_c_n_ = power(gamma_c_);
    if (m.friction_angle > 0.0) {
      pressure_dependent_ = true;
      tan_phi_ = std::tan(m.friction_angle * std::acos(-1.0) / 180.0);
    }
  }
}

double Rheology::power(double x) const { return n_ == 1.0 ? x : std::pow(x, n_); }

double Rheology::viscosity_bound(double fallback) const {
  if (!bingham_) return mu_;
  if (pressure_dependent_) return fallback;  // the yield stress, and with it the apparent viscosity, is unbounded
  // For n = 1 the apparent viscosity lies between k and eta0; for n < 1 it falls from eta0.
  if (n_ == 1.0) return std::max(eta0_, k_);
  if (n_ < 1.0) return std::max(eta0_, viscosity(gamma_c_ * (1.0 + 1e-12)));
  return fallback;
}

}  // namespace sphfdem
