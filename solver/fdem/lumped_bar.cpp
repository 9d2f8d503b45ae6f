#include "fdem/lumped_bar.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"

namespace sphfdem {

LumpedBar::LumpedBar(const LumpedBarParams& params) : p_(params) {
  SPHFDEM_VERIFY(p_.elements >= 1 && p_.length > 0.0 && p_.area > 0.0 && p_.density > 0.0 &&
                     p_.youngs_modulus > 0.0,
                 "bar parameters must be positive");
  const std::size_t nodes = static_cast<std::size_t>(p_.elements) + 1;
  const double element_mass = p_.density * p_.area * element_length();
  std::vector<double> mass(nodes, 0.0);
  for (long e = 0; e < p_.elements; ++e) {
    mass[e] += 0.5 * element_mass;
    mass[e + 1] += 0.5 * element_mass;
  }
  inverse_mass_.resize(nodes);
  for (std::size_t i = 0; i < nodes; ++i) inverse_mass_[i] = 1.0 / mass[i];
  if (p_.fix_left) inverse_mass_.front() = 0.0;
  if (p_.fix_right) inverse_mass_.back() = 0.0;
  element_force_.assign(static_cast<std::size_t>(p_.elements), 0.0);
}

void LumpedBar::forces(std::span<const double> u, std::span<double> f) {
  const double stiffness = p_.youngs_modulus * p_.area / element_length();
  const long ne = p_.elements;
  const long nn = ne + 1;
  double* n_e = element_force_.data();
  // Element forces first, then a gather per node in a fixed order (DESIGN.md §4).
  // Serial below a few thousand nodes, where a parallel region costs more than the loop.
#pragma omp parallel if (nn >= 4096)
  {
#pragma omp for schedule(static)
    for (long e = 0; e < ne; ++e) n_e[e] = stiffness * (u[e + 1] - u[e]);
#pragma omp for schedule(static)
    for (long i = 0; i < nn; ++i) {
      double sum = 0.0;
      if (i < ne) sum += n_e[i];       // element to the right pulls node i towards +x
      if (i > 0) sum -= n_e[i - 1];    // element to the left pulls node i towards -x
      f[i] = sum;
    }
  }
}

double LumpedBar::stable_step() const {
  return element_length() * std::sqrt(p_.density / p_.youngs_modulus);
}

double LumpedBar::strain_energy(std::span<const double> u) const {
  const double stiffness = p_.youngs_modulus * p_.area / element_length();
  std::vector<double> e(static_cast<std::size_t>(p_.elements));
  for (long i = 0; i < p_.elements; ++i) {
    const double d = u[i + 1] - u[i];
    e[i] = 0.5 * stiffness * d * d;
  }
  return pairwise_sum(e);
}

std::size_t LumpedBar::probe_dof() const {
  // The free end when there is one, else the middle node.
  if (!p_.fix_right) return static_cast<std::size_t>(p_.elements);
  if (!p_.fix_left) return 0;
  return static_cast<std::size_t>(p_.elements) / 2;
}

MeshFields LumpedBar::mesh_fields(std::span<const double> u, std::span<const double> v) const {
  MeshFields m;
  const std::size_t nodes = dof_count();
  const double le = element_length();
  m.positions.resize(3 * nodes, 0.0);
  for (std::size_t i = 0; i < nodes; ++i) m.positions[3 * i] = le * static_cast<double>(i) + u[i];
  m.cells.resize(2 * static_cast<std::size_t>(p_.elements));
  std::vector<double> stress(static_cast<std::size_t>(p_.elements));
  for (long e = 0; e < p_.elements; ++e) {
    m.cells[2 * e] = e;
    m.cells[2 * e + 1] = e + 1;
    stress[e] = p_.youngs_modulus * (u[e + 1] - u[e]) / le;
  }
  m.node_fields.push_back({"displacement", std::vector<double>(u.begin(), u.end())});
  m.node_fields.push_back({"velocity", std::vector<double>(v.begin(), v.end())});
  m.element_fields.push_back({"axial_stress", std::move(stress)});
  return m;
}

}  // namespace sphfdem
