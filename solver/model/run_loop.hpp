#pragma once
// The one time loop of every kind of scene: the events (series rows, snapshots, the end), the
// step, the health check after it, the progress line and the end-of-run state. What a step
// is, and what a scene writes, belong to its stepper:
//  - a structure alone (spring, bar, FDEM blocks): central difference at a fixed step,
//    t = n dt (model/model.cpp);
//  - a flow, with or without a structure: kick-drift-kick at an adaptive step whose time is a
//    compensated sum, clipped so that snapshots and the end fall exactly on their times
//    (model/sph_run.cpp, model/coupled_stepper.hpp).
#include <functional>
#include <string>

#include "core/progress.hpp"
#include "core/state_archive.hpp"

namespace sphfdem {

class SceneStepper {
 public:
  virtual ~SceneStepper() = default;
  // A fixed step: the time after n steps is n dt and the loop does not clip steps onto
  // events; the run ends after fixed_steps() steps. Otherwise the step adapts and the run ends
  // at end_time.
  virtual bool fixed_step() const = 0;
  virtual long fixed_steps() const { return 0; }
  // The first step's size [s], and the next one's after a step.
  virtual double first_step() = 0;
  virtual double next_step() = 0;
  // One step of dt from t to t_next (t + dt, or the event's time exactly).
  virtual void advance(double t, double dt, double t_next) = 0;
  // Empty while the step went well and its state is sound; otherwise the first problem found
  // (an implicit solve that did not converge, an inverted element, a particle out of bounds).
  virtual std::string health() = 0;
  // Writes the state to keep after an unstable step and says which one it is ("last good
  // state (step 12) written"); its step and time are the run's end.
  virtual std::string keep_state_after_failure(long step, double t, long& kept_step, double& kept_time) = 0;
  // After a sound step, before its row and snapshot: the observers' integrals (dt: the step
  // just taken).
  virtual void after_step(long step, double dt) = 0;
  // After the step's row and snapshot, before the next step (e.g. reordering the particles,
  // which must not change the order of the sums a row takes).
  virtual void end_of_step(long /*step*/) {}
  virtual void series_row(double t, double dt) = 0;
  virtual void snapshot(long step, double t) = 0;
  // Checkpoints, taken after end_of_step: everything the stepper needs to go on exactly as if
  // the run had not stopped (its systems, observers, and where its outputs stand). save_state
  // must not change any state: a run with checkpoints gives the hash of a run without.
  // restore_state takes a stepper built from the same scene back to the saved state.
  virtual void save_state(StateArchive& archive) = 0;
  virtual void restore_state(const StateArchive& archive) = 0;
};

// When checkpoints are written: by simulated time (at the first step end at or past each
// multiple of interval; steps are not clipped onto them, so the stepping is the same as
// without) and by wall-clock time since the last one. Either 0: off.
struct CheckpointPolicy {
  double interval = 0.0;       // [s] simulated
  double wall_interval = 0.0;  // [s] wall clock
  // Writes the archive as the checkpoint of (step, t); the loop has put its own state in it.
  std::function<void(StateArchive&, long step, double t)> write;
};

struct LoopParams {
  double end_time = 0.0;        // [s]
  long max_steps = 0;           // [run] max_steps
  double series_interval = 0.0; // [s]; 0: a row every step
  double snapshot_interval = 0.0;  // [s]; 0: the first and the last state only
  CheckpointPolicy checkpoints;
  // A restart: the loop's and the stepper's state from this checkpoint; the loop then goes on
  // from its step without writing the initial row and snapshot again.
  const StateArchive* resume = nullptr;
};

struct LoopResult {
  bool unstable = false;
  std::string message;  // with unstable: where and when it went wrong, and what was kept
  long steps = 0;       // steps of the state the run ends with (the kept one if unstable)
  double time = 0.0;    // [s], its time
  double last_dt = 0.0; // the last step's size [s]
  double stepping_s = 0.0;  // wall time of the loop [s]
  long checkpoints = 0;     // checkpoints written by this run
};

// Writes the first row and snapshot, then steps to the end. Throws Error(instability) when
// the run cannot go on (max_steps reached, the step collapsed).
LoopResult run_loop(SceneStepper& stepper, const LoopParams& params, Progress& progress);

}  // namespace sphfdem
