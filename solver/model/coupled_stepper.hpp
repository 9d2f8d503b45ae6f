#pragma once
// One step of an SPH scene, with the structure when it has one (Bao et al. 2023, Section 3):
// the central-difference scheme of Eq. 30-31 in kick-drift-kick form,
//   v_{n+1/2} = v_n + dt/2 a_n,  x_{n+1} = x_n + dt v_{n+1/2},  rates at n+1,
//   v_{n+1} = v_{n+1/2} + dt/2 a_{n+1}   (density and energy likewise),
// the rates at n+1 taken at the velocity and density predicted for the step's end,
// v_{n+1/2} + dt/2 a_n, not at mid-step (SphSystem::predict).
//
// With a [structure] the flow strikes FDEM blocks: the blocks' free faces are a deformable
// contact surface of the particles (Eq. 8-9), and with fluid_boundary = "particles" the blocks
// also carry wall particles. The contact reactions reach the nodes as half-step kicks with the
// particles' kicks, so both sides receive the same impulse (momentum is exchanged exactly), and
// the blocks' own forces are integrated in between, in velocity-Verlet substeps of the central
// difference (time/central_difference.hpp). By default both take one step, the smaller of the
// two stable steps: the combined scheme is then plain velocity Verlet. [structure]
// fluid_subcycling = true takes whole substeps of the blocks inside the flow's step instead:
// the impulse multiple-time-step scheme (r-RESPA: Tuckerman, Berne & Martyna, J. Chem. Phys.
// 97 (1992) 1990), faster, but it resonates when the flow's step nears a period of the blocks'
// fastest modes. Measured on the hydrostatic_wall scene with a 1 GPa wall and 11 substeps: the
// wall gained about 0.6 J of kinetic, strain and fracture energy in 1 s (a first version that
// held the reactions of the step's start over the substeps gained 2.2 J).
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "fdem/fdem_system.hpp"
#include "model/structure_boundary.hpp"
#include "scene/scene.hpp"
#include "sph/sph_system.hpp"

namespace sphfdem {

class CoupledStepper {
 public:
  // Attaches the scene's structure, if any, to the flow: its faces as a contact surface, and
  // the boundary particles its tetrahedra carry.
  CoupledStepper(SphSystem& sph, const Scene& scene);

  // The rates at the initial state, and the blocks' own accelerations.
  void initial_rates();
  // The first step: the flow's, and the structure's bound unless it subcycles.
  double first_step() const;
  // The next step after a step: the same, and the nodes on the contact springs.
  double next_step() const;
  // One step of dt from time t, ending at t_next (an event time, or t + dt). Returns empty, or
  // what went wrong in the implicit viscous solve.
  std::string step(double t, double dt, double t_next);
  // The structure's problem after a step (non-finite or runaway displacement), or empty.
  std::string structure_health() const;

  const FdemSystem* structure() const { return structure_.get(); }
  std::size_t carried_particles() const { return carried_.size(); }
  double structure_step() const { return structure_step_; }
  int substeps() const { return substeps_; }
  const std::vector<double>& structure_displacement() const { return su_; }
  const std::vector<double>& structure_velocity() const { return sv_; }
  // Checkpoints, between steps: the flow's state (SphSystem::save_state) and the blocks' nodes
  // (displacement, velocity, acceleration, force, the last reactions and the predicted face
  // velocity), the contact's share of the step and the last substep count, and the structure's
  // history. restore_state then moves the faces and the carried walls to the nodes, as the
  // step that was checkpointed left them.
  void save_state(StateArchive& archive) const;
  void restore_state(const StateArchive& archive);
  // Kinetic, strain and gravity energy of the blocks, and their fracture energy [J].
  std::array<double, 4> structure_energies() const;

 private:
  void structure_accelerations();  // the blocks' own forces only
  // The slow kick: the nodes take the flow's reactions (normal at the last rates, friction of
  // the particles' last kick) for a time tau. Remembers the contact's share of the stable step.
  void contact_kick(double tau);

  SphSystem& sph_;
  const Scene& scene_;
  std::unique_ptr<FdemSystem> structure_;
  std::vector<CarriedPoint> carried_;  // boundary particles carried by the blocks
  std::vector<double> carried_state_, carried_force_;
  std::vector<double> sv_end_;  // the nodes' velocity predicted at the step's end
  std::vector<double> su_, sv_, sa_, sf_, sx_, ext_;  // displacement, velocity, acceleration, force, position, load
  double structure_step_ = 0.0;
  double node_contact_step_ = INFINITY;
  int substeps_ = 0;
};

}  // namespace sphfdem
