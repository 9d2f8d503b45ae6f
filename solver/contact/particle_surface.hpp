#pragma once
// Contact of SPH particles with rigid surfaces, as the paper couples its debris flow to terrain
// and structures (Bao et al. 2023, Section 3.1, Eq. 8-9; Abaqus' node-to-surface penalty):
// particles are slaves, triangles masters, the contact thickness is tied to the particle's
// characteristic length (its spacing dp; [sph] contact_thickness_ratio, default 0.5: a box of
// particles filled up to a surface then starts untouched; the issue's "equal to the
// characteristic length" is ratio 1). A particle closer to a surface than the thickness
// (or behind it) feels F_n = k_p d_p along the surface normal (Eq. 8), d_p the penetration into
// the thickness; an optional dashpot (not in the paper) damps the particles' bounce on the
// penalty springs. Friction is Coulomb with the static limit equal to the dynamic one (Eq. 9),
// applied at each kick: the tangential velocity is stopped if mu |F_n| dt can stop it (stick),
// otherwise reduced by mu |F_n| dt / m (slip). The kinetic energy friction removes is the
// frictional work E_f (the paper's Fig. 12b). Every particle computes its own contact with its
// nearest surface point (gather form), and per-surface totals are fixed-order sums, so the
// results do not depend on the thread count (DESIGN.md §4).
//
// One surface may be deformable: the free faces of an FDEM structure (Eq. 8-9 with the dam's
// faces as masters). Its triangles follow the structure's nodes (update_deformable, once per
// step), the dashpot and friction act on the velocity relative to the face (interpolated from
// its nodes), and the reaction on the face goes to its three nodes by the barycentric weights
// of the contact point, gathered serially in particle order (a fixed order: DESIGN.md §4).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/state_archive.hpp"
#include "core/types.hpp"
#include "geometry/box_bins.hpp"
#include "geometry/height_field.hpp"
#include "geometry/triangle_mesh.hpp"

namespace sphfdem {

struct ContactSurface {
  std::string name;
  TriangleMesh mesh;
  HeightField height;      // a terrain (nx > 0): searched in O(1) below the particle instead of the mesh
  double friction = 0.0;   // mu [1]
  double stiffness = 0.0;  // k_p [N/m]
  double damping = 0.0;    // zeta: normal dashpot 2 zeta sqrt(k_p m) against the approach speed [1]
  // A thin plate: a particle behind it is pushed away from it, as one in front. A one-sided
  // surface takes a particle behind it for one that came through within a step and pushes it back
  // out, which throws a particle that went over a plate's top edge back through it.
  bool two_sided = false;
};

class ParticleSurfaceContact {
 public:
  // Rigid surfaces (possibly none, when a deformable one follows).
  ParticleSurfaceContact(std::vector<ContactSurface> surfaces, double thickness);

  // Adds the deformable surface (its mesh is ignored: the faces are node triplets of a
  // structure with `nodes` nodes, outward normal by the right-hand rule). Its index is
  // surfaces() - 1 afterwards. Call update_deformable before the next normal_forces.
  void add_deformable(ContactSurface surface, std::vector<std::array<int, 3>> faces, std::size_t nodes);
  // Replaces the deformable surface's faces (when failed interfaces expose new ones).
  void set_deformable_faces(std::vector<std::array<int, 3>> faces);
  // Moves the deformable surface to node positions x and velocities v (3 per node).
  void update_deformable(const double* x, const double* v);
  bool has_deformable() const { return deformable_ >= 0; }
  int deformable_surface() const { return deformable_; }
  std::size_t deformable_faces() const { return faces_.size(); }
  // Adds to f (3 per node) the forces the particles exert on the deformable surface's nodes, at
  // the last rates and kick; returns max over loaded nodes of (sum of w k_p) * inverse_mass, the
  // contact's share of the structure's stable step [1/s^2].
  double add_node_reactions(double* f, const double* inverse_mass);

  // Penalty forces at the particles' positions: a += F/m for particles [0, n). Remembers each
  // particle's contact for the friction of the next kicks and for the surface totals. The
  // velocities feed the optional normal dashpot; the total normal force never pulls.
  void normal_forces(std::size_t n, const double* x, const double* y, const double* z, const double* vx,
                     const double* vy, const double* vz, const double* mass, double* ax, double* ay, double* az);
  // Coulomb friction over a kick of length dt on velocities of particles [0, n). Particles with
  // guided_until[i] > t (inflow particles still moving at their release velocity) are skipped;
  // guided_until may be null.
  void friction(std::size_t n, double dt, const double* mass, double* vx, double* vy, double* vz,
                const double* guided_until = nullptr, double t = 0.0);
  // The same stick/slip on velocities alone, for SphSystem::predict (the kick it stands in for
  // has friction; a particle the friction holds would otherwise be predicted to move at dt a).
  // Books nothing: no work, no impulse, no record changes.
  void predict_friction(std::size_t n, double dt, const double* mass, double* vx, double* vy, double* vz,
                        const double* guided_until = nullptr, double t = 0.0) const;
  // Starts a step: the friction impulse of the kicks from here on is what surface_force
  // reports (see there). Changes no particle.
  void begin_step();

  // Follows the fluid particles' reordering (order[i] is the old index of new particle i).
  void permute(const std::vector<std::uint32_t>& order, std::size_t fluid);
  // Follows the removal of the fluid particles i with gone[i] != 0 (one flag per fluid particle).
  void remove_particles(const std::vector<char>& gone);

  // Checkpoints: the particles' contact records (the next kick's friction and the structure's
  // reactions read them), the friction tallies, the deformable surface's faces and node
  // velocities. The deformable triangles themselves are rebuilt by the owner's
  // update_deformable after restore_state, from the node positions it restores.
  void save_state(StateArchive& archive, const std::string& prefix) const;
  void restore_state(const StateArchive& archive, const std::string& prefix);

  std::size_t surfaces() const { return surfaces_.size(); }
  const ContactSurface& surface(std::size_t s) const { return surfaces_[s]; }
  // Force the particles exert on surface s [N]: the normal force at the last rates, and the
  // friction impulse of the kicks since begin_step over their total length. A step kicks twice
  // with friction, before and after the rates that rebuild the contacts, and the last kick
  // alone is not the friction that acted: where the implicit viscous solve hands stuck
  // particles their neighbours' velocity, the first kick takes most of it (a block held on a
  // 10-degree slope reported 0.35 of its weight's tangential component).
  Vec3 surface_force(std::size_t s) const;
  // The penalty (normal) part of it at the last rates [N], and the friction impulse of the
  // kicks since begin_step on the surface [N s]: with them an observer sums the contact's
  // exact impulse over the steps (the kicks apply F(t) dt/2 and F(t + dt) dt/2).
  Vec3 surface_normal_force(std::size_t s) const;
  Vec3 surface_friction_impulse(std::size_t s) const;
  double frictional_work() const { return frictional_work_; }  // E_f [J]
  long contacts() const;  // particles in contact at the last rates
  // Largest k_p / m over the particles of mass m: the contact's share of the stable step.
  double max_stiffness_over(double mass) const;
  double thickness() const { return thickness_; }
  // Energy in the penalty springs at the last rates, sum of k_p d^2 / 2 [J].
  double spring_energy() const;
  // Power the normal dashpots took at the last rates [W] (>= 0).
  double dashpot_power() const;

 private:
  struct Triangle {
    Vec3 a, b, c, n;
    int surface;
  };

  // A particle's contacts this step, one per surface it touches (the nearest point of each
  // surface), so that in a corner the floor and the wall both push: taking only the nearer
  // one would switch the force's direction as the particle moves and feed energy in.
  static constexpr int max_contacts = 4;
  struct Record {
    int count = 0;
    int surface[max_contacts] = {-1, -1, -1, -1};
    Vec3 normal[max_contacts];
    double fn[max_contacts] = {0, 0, 0, 0};
    Vec3 friction_force[max_contacts];  // on the particle, from the last kick [N]
    double depth[max_contacts] = {0, 0, 0, 0};  // penetration into the thickness [m]
    double dashpot_power = 0.0;                 // [W]
    int face[max_contacts] = {-1, -1, -1, -1};  // deformable face, or -1
    double weight[max_contacts][3];             // barycentric weights on that face
    Vec3 face_velocity[max_contacts];           // [m/s], zero on rigid surfaces
  };
  std::vector<ContactSurface> surfaces_;
  std::vector<int> height_surfaces_;  // the surfaces that are height fields
  std::vector<double> penalty_factor_;  // per surface: its stiffest normal penalty over k_p (1 but for height fields)
  double active_penalty_factor_ = 1.0;  // the same under the particles near a height field, at the last rates
  std::vector<Triangle> triangles_;
  double thickness_;
  BoxBins bins_;  // static grid of the triangles
  std::vector<Record> records_;
  std::vector<double> work_;  // per particle, this kick
  double frictional_work_ = 0.0;
  std::vector<Vec3> friction_impulse_;  // per surface, on the particles, over the kicks since begin_step [N s]
  double friction_time_ = 0.0;          // length of those kicks [s]
  std::vector<double> impulse_terms_[3];  // per particle, for the fixed-order sums of the impulse
  // The deformable surface: faces as node triplets, their current triangles and grid.
  int deformable_ = -1;
  std::vector<std::array<int, 3>> faces_;
  std::vector<Triangle> moving_;
  BoxBins moving_bins_;
  std::vector<double> node_velocity_, node_stiffness_;
  mutable std::vector<double> scratch_;  // per-particle terms of the energy sums
  mutable std::vector<double> force_terms_[3];  // per-particle terms of surface_normal_force
};

}  // namespace sphfdem
