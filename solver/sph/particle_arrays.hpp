#pragma once
// The SPH particles as a structure of arrays: fluid first (indices 0..fluid-1), walls after.
// Walls carry a prescribed velocity (w) and, after the rates, the no-slip velocity mirrored
// from the fluid (v); see sph/wall_extrapolation.hpp.
//
// Every per-particle array is listed once, in particle_fields(), with its unit and where it
// goes (snapshots, checkpoints, the state hash). Storage, reordering, removal, snapshots and the
// hash all walk that list, so a field is added in one place.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/state_archive.hpp"
#include "core/types.hpp"

namespace sphfdem {

// A per-particle field a flow material owns (sph/flow_material.hpp): declared at set-up, then
// carried with every common field.
struct MaterialFieldSpec {
  std::string name;  // in snapshots, e.g. "stress_xx"
  std::string unit;
  unsigned use = 0;  // ParticleFieldUse flags
  double initial = 0.0;  // the value of a particle added later (fluid or wall)
};

struct MaterialField {
  MaterialFieldSpec spec;
  std::vector<double> values;
};

struct ParticleArrays {
  std::size_t fluid = 0, wall = 0;
  std::vector<double> x, y, z;          // position [m]
  std::vector<double> vx, vy, vz;       // velocity [m/s]; walls: the extrapolated no-slip velocity
  std::vector<double> wx, wy, wz;       // walls: prescribed wall velocity [m/s]
  std::vector<double> ax, ay, az;       // acceleration [m/s^2]
  std::vector<double> rho, drho;        // density [kg/m^3] and its rate
  std::vector<double> e, de;            // specific internal energy [J/kg] and rate (energy EOS only)
  std::vector<double> p;                // pressure [Pa]
  std::vector<double> mass;             // [kg]
  std::vector<double> mu;               // viscosity [Pa s]
  std::vector<double> shear_rate;       // sqrt(2 D:D) [1/s]
  std::vector<double> laplacian_scale;  // renormalisation of the viscous term [1]
  std::vector<double> gradient_scale;   // renormalisation of pressure gradient and divergence [1]
  std::vector<std::int64_t> id;         // stable identity, kept through reordering
  std::vector<double> guided_until;     // fluid released by an inflow: kinematic until then [s]
  std::vector<MaterialField> material;  // the flow material's own fields, in declaration order
  std::size_t size() const { return fluid + wall; }
  void resize(std::size_t n);
  // Applies a permutation within the fluid block and within the wall block.
  void permute(const std::vector<std::uint32_t>& order, std::vector<double>& scratch,
               std::vector<std::int64_t>& scratch_id);
  void reserve(std::size_t n);
  // Adds a wall particle at the end of the wall block, at rest.
  void add_wall(const Vec3& position, double rho, double mass, std::int64_t id);
  // Adds a fluid particle at the end of the fluid block (the first wall moves to the end).
  void add_fluid(const std::array<double, 6>& state, double rho, double mass, std::int64_t id,
                 double guided_until = 0.0);
  // Removes the fluid particles i with gone[i] != 0 (gone has one entry per fluid particle);
  // the others keep their order, and the walls follow them. Returns how many were removed.
  std::size_t remove_fluid(const std::vector<char>& gone);
  // Adds a material field, sized like the others and filled with spec.initial; returns its index.
  std::size_t add_material_field(const MaterialFieldSpec& spec);
  // Checkpoints (core/state_archive.hpp): the counts, the ids and every field marked
  // field_checkpoint, under prefix. restore_state takes the particle counts from the archive
  // (inflows add particles, outflow removes them) and refuses a material of other fields; a
  // field not marked keeps its size and is filled with its value for a new particle.
  void save_state(StateArchive& archive, const std::string& prefix) const;
  void restore_state(const StateArchive& archive, const std::string& prefix);
  // Calls f(values, value for a new particle) for every per-particle array but id: the common
  // fields of particle_fields(), then the material's.
  template <class F> void for_each_array(F&& f);
};

// Where a field goes.
enum ParticleFieldUse : unsigned {
  field_snapshot = 1u,    // written to the HDF5 snapshots
  field_checkpoint = 2u,  // needed to continue a run exactly
  field_hash = 4u,        // part of the state hash
};

struct ParticleField {
  const char* name;  // in snapshots ("velocity" for the components of a vector: see component)
  const char* unit;
  std::vector<double> ParticleArrays::*member;
  unsigned use;
  int component;         // -1: a scalar; 0, 1, 2: a component of the vector `name`
  double added_wall;     // the value of a wall particle that add_wall adds
  bool energy_eos_only;  // in snapshots only when the EOS depends on the internal energy
};

// Every per-particle array of ParticleArrays but id (an integer). The hash's fields are x, y,
// z, vx, vy, vz, rho, in this order.
const std::vector<ParticleField>& particle_fields();

template <class F> void ParticleArrays::for_each_array(F&& f) {
  for (const auto& field : particle_fields()) f(this->*field.member, field.added_wall);
  for (auto& m : material) f(m.values, m.spec.initial);
}

}  // namespace sphfdem
