#pragma once
// What an SPH scene's series.csv records, as observers that each own their columns and their
// values, so that a column and its value are written in one place. The run loop asks each for
// its columns once, its values at every row, and lets it integrate after every step.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "model/coupled_stepper.hpp"
#include "sph/sph_system.hpp"

namespace sphfdem {

// What every observer of a row sees: the row's time, the step that ended there, the flow's
// diagnostics and the structure's energies (computed once per row: they loop over every element).
struct SeriesRow {
  double t = 0.0, dt = 0.0;
  SphDiagnostics flow;
  std::array<double, 4> structure{0, 0, 0, 0};  // kinetic, strain, gravity, fracture [J]
};

class SeriesObserver {
 public:
  virtual ~SeriesObserver() = default;
  virtual void columns(std::vector<std::string>& out) const = 0;
  virtual void values(const SeriesRow& row, std::vector<double>& out) = 0;
  // After every step (a row or not), over its dt.
  virtual void after_step(double /*dt*/) {}
  // Checkpoints: what the observer has integrated or remembered so far (a running integral,
  // the last step's power for the trapezoidal rule, a maximum), under prefix.
  virtual void save_state(StateArchive& /*archive*/, const std::string& /*prefix*/) const {}
  virtual void restore_state(const StateArchive& /*archive*/, const std::string& /*prefix*/) {}
};

// The observers of a scene, in the order of the columns: the flow; the force on each contact
// surface; the walls that report force; the structure; the energy budget (with contact).
std::vector<std::unique_ptr<SeriesObserver>> sph_series_observers(SphSystem& sph, const CoupledStepper& stepper);
// E_V so far, from the flow's observer (the first of sph_series_observers).
double viscous_dissipation(const std::vector<std::unique_ptr<SeriesObserver>>& observers);

}  // namespace sphfdem
