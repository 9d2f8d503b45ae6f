#include "time/central_difference.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"

namespace sphfdem {

namespace {
// Below this many degrees of freedom a loop runs on one thread: starting a parallel region
// costs more than the loop. Results do not depend on it (every entry is written by one thread).
constexpr long parallel_threshold = 4096;
}  // namespace

void velocity_verlet_step(MechanicalSystem& system, double h, std::vector<double>& u, std::vector<double>& v,
                          std::vector<double>& a, std::vector<double>& f) {
  for (std::size_t q = 0; q < u.size(); ++q) {
    v[q] += 0.5 * h * a[q];
    u[q] += h * v[q];
  }
  system.forces(u, f);
  system.commit_history();
  const auto im = system.inverse_mass();
  for (std::size_t q = 0; q < f.size(); ++q) a[q] = im[q] * f[q];
  for (std::size_t q = 0; q < u.size(); ++q) v[q] += 0.5 * h * a[q];
}

CentralDifference::CentralDifference(MechanicalSystem& system, std::vector<double> u0,
                                     std::vector<double> v0, double dt)
    : system_(system), dt_(dt), u_(std::move(u0)), v_half_(std::move(v0)) {
  const std::size_t n = system_.dof_count();
  SPHFDEM_VERIFY(u_.size() == n && v_half_.size() == n, "state size does not match the system");
  SPHFDEM_VERIFY(dt_ > 0.0 && std::isfinite(dt_), "time step must be positive and finite");
  a_.assign(n, 0.0);
  f_.assign(n, 0.0);
  accelerations();
  // v_{1/2} = v_0 + dt/2 a_0
  for (std::size_t i = 0; i < n; ++i) v_half_[i] += 0.5 * dt_ * a_[i];
}

void CentralDifference::accelerations() {
  system_.forces(u_, f_);
  system_.commit_history();
  const auto inv_m = system_.inverse_mass();
  const long n = static_cast<long>(u_.size());
#pragma omp parallel for schedule(static) if (n >= parallel_threshold)
  for (long i = 0; i < n; ++i) a_[i] = inv_m[i] * f_[i];
}

void CentralDifference::step() {
  const long n = static_cast<long>(u_.size());
  const double dt = dt_;
#pragma omp parallel for schedule(static) if (n >= parallel_threshold)
  for (long i = 0; i < n; ++i) u_[i] += dt * v_half_[i];
  accelerations();
#pragma omp parallel for schedule(static) if (n >= parallel_threshold)
  for (long i = 0; i < n; ++i) v_half_[i] += dt * a_[i];
  ++step_;
}

std::vector<double> CentralDifference::velocity() const {
  std::vector<double> v(u_.size());
  for (std::size_t i = 0; i < u_.size(); ++i) v[i] = v_half_[i] - 0.5 * dt_ * a_[i];
  return v;
}

double CentralDifference::kinetic_energy() const {
  const auto inv_m = system_.inverse_mass();
  const std::vector<double> v = velocity();
  std::vector<double> e(v.size(), 0.0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (inv_m[i] > 0.0) e[i] = 0.5 * v[i] * v[i] / inv_m[i];
  }
  return pairwise_sum(e);
}

double CentralDifference::staggered_kinetic_energy() const {
  const auto inv_m = system_.inverse_mass();
  std::vector<double> e(u_.size(), 0.0);
  for (std::size_t i = 0; i < u_.size(); ++i) {
    if (inv_m[i] > 0.0) e[i] = 0.5 * (v_half_[i] - dt_ * a_[i]) * v_half_[i] / inv_m[i];
  }
  return pairwise_sum(e);
}

void CentralDifference::save(IntegratorState& state) const {
  state.step = step_;
  state.u.assign(u_.begin(), u_.end());
  state.v_half.assign(v_half_.begin(), v_half_.end());
  state.a.assign(a_.begin(), a_.end());
}

std::vector<double> CentralDifference::velocity(const IntegratorState& state) const {
  std::vector<double> v(state.u.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = state.v_half[i] - 0.5 * dt_ * state.a[i];
  return v;
}

void CentralDifference::save_state(StateArchive& a, const std::string& prefix) const {
  a.put_integer(prefix + "step", step_);
  a.put_real(prefix + "dt", dt_);
  a.put(prefix + "u", std::span<const double>(u_));
  a.put(prefix + "v_half", std::span<const double>(v_half_));
  a.put(prefix + "a", std::span<const double>(a_));
}

void CentralDifference::restore_state(const StateArchive& a, const std::string& prefix) {
  const double dt = a.real(prefix + "dt");
  SPHFDEM_REQUIRE(input, dt == dt_, a.source << ": the checkpoint's step is " << dt << " s; this run's is " << dt_ << " s");
  step_ = static_cast<long>(a.integer(prefix + "step"));
  a.doubles_into(prefix + "u", u_);
  a.doubles_into(prefix + "v_half", v_half_);
  a.doubles_into(prefix + "a", a_);
}

void CentralDifference::restore(long step, const std::vector<double>& u, const std::vector<double>& v) {
  SPHFDEM_VERIFY(u.size() == u_.size() && v.size() == u_.size(), "restored state has the wrong size");
  step_ = step;
  u_ = u;
  accelerations();
  for (std::size_t i = 0; i < u_.size(); ++i) v_half_[i] = v[i] + 0.5 * dt_ * a_[i];
}

}  // namespace sphfdem
