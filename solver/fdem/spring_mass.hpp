#pragma once
// A point mass on a linear spring to a fixed anchor: the smallest structure the explicit
// integrator can step. Its exact critical step is 2/omega = 2 sqrt(m/k).
#include "time/mechanical_system.hpp"

namespace sphfdem {

class SpringMass final : public MechanicalSystem {
 public:
  SpringMass(double mass, double stiffness);
  std::size_t dof_count() const override { return 1; }
  std::span<const double> inverse_mass() const override { return {&inverse_mass_, 1}; }
  void forces(std::span<const double> u, std::span<double> f) override;
  // A single spring-mass: omega = sqrt(k/m), so the estimate 2/omega is exact.
  double stable_step() const override;
  double strain_energy(std::span<const double> u) const override;
  std::string dof_name(std::size_t) const override { return "mass (x)"; }
  MeshFields mesh_fields(std::span<const double> u, std::span<const double> v) const override;
  std::size_t probe_dof() const override { return 0; }

 private:
  double mass_, stiffness_, inverse_mass_;
};

}  // namespace sphfdem
