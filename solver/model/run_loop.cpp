#include "model/run_loop.hpp"

#include <chrono>
#include <cmath>

#include "core/error.hpp"

namespace sphfdem {

namespace {

// Neumaier's compensated sum: the time after n adaptive steps does not drift with n.
class CompensatedTime {
 public:
  void add(double dt) {
    const double t = sum_ + dt;
    comp_ += std::fabs(sum_) >= std::fabs(dt) ? (sum_ - t) + dt : (dt - t) + sum_;
    sum_ = t;
  }
  void set(double t) { sum_ = t, comp_ = 0.0; }
  double value() const { return sum_ + comp_; }
  // Both parts, for checkpoints: the value alone would lose the compensation.
  double sum() const { return sum_; }
  double compensation() const { return comp_; }
  void restore(double sum, double comp) { sum_ = sum, comp_ = comp; }

 private:
  double sum_ = 0.0, comp_ = 0.0;
};

// Is a time at or past event k of an interval (within round-off)?
bool reached(double t, long k, double interval) { return t >= static_cast<double>(k) * interval * (1.0 - 1e-12); }
long next_event_after(double t, double interval) { return static_cast<long>(std::floor(t / interval * (1.0 + 1e-12))) + 1; }

}  // namespace

LoopResult run_loop(SceneStepper& stepper, const LoopParams& params, Progress& progress) {
  const bool fixed = stepper.fixed_step();
  const long fixed_steps = stepper.fixed_steps();
  const double end = params.end_time;
  const double snap_dt = params.snapshot_interval, series_dt = params.series_interval;
  const double min_dt = 1e-14 * end;  // an adaptive step this small means the run has stalled
  long next_snap = 1, next_series = 1;
  const CheckpointPolicy& checkpoints = params.checkpoints;
  long next_checkpoint = 1;

  LoopResult result;
  CompensatedTime time;
  long step = 0;
  double dt = 0.0;
  if (params.resume) {
    // 1'. A restart: the state of the checkpoint's step end, with the next step's size as the
    // run had computed it, and where its events stood.
    const StateArchive& a = *params.resume;
    stepper.restore_state(a);
    step = static_cast<long>(a.integer("loop.step"));
    time.restore(a.real("loop.time_sum"), a.real("loop.time_compensation"));
    dt = a.real("loop.dt");
    next_snap = static_cast<long>(a.integer("loop.next_snapshot"));
    next_series = static_cast<long>(a.integer("loop.next_series"));
    next_checkpoint = static_cast<long>(a.integer("loop.next_checkpoint"));
    // A restart may take another checkpoint interval: its events then count from here.
    if (a.real("loop.checkpoint_interval") != checkpoints.interval && checkpoints.interval > 0.0)
      next_checkpoint = next_event_after(time.value(), checkpoints.interval);
    result.steps = step;
    result.time = time.value();
    result.last_dt = a.real("loop.last_dt");
  } else {
    // 1. The initial state.
    stepper.series_row(0.0, 0.0);
    stepper.snapshot(0, 0.0);
    dt = stepper.first_step();
  }
  const auto t_loop = std::chrono::steady_clock::now();
  auto t_checkpoint = t_loop;
  auto done = [&] { return fixed ? step >= fixed_steps : time.value() >= end; };
  while (!done()) {
    SPHFDEM_REQUIRE(instability, step < params.max_steps,
                    "the run reached [run] max_steps = " << params.max_steps << " at t = " << time.value()
                                                         << " s before end_time = " << end << " s");
    // 2. An adaptive step is clipped onto the next event (a snapshot or the end).
    bool on_event = false;
    double next_event = end;
    if (!fixed) {
      if (snap_dt > 0.0) next_event = std::min(next_event, static_cast<double>(next_snap) * snap_dt);
      const double remaining = next_event - time.value();
      if (dt >= remaining) {
        dt = remaining;
        on_event = true;
      }
      SPHFDEM_REQUIRE(instability, dt > min_dt || on_event,
                      "the stable step fell to " << dt << " s at t = " << time.value() << " s (step " << step
                                                 << "): the flow is collapsing");
    }

    // 3. The step; the time is n dt for a fixed step, else the compensated sum.
    const double t_next = fixed ? static_cast<double>(step + 1) * dt : (on_event ? next_event : time.value() + dt);
    stepper.advance(time.value(), dt, t_next);
    ++step;
    if (fixed || on_event) time.set(t_next);
    else time.add(dt);
    const double t = time.value();

    // 4. Health: the first problem ends the run with the state the stepper keeps.
    const std::string problem = stepper.health();
    if (!problem.empty()) {
      long kept_step = step;
      double kept_time = t;
      const std::string kept = stepper.keep_state_after_failure(step, t, kept_step, kept_time);
      char where[96];
      std::snprintf(where, sizeof where, "run became unstable at step %ld, t = %.9g s: ", step, t);
      result.unstable = true;
      result.message = where + problem + "; " + kept;
      result.steps = kept_step;
      result.time = kept_time;
      result.last_dt = dt;
      break;
    }

    // 5. Observers, the series and snapshots.
    stepper.after_step(step, dt);
    const bool final_step = done();
    if (series_dt <= 0.0 || reached(t, next_series, series_dt) || final_step) {
      stepper.series_row(t, dt);
      if (series_dt > 0.0) next_series = next_event_after(t, series_dt);
    }
    const bool snap_due = snap_dt > 0.0 && reached(t, next_snap, snap_dt);
    if (final_step || (fixed ? snap_due : snap_dt > 0.0 && on_event && t < end)) stepper.snapshot(step, t);
    if (fixed && snap_due) next_snap = next_event_after(t, snap_dt);
    if (!fixed && on_event && snap_due) ++next_snap;
    stepper.end_of_step(step);
    progress.update(step, t, dt);
    result.steps = step;
    result.time = t;
    result.last_dt = dt;
    dt = stepper.next_step();

    // 6. A checkpoint, when one is due, of the state the next step starts from. Neither trigger
    // touches the stepping: the simulated one does not clip steps, and the wall-clock one
    // decides only when the (read-only) save happens.
    if (!checkpoints.write || done()) continue;
    bool due = false;
    if (checkpoints.interval > 0.0 && reached(t, next_checkpoint, checkpoints.interval)) {
      due = true;
      next_checkpoint = next_event_after(t, checkpoints.interval);
    }
    const auto now = std::chrono::steady_clock::now();
    if (checkpoints.wall_interval > 0.0 &&
        std::chrono::duration<double>(now - t_checkpoint).count() >= checkpoints.wall_interval)
      due = true;
    if (!due) continue;
    StateArchive a;
    a.put_integer("loop.step", step);
    a.put_real("loop.time_sum", time.sum());
    a.put_real("loop.time_compensation", time.compensation());
    a.put_real("loop.dt", dt);
    a.put_real("loop.last_dt", result.last_dt);
    a.put_integer("loop.next_snapshot", next_snap);
    a.put_integer("loop.next_series", next_series);
    a.put_integer("loop.next_checkpoint", next_checkpoint);
    a.put_real("loop.checkpoint_interval", checkpoints.interval);
    stepper.save_state(a);
    checkpoints.write(a, step, t);
    ++result.checkpoints;
    t_checkpoint = std::chrono::steady_clock::now();
  }
  result.stepping_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_loop).count();
  if (!result.unstable) progress.finish(result.steps, result.time);
  return result;
}

}  // namespace sphfdem
