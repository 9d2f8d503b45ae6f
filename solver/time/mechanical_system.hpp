#pragma once
// What the central-difference integrator needs of a structure: lumped masses, forces at a
// displacement, and a stable-step estimate. Structures (springs, bars, tetrahedral blocks)
// implement it; the integrator knows nothing else about them.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/state_archive.hpp"

namespace sphfdem {

// A mesh view for snapshots: node coordinates (3 per node), cells of one XDMF topology type
// (Polyline for bars and springs, Tetrahedron for blocks, Polyvertex for particles), fields.
struct MeshFields {
  std::vector<double> positions;          // x, y, z per node [m]
  std::string topology = "Polyline";      // XDMF TopologyType
  int nodes_per_cell = 2;
  std::vector<long> cells;                // nodes_per_cell node indices per cell
  std::vector<std::pair<std::string, std::vector<double>>> node_fields;
  std::vector<std::pair<std::string, std::vector<double>>> node_vectors;  // 3 values per node
  std::vector<std::pair<std::string, std::vector<double>>> element_fields;
};

class MechanicalSystem {
 public:
  virtual ~MechanicalSystem() = default;
  virtual std::size_t dof_count() const = 0;
  // Inverse lumped mass per degree of freedom [1/kg]; 0 marks a fixed degree of freedom.
  virtual std::span<const double> inverse_mass() const = 0;
  // Net force per degree of freedom [N] at displacement u (gather form: each entry written by
  // one thread in a fixed order, so the result is independent of the thread count). Evaluated
  // from the committed history (damage, contact friction): calling it twice at the same u gives
  // the same forces. Not const: it fills the evaluation's work arrays and its trial history.
  virtual void forces(std::span<const double> u, std::span<double> f) = 0;
  // Accepts the last forces() evaluation as the step's: its trial history (damage, which never
  // heals; friction springs; faces freed by failed interfaces) becomes the committed one. The
  // integrators call it once per step, right after the step's force evaluation; a driver that
  // calls forces() along a path must do the same.
  virtual void commit_history() {}
  // Stable-step estimate [s] before any safety factor (Eq. 32 and its spring analogue).
  virtual double stable_step() const = 0;
  // Elastic energy stored at displacement u [J].
  virtual double strain_energy(std::span<const double> u) const = 0;
  // Human-readable name of a degree of freedom, for error messages ("node 12").
  virtual std::string dof_name(std::size_t dof) const = 0;
  // Nodes, elements and fields at state (u, v), for snapshots.
  virtual MeshFields mesh_fields(std::span<const double> u, std::span<const double> v) const = 0;
  // The degree of freedom whose displacement the time series follows (e.g. a bar's free tip).
  virtual std::size_t probe_dof() const = 0;
  // Further meshes written beside the main one (e.g. the cohesive interfaces), by name.
  virtual std::vector<std::pair<std::string, MeshFields>> extra_meshes(std::span<const double>,
                                                                      std::span<const double>) const {
    return {};
  }
  // Empty while the state is sound; otherwise what went wrong (e.g. an inverted element),
  // checked by the run loop after every step.
  virtual std::string health() const { return {}; }
  // Forgets any history the forces carry (damage, dissipated energy), so a check can run the
  // same system again from its initial state.
  virtual void reset_history() {}
  // Checkpoints: the history the forces carry between steps (damage, removed interfaces,
  // contact friction), under prefix; the integrator keeps the displacements and velocities.
  // A system without history saves nothing.
  virtual void save_state(StateArchive& /*archive*/, const std::string& /*prefix*/) const {}
  virtual void restore_state(const StateArchive& /*archive*/, const std::string& /*prefix*/) {}
  // Further columns of the time series (name with unit) and their values at displacement u.
  virtual std::vector<std::string> extra_series_columns() const { return {}; }
  virtual std::vector<double> extra_series_values(std::span<const double>) const { return {}; }
};

}  // namespace sphfdem
