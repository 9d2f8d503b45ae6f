#pragma once
// An FDEM structure (Bao et al. 2023, Section 3.2): elastic blocks of corotational tetrahedra
// bonded by zero-thickness cohesive interface elements that share their nodes (Fig. 6), under
// gravity, with nodes fixed to the ground. A cohesive element whose three integration points
// have all reached D = 1 is removed (its faces are then free: block contact takes over, so no
// mass is lost). Forces are computed per element and gathered per node in a fixed order
// (DESIGN.md §4), so the result does not depend on the thread count.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <memory>

#include "contact/block_contact.hpp"
#include "geometry/block_mesh.hpp"
#include "fdem/cohesive_law.hpp"
#include "fdem/corotational_tetrahedron.hpp"
#include "time/mechanical_system.hpp"

namespace sphfdem {

struct FdemParams {
  ElasticMaterial rock;
  CohesiveProperties cohesive;
  Vec3 gravity = Vec3::Zero();            // [m/s^2]
  std::vector<char> fixed_nodes;          // 1: node fixed (size = nodes, or empty for none)
  bool contact = true;                    // block contact once faces are free
  double contact_stiffness = 0.0;         // k_n per unit area [Pa/m]; 0: E over the mean smallest altitude
  double friction = 0.6;                  // Coulomb coefficient between blocks [1]
  double restitution = 0.5;               // normal coefficient of restitution of block impacts [1]
};

// Totals over the interface elements (the paper's Fig. 17 a-d).
struct DamageStatistics {
  long elements = 0;            // cohesive elements
  long damaged = 0;             // with any damage (element SDEG > 0)
  long failed = 0;              // fully damaged, removed
  double failed_area = 0.0;     // [m^2]
  double fracture_energy = 0.0; // dissipated in all elements [J]
  double opening_energy = 0.0;  // share of it in opening [J]
  double failed_opening_share = 0.0;  // of the failed elements, the share with MMIXDME < 0.5 [1]
  double max_damage = 0.0;
};

class FdemSystem final : public MechanicalSystem {
 public:
  FdemSystem(BlockMesh mesh, FdemParams params);
  // The contact holds a reference to mesh_: no copies, no moves.
  FdemSystem(const FdemSystem&) = delete;
  FdemSystem& operator=(const FdemSystem&) = delete;

  std::size_t dof_count() const override { return inverse_mass_.size(); }
  std::span<const double> inverse_mass() const override { return inverse_mass_; }
  // Forces from the committed cohesive and contact history; the history they imply at u is
  // kept as a trial until commit_history().
  void forces(std::span<const double> u, std::span<double> f) override;
  // The trial becomes the history: the points' damage and their last separations, the contact's
  // friction springs; interface elements whose three points reached D = 1 are removed and their
  // faces join the block contact from the next evaluation on.
  void commit_history() override;
  // 1 / sqrt(1/tetrahedra_step^2 + 1/cohesive_step^2), see fdem_system.cpp.
  double stable_step() const override;
  double strain_energy(std::span<const double> u) const override;
  std::string dof_name(std::size_t dof) const override;
  MeshFields mesh_fields(std::span<const double> u, std::span<const double> v) const override;
  std::vector<std::pair<std::string, MeshFields>> extra_meshes(std::span<const double> u,
                                                              std::span<const double> v) const override;
  std::size_t probe_dof() const override { return probe_dof_; }
  std::string health() const override { return health_; }
  std::vector<std::string> extra_series_columns() const override;
  std::vector<double> extra_series_values(std::span<const double> u) const override;

  const BlockMesh& mesh() const { return mesh_; }
  const FdemParams& params() const { return p_; }
  // min over tetrahedra of the element bound 2/omega_e (see tet_critical_step) [s]
  double tetrahedra_step() const { return tet_step_; }
  // Eq. 32 with L_e the smallest altitude: min L_e sqrt(rho / (lambda + 2 mu)) [s], reported
  double eq32_step() const;
  double cohesive_step() const;    // 2 / sqrt(Gershgorin bound of the node-pair springs) [s]
  double contact_step() const;     // 2 / sqrt(max 4 k_n A / m), infinite without contact [s]
  const BlockContact* contact() const { return contact_.get(); }
  double gravity_energy(std::span<const double> u) const;  // -sum m g.u [J]
  DamageStatistics damage_statistics() const;
  // Forgets all cohesive history (for checks that restart a run on the same system).
  void reset_history() override;
  // The committed and trial cohesive histories of every integration point, the removed
  // interfaces, the node positions of the last commit (the contact's slip increments), the
  // block contact's history and the health message.
  void save_state(StateArchive& archive, const std::string& prefix) const override;
  void restore_state(const StateArchive& archive, const std::string& prefix) override;
  // Element SDEG (mean over its points) and MMIXDME (Eq. 33 over its points' energies).
  double element_damage(std::size_t e) const;
  double element_mode_mix(std::size_t e) const;
  bool element_removed(std::size_t e) const { return removed_[e] != 0; }
  double interface_area(std::size_t e) const { return area_[e]; }
  double node_mass(std::size_t node) const { return mass_[node]; }
  // The faces a fluid can touch, outward normals: the outer faces and both faces of every
  // removed interface element.
  std::vector<std::array<int, 3>> free_faces() const;
  long removed_interfaces() const;
  void set_probe_node(std::size_t node, int axis) { probe_dof_ = 3 * node + static_cast<std::size_t>(axis); }

 private:
  BlockMesh mesh_;
  FdemParams p_;
  std::vector<TetReference> ref_;
  std::vector<double> mass_, inverse_mass_, area_;
  // node -> (element, local index) incidence, in ascending element order
  std::vector<int> tet_offset_, tet_entry_, coh_offset_, coh_entry_;
  std::size_t probe_dof_ = 0;
  double tet_step_ = INFINITY;
  std::unique_ptr<BlockContact> contact_;
  // The evaluation's work arrays (forces() fills them; nothing outlives the step in them).
  std::vector<double> tet_force_, coh_force_;
  std::vector<char> tet_inverted_;
  std::string health_;  // the first inverted element, once found
  // Committed history, changed by commit_history() alone, and forces()' trial of it.
  std::vector<CohesiveState> state_, state_trial_;                     // 3 per element
  std::vector<double> prev_normal_, prev_shear_sq_;                    // 3 per element
  std::vector<double> normal_trial_, shear_sq_trial_;
  std::vector<char> removed_, failed_trial_;  // per element: removed; all three points at D = 1
  std::vector<double> x_, x_prev_;  // node positions at the evaluation and at the last commit, for contact
  bool trial_ = false;              // forces() ran since the last commit
};

}  // namespace sphfdem
