#include "model/coupled_stepper.hpp"

#include <algorithm>
#include <cmath>

#include "core/fixed_order_sum.hpp"
#include "model/model.hpp"
#include "time/central_difference.hpp"

namespace sphfdem {

CoupledStepper::CoupledStepper(SphSystem& sph, const Scene& scene) : sph_(sph), scene_(scene) {
  if (!scene.structure) return;
  structure_ = build_structure(scene);
  const StructureParams& st = *scene.structure;
  const std::size_t dofs = structure_->dof_count(), nodes = dofs / 3;
  // With boundary particles the contact is a guard against penetration, not what carries the
  // pressure: its default stiffness is a tenth of the contact-alone rule (measured on
  // hydrostatic_wall at dp = 0.02 m: the same force history with k_p = 1 N/m as with the full
  // rule, whose spring step halved the time step).
  const double guard = st.fluid_boundary == FluidBoundary::particles ? 0.1 : 1.0;
  const double k_p =
      st.fluid_contact_stiffness > 0.0 ? st.fluid_contact_stiffness : guard * sph.default_contact_stiffness();
  sph.attach_structure("structure", structure_->free_faces(), nodes, st.fluid_friction, k_p, st.fluid_contact_damping);
  su_.assign(dofs, 0.0), sv_.assign(dofs, 0.0), sv_end_.assign(dofs, 0.0), sa_.assign(dofs, 0.0), sf_.assign(dofs, 0.0),
      ext_.assign(dofs, 0.0);
  sx_.resize(dofs);
  for (std::size_t i = 0; i < nodes; ++i)
    for (int d = 0; d < 3; ++d) sx_[3 * i + d] = structure_->mesh().nodes[i][d];
  sph.surface_contact()->update_deformable(sx_.data(), sv_.data());
  if (st.fluid_boundary == FluidBoundary::particles) {
    // Boundary particles on the fluid's lattice (its first box), within a kernel support of
    // the faces, so that they continue the fluid's spacing across a face that lies on it.
    const Real3& o = scene.fluid_boxes.empty() ? st.min : scene.fluid_boxes.front().min;
    carried_ = carried_boundary_points(structure_->mesh(), scene.sph->dp, Vec3(o[0], o[1], o[2]),
                                       2.0 * sph.smoothing_length());
    sph.add_carried_walls("structure", carried_positions(structure_->mesh(), carried_, sx_.data()));
    carried_states(structure_->mesh(), carried_, sx_.data(), sv_.data(), carried_state_);
    sph.move_carried_walls(carried_state_);
  }
  structure_step_ = structure_->stable_step();
}

void CoupledStepper::structure_accelerations() {
  structure_->forces(su_, sf_);
  structure_->commit_history();
  const auto im = structure_->inverse_mass();
  for (std::size_t q = 0; q < sf_.size(); ++q) sa_[q] = im[q] * sf_[q];
}

void CoupledStepper::contact_kick(double tau) {
  std::fill(ext_.begin(), ext_.end(), 0.0);
  const auto im = structure_->inverse_mass();
  const double k_over_m = sph_.surface_contact()->add_node_reactions(ext_.data(), im.data());
  if (!carried_.empty()) {
    sph_.carried_wall_reactions(carried_force_);
    add_carried_forces(structure_->mesh(), carried_, carried_force_, ext_.data());
  }
  node_contact_step_ = k_over_m > 0.0 ? 1.0 / std::sqrt(k_over_m) : INFINITY;  // half of 2 / omega
  for (std::size_t q = 0; q < sv_.size(); ++q) sv_[q] += tau * im[q] * ext_[q];
}

void CoupledStepper::initial_rates() {
  sph_.compute_rates();
  if (structure_) structure_accelerations();
}

double CoupledStepper::first_step() const {
  double dt = std::min(sph_.stable_step(), scene_.run.end_time);
  if (structure_ && !scene_.structure->fluid_subcycling) dt = std::min(dt, scene_.run.dt_safety * structure_step_);
  return dt;
}

double CoupledStepper::next_step() const {
  double dt = sph_.stable_step();
  if (structure_) {
    dt = std::min(dt, node_contact_step_);  // the nodes on the contact springs
    if (!scene_.structure->fluid_subcycling) dt = std::min(dt, scene_.run.dt_safety * structure_step_);
  }
  return dt;
}

std::string CoupledStepper::step(double t, double dt, double t_next) {
  SphSystem& sph = sph_;
  sph.start_walls(t);
  sph.mark_step_start();
  sph.kick(0.5 * dt, t + 0.5 * dt);
  if (structure_) contact_kick(0.5 * dt);
  sph.drift(dt);
  if (structure_) {
    // The blocks' own forces over the same dt in whole substeps; then the faces follow.
    const double bound = scene_.run.dt_safety * structure_step_;
    substeps_ = static_cast<int>(std::ceil(dt / bound * (1.0 - 1e-12)));
    substeps_ = std::max(substeps_, 1);
    const double hs = dt / substeps_;
    const long removed_before = structure_->removed_interfaces();
    for (int k = 0; k < substeps_; ++k) velocity_verlet_step(*structure_, hs, su_, sv_, sa_, sf_);
    if (structure_->removed_interfaces() != removed_before)
      sph.surface_contact()->set_deformable_faces(structure_->free_faces());
    for (std::size_t i = 0; i < su_.size() / 3; ++i)
      for (int d = 0; d < 3; ++d) sx_[3 * i + d] = structure_->mesh().nodes[i][d] + su_[3 * i + d];
    // The faces' velocity at the step's end as predicted from the flow's last reactions (the
    // second half-kick is still to come), as the particles' below.
    const auto im = structure_->inverse_mass();
    for (std::size_t q = 0; q < sv_.size(); ++q) sv_end_[q] = sv_[q] + 0.5 * dt * im[q] * ext_[q];
    sph.surface_contact()->update_deformable(sx_.data(), sv_end_.data());
    if (!carried_.empty()) {
      carried_states(structure_->mesh(), carried_, sx_.data(), sv_end_.data(), carried_state_);
      sph.move_carried_walls(carried_state_);
    }
  }
  // Inflow particles due by the end of the step join before the rates, so they carry rates.
  sph.predict(0.5 * dt, t_next);
  sph.emit(t_next);
  sph.compute_rates();
  sph.unpredict();
  sph.kick(0.5 * dt, t_next);
  if (structure_) contact_kick(0.5 * dt);
  return sph.implicit_viscosity() ? sph.implicit_viscous_step(dt, t_next) : "";
}

void CoupledStepper::save_state(StateArchive& a) const {
  sph_.save_state(a, "sph.");
  if (!structure_) return;
  for (const auto& [name, v] : {std::pair<const char*, const std::vector<double>*>{"u", &su_}, {"v", &sv_}, {"a", &sa_},
                                {"f", &sf_}, {"x", &sx_}, {"ext", &ext_}, {"v_end", &sv_end_},
                                {"carried_state", &carried_state_}, {"carried_force", &carried_force_}})
    a.put(std::string("coupled.") + name, std::span<const double>(*v));
  a.put_real("coupled.structure_step", structure_step_);
  a.put_real("coupled.node_contact_step", node_contact_step_);
  a.put_integer("coupled.substeps", substeps_);
  structure_->save_state(a, "structure.");
}

void CoupledStepper::restore_state(const StateArchive& a) {
  sph_.restore_state(a, "sph.");
  SPHFDEM_REQUIRE(input, (structure_ != nullptr) == a.has("coupled.u"),
                  a.source << ": the checkpoint " << (structure_ ? "has no" : "has a") << " structure; this scene "
                           << (structure_ ? "has one" : "has none"));
  if (!structure_) return;
  for (const auto& [name, v] : {std::pair<const char*, std::vector<double>*>{"u", &su_}, {"v", &sv_}, {"a", &sa_},
                                {"f", &sf_}, {"x", &sx_}, {"ext", &ext_}, {"v_end", &sv_end_}})
    a.doubles_into(std::string("coupled.") + name, *v);
  a.doubles_into("coupled.carried_state", carried_state_, true);
  a.doubles_into("coupled.carried_force", carried_force_, true);
  structure_step_ = a.real("coupled.structure_step");
  node_contact_step_ = a.real("coupled.node_contact_step");
  substeps_ = static_cast<int>(a.integer("coupled.substeps"));
  structure_->restore_state(a, "structure.");
  // The faces where the step left them: its update_deformable ran with the positions and the
  // predicted velocities restored above, on the free faces the contact restored. The carried
  // walls' positions are in the particles already.
  sph_.surface_contact()->update_deformable(sx_.data(), sv_end_.data());
}

std::string CoupledStepper::structure_health() const {
  if (!structure_) return {};
  std::string what = structure_->health();
  for (std::size_t q = 0; q < su_.size() && what.empty(); ++q)
    if (!std::isfinite(su_[q]) || !std::isfinite(sv_[q]) || std::fabs(su_[q]) > scene_.run.displacement_limit)
      what = structure_->dof_name(q) + " has displacement " + std::to_string(su_[q]) + " m (limit " +
             std::to_string(scene_.run.displacement_limit) + " m, [run] displacement_limit)";
  return what.empty() ? what : "structure: " + what;
}

std::array<double, 4> CoupledStepper::structure_energies() const {
  if (!structure_) return {0, 0, 0, 0};
  const auto im = structure_->inverse_mass();
  std::vector<double> ke(sv_.size(), 0.0);
  for (std::size_t q = 0; q < sv_.size(); ++q) ke[q] = im[q] > 0.0 ? 0.5 * sv_[q] * sv_[q] / im[q] : 0.0;
  return {pairwise_sum(ke), structure_->strain_energy(su_), structure_->gravity_energy(su_),
          structure_->damage_statistics().fracture_energy};
}

}  // namespace sphfdem
