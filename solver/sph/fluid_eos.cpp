#include "sph/fluid_eos.hpp"

#include <cmath>

#include "core/error.hpp"

namespace sphfdem {

namespace {
std::variant<TaitEos, UsUpEos> make(const MaterialParams& m) {
  if (m.eos == EosModel::tait) return TaitEos({m.reference_density, m.sound_speed, m.tait_gamma, m.background_pressure});
  return UsUpEos({m.reference_density, m.sound_speed, m.us_up_slope, m.gruneisen_gamma0});
}
}  // namespace

FluidEos::FluidEos(const MaterialParams& m)
    : model_(make(m)), rho0_(m.reference_density), c0_(m.sound_speed), background_(m.background_pressure) {}

double FluidEos::pressure(double rho, double e) const {
  if (const auto* t = std::get_if<TaitEos>(&model_)) return t->pressure(rho);
  return std::get<UsUpEos>(model_).pressure(rho, e) + background_;
}

double FluidEos::sound_speed(double rho, double e) const {
  if (const auto* t = std::get_if<TaitEos>(&model_)) return t->sound_speed(rho);
  return std::get<UsUpEos>(model_).sound_speed(rho, e);
}

double FluidEos::density_from_pressure(double p) const {
  if (const auto* t = std::get_if<TaitEos>(&model_)) return t->density_from_pressure(p);
  // Us-Up: Newton on p(rho, 0) = p from rho0; p(rho) is monotonic below the singular density.
  const UsUpEos& u = std::get<UsUpEos>(model_);
  double rho = rho0_;
  for (int i = 0; i < 50; ++i) {
    const double f = u.pressure(rho, 0.0) + background_ - p;
    const double c = u.sound_speed(rho, 0.0);
    const double next = rho - f / (c * c);
    const double limit = 0.5 * (rho + std::min(u.singular_density(), 1e3 * rho0_));
    rho = std::clamp(next, 1e-3 * rho0_, limit);
    if (std::fabs(f) <= 1e-12 * (std::fabs(p) + rho0_ * c0_ * c0_ * 1e-6)) break;
  }
  return rho;
}

bool FluidEos::admissible(double rho) const {
  if (!(rho > 0.0) || !std::isfinite(rho)) return false;
  if (const auto* u = std::get_if<UsUpEos>(&model_)) return u->admissible(rho);
  return true;
}

double FluidEos::stored_energy(double rho, double e) const {
  if (depends_on_energy()) return e;
  static constexpr double node[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                     0.9061798459386640};
  static constexpr double weight[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                       0.4786286704993665, 0.2369268850561891};
  const double mid = 0.5 * (rho + rho0_), half = 0.5 * (rho - rho0_);
  double sum = 0.0;
  for (int k = 0; k < 5; ++k) {
    const double r = mid + half * node[k];
    sum += weight[k] * pressure(r, 0.0) / (r * r);
  }
  return half * sum;
}

bool FluidEos::depends_on_energy() const {
  if (const auto* u = std::get_if<UsUpEos>(&model_)) return u->depends_on_energy();
  return false;
}

}  // namespace sphfdem
