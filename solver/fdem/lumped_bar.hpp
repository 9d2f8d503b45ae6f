#pragma once
// A 1D linear-elastic bar of equal 2-node elements with lumped (row-sum) mass, in axial
// motion: the one-dimensional forerunner of the tetrahedral blocks. Element e joins nodes e
// and e+1 and carries the axial force N_e = E A (u_{e+1} - u_e) / L_e. Its stable-step
// estimate is Eq. 32 in 1D, L_e sqrt(rho / E), which sits below the exact 2/omega_max.
#include <string>
#include <vector>

#include "time/mechanical_system.hpp"

namespace sphfdem {

struct LumpedBarParams {
  double length = 0.0;          // [m]
  double area = 0.0;            // [m^2]
  double density = 0.0;         // [kg/m^3]
  double youngs_modulus = 0.0;  // [Pa]
  long elements = 0;
  bool fix_left = true;
  bool fix_right = false;
};

class LumpedBar final : public MechanicalSystem {
 public:
  explicit LumpedBar(const LumpedBarParams& params);
  std::size_t dof_count() const override { return inverse_mass_.size(); }
  std::span<const double> inverse_mass() const override { return inverse_mass_; }
  void forces(std::span<const double> u, std::span<double> f) override;
  double stable_step() const override;
  double strain_energy(std::span<const double> u) const override;
  std::string dof_name(std::size_t dof) const override { return "node " + std::to_string(dof); }
  MeshFields mesh_fields(std::span<const double> u, std::span<const double> v) const override;
  std::size_t probe_dof() const override;

  const LumpedBarParams& params() const { return p_; }
  double element_length() const { return p_.length / static_cast<double>(p_.elements); }
  bool is_fixed(std::size_t node) const { return inverse_mass_[node] == 0.0; }

 private:
  LumpedBarParams p_;
  std::vector<double> inverse_mass_;
  std::vector<double> element_force_;  // scratch, sized once: no allocation per step
};

}  // namespace sphfdem
