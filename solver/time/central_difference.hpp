#pragma once
// Explicit central-difference integration, Bao et al. 2023 Eq. 28-31, in kick-drift form:
//   a_n = M^-1 f(u_n)
//   v_{n+1/2} = v_{n-1/2} + (dt_{n+1} + dt_n)/2 a_n      (Eq. 30)
//   u_{n+1}   = u_n + dt_{n+1} v_{n+1/2}                 (Eq. 31)
// started, as Abaqus does, with v_{1/2} = v_0 + dt/2 a_0. Time is t = n dt for a fixed step,
// never accumulated, so it does not drift with the step count (DESIGN.md §3).
#include <vector>

#include "time/mechanical_system.hpp"

namespace sphfdem {

// A copy of the integrator's state, kept so that the last good state can be written when a
// step goes bad. Saving into an existing one reuses its storage: no allocation per step.
struct IntegratorState {
  long step = 0;
  std::vector<double> u, v_half, a;
};

// One velocity-Verlet substep of h for a system whose velocity is kicked from outside between
// substeps (the structure inside the flow's step, model/coupled_stepper.hpp): the same central
// difference at integer-step velocities, v += h/2 a; u += h v; a = M^-1 f(u); v += h/2 a. f is
// scratch of the system's size.
void velocity_verlet_step(MechanicalSystem& system, double h, std::vector<double>& u, std::vector<double>& v,
                          std::vector<double>& a, std::vector<double>& f);

class CentralDifference {
 public:
  CentralDifference(MechanicalSystem& system, std::vector<double> u0, std::vector<double> v0,
                    double dt);

  void step();

  long step_index() const { return step_; }
  double time() const { return static_cast<double>(step_) * dt_; }
  double dt() const { return dt_; }
  const std::vector<double>& displacement() const { return u_; }
  const std::vector<double>& acceleration() const { return a_; }
  // Velocity at the current (integer) step, v_n = v_{n-1/2} + dt/2 a_n.
  std::vector<double> velocity() const;
  double kinetic_energy() const;
  // 1/2 v_{n-1/2}^T M v_{n+1/2}: with the potential energy at u_n, the energy that the central-
  // difference scheme conserves exactly for linear forces (its "shadow" energy; Hairer, Lubich
  // & Wanner, Geometric Numerical Integration, Sec. I.1.4 and IX), so a drift of it measures
  // forces that are not conservative rather than the step's O(dt^2) fluctuation.
  double staggered_kinetic_energy() const;

  // Restores a state saved from displacement() and velocity() at step n.
  void restore(long step, const std::vector<double>& u, const std::vector<double>& v);
  void save(IntegratorState& state) const;
  // Checkpoints: the step count, u_n, v_{n-1/2} and a_n exactly (restore() above recomputes
  // a_n, which would run the forces and move the structure's trial history). The system's own
  // history is its save_state's.
  void save_state(StateArchive& archive, const std::string& prefix) const;
  void restore_state(const StateArchive& archive, const std::string& prefix);
  // Velocity v_n of a saved state.
  std::vector<double> velocity(const IntegratorState& state) const;

 private:
  void accelerations();
  MechanicalSystem& system_;
  double dt_;
  long step_ = 0;
  std::vector<double> u_, v_half_, a_, f_;
};

}  // namespace sphfdem
