#include "fdem/spring_mass.hpp"

#include <cmath>

#include "core/error.hpp"

namespace sphfdem {

SpringMass::SpringMass(double mass, double stiffness)
    : mass_(mass), stiffness_(stiffness), inverse_mass_(1.0 / mass) {
  SPHFDEM_VERIFY(mass > 0.0 && stiffness > 0.0, "spring-mass needs positive mass and stiffness");
}

void SpringMass::forces(std::span<const double> u, std::span<double> f) { f[0] = -stiffness_ * u[0]; }

double SpringMass::stable_step() const { return 2.0 * std::sqrt(mass_ / stiffness_); }

double SpringMass::strain_energy(std::span<const double> u) const { return 0.5 * stiffness_ * u[0] * u[0]; }

MeshFields SpringMass::mesh_fields(std::span<const double> u, std::span<const double> v) const {
  // Drawn as the anchor at x = -1 m and the mass at x = u: one spring element between them.
  MeshFields m;
  m.positions = {-1.0, 0.0, 0.0, u[0], 0.0, 0.0};
  m.cells = {0, 1};
  m.node_fields.push_back({"displacement", {0.0, u[0]}});
  m.node_fields.push_back({"velocity", {0.0, v[0]}});
  m.element_fields.push_back({"spring_force", {-stiffness_ * u[0]}});
  return m;
}

}  // namespace sphfdem
