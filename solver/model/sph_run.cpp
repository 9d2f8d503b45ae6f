// The run loop of an SPH scene: events (snapshots, the end), the step and its health check,
// the series and snapshots, the state hash and the record. The step itself is
// model/coupled_stepper.hpp, the series' columns and values model/series_observers.hpp.
// Time is the compensated (Neumaier) sum of the steps taken, and steps are clipped so that
// snapshots and the end fall exactly on their times.
#include "model/sph_run.hpp"

#include <chrono>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"
#include "core/progress.hpp"
#include "core/state_hash.hpp"
#include "core/threads.hpp"
#include "fdem/fdem_system.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "io/json_file.hpp"
#include "model/sph_setup.hpp"
#include "model/coupled_stepper.hpp"
#include "model/series_observers.hpp"
#include "sph/sph_system.hpp"

namespace sphfdem {

namespace {

// Neumaier's compensated sum: the time after n steps does not drift with n.
class CompensatedTime {
 public:
  void add(double dt) {
    const double t = sum_ + dt;
    comp_ += std::fabs(sum_) >= std::fabs(dt) ? (sum_ - t) + dt : (dt - t) + sum_;
    sum_ = t;
  }
  void set(double t) { sum_ = t, comp_ = 0.0; }
  double value() const { return sum_ + comp_; }

 private:
  double sum_ = 0.0, comp_ = 0.0;
};

// The state hash: every particle's hashed fields (particle_fields()), in id order so that
// memory order cannot matter; the structure's displacement and velocity; the step count.
std::string sph_state_hash(const ParticleArrays& P, const CoupledStepper& stepper, long step) {
  std::vector<std::int64_t> by_id(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) by_id[static_cast<std::size_t>(P.id[i])] = static_cast<std::int64_t>(i);
  std::vector<const std::vector<double>*> hashed;  // the fields marked for the hash, in list order
  for (const auto& f : particle_fields())
    if (f.use & field_hash) hashed.push_back(&(P.*f.member));
  std::vector<double> state;
  state.reserve(hashed.size() * P.size());
  for (std::size_t k = 0; k < P.size(); ++k) {
    const std::size_t i = static_cast<std::size_t>(by_id[k]);
    for (const auto* v : hashed) state.push_back((*v)[i]);
  }
  StateHash hash;
  hash.add(state);
  if (stepper.structure()) {
    hash.add(stepper.structure_displacement());
    hash.add(stepper.structure_velocity());
  }
  const std::int64_t step64 = step;
  hash.add(std::span<const std::int64_t>(&step64, 1));
  return hash.hex();
}

}  // namespace

RunSummary run_sph_scene(const Scene& scene, const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  // 1. Build: particles, grid, EOS, rheology, and the structure. Input errors surface here,
  // before any output.
  SphSystem sph(sph_setup(scene));
  ThreadScope threads(options.threads >= 0 ? options.threads : static_cast<int>(scene.run.threads));
  const ParticleArrays& P = sph.particles();
  if (!options.quiet && options.log != nullptr) {
    print_scene(scene, options.log);
    std::fprintf(options.log,
                 "# model sph: %zu fluid and %zu wall particles, h = %.6g m, energy equation %s, %d threads\n",
                 P.fluid, P.wall, sph.smoothing_length(), sph.energy_equation() ? "on" : "off (EOS ignores E)",
                 threads.count());
  }
  CoupledStepper stepper(sph, scene);
  const FdemSystem* structure = stepper.structure();
  if (structure && !options.quiet && options.log != nullptr) {
    std::fprintf(options.log, "# structure: %s\n", structure_record(*structure).dump().c_str());
    if (stepper.carried_particles() > 0)
      std::fprintf(options.log, "# structure: %zu boundary particles carried by its tetrahedra\n",
                   stepper.carried_particles());
  }
  // The energy budget of a run with contact.
  sph.track_energy(sph.surface_contact() != nullptr);

  // 2. Initial rates; the observers of the series, and the outputs.
  stepper.initial_rates();
  std::vector<std::unique_ptr<SeriesObserver>> observers = sph_series_observers(sph, stepper);
  std::filesystem::create_directories(options.out_dir);
  std::vector<std::string> columns;
  for (const auto& o : observers) o->columns(columns);
  CsvSeriesWriter series(options.out_dir / "series.csv", columns);
  auto row = [&](double t, double dt_used) {
    SeriesRow r;
    r.t = t, r.dt = dt_used;
    r.flow = sph.diagnostics();  // the full diagnostics only when a row is written
    r.structure = stepper.structure_energies();
    std::vector<double> values;
    for (const auto& o : observers) o->values(r, values);
    series.row(values);
  };
  std::unique_ptr<SnapshotWriter> snapshots;
  if (scene.output.snapshots) snapshots = std::make_unique<SnapshotWriter>(options.out_dir / "snapshots");
  std::map<std::string, std::unique_ptr<SnapshotWriter>> structure_snapshots;
  auto snapshot = [&](long n, double t) {
    if (!snapshots) return;
    snapshots->write(n, t, sph.mesh_fields());
    if (!structure) return;
    const auto& su = stepper.structure_displacement();
    const auto& sv = stepper.structure_velocity();
    std::vector<std::pair<std::string, MeshFields>> meshes = {{"structure", structure->mesh_fields(su, sv)}};
    for (auto& m : structure->extra_meshes(su, sv)) meshes.push_back(std::move(m));
    for (auto& [name, mesh] : meshes) {
      auto& writer = structure_snapshots[name];
      if (!writer) writer = std::make_unique<SnapshotWriter>(options.out_dir / name);
      writer->write(n, t, mesh);
    }
  };
  row(0.0, 0.0);
  snapshot(0, 0.0);

  // 3. The time loop.
  CompensatedTime time;
  long step = 0;
  double dt = stepper.first_step();
  const double end = scene.run.end_time;
  const double snap_dt = scene.output.snapshot_interval, series_dt = scene.output.series_interval;
  long next_snap = 1, next_series = 1;
  Progress progress(end, options.log, options.quiet);
  RunSummary summary;
  summary.status = "completed";
  const double min_dt = 1e-14 * end;  // a step this small means the run has stalled
  const auto t_loop = std::chrono::steady_clock::now();

  while (time.value() < end) {
    SPHFDEM_REQUIRE(instability, step < scene.run.max_steps,
                    "the run reached [run] max_steps = " << scene.run.max_steps << " at t = " << time.value()
                                                         << " s before end_time = " << end << " s");
    // 4. Choose the step and clip it onto the next event (snapshot or end).
    double next_event = end;
    if (snap_dt > 0.0) next_event = std::min(next_event, static_cast<double>(next_snap) * snap_dt);
    const double remaining = next_event - time.value();
    bool on_event = false;
    if (dt >= remaining) {
      dt = remaining;
      on_event = true;
    }
    SPHFDEM_REQUIRE(instability, dt > min_dt || on_event,
                    "the stable step fell to " << dt << " s at t = " << time.value() << " s (step " << step
                                               << "): the flow is collapsing");

    // 5. The step.
    const double t_next = on_event ? next_event : time.value() + dt;
    const std::string viscous_failure = stepper.step(time.value(), dt, t_next);
    ++step;
    if (on_event) time.set(next_event);
    else time.add(dt);
    const double t = time.value();

    // 6. Health: the structure finite and within its limit, the implicit solve converged, every
    // fluid particle finite, within the density band and admissible. The first problem found
    // ends the run with the state of this step written. (SPH has no cheap copy of the previous
    // state; the snapshot is the first bad one, with the particle named, and every earlier
    // snapshot stays valid.)
    std::string problem = stepper.structure_health();
    if (problem.empty()) problem = viscous_failure;
    if (problem.empty()) {
      const std::size_t bad = sph.first_bad_particle();
      if (bad < P.fluid) problem = sph.describe(bad);
    }
    if (!problem.empty()) {
      summary.status = "unstable";
      summary.message = "run became unstable at step " + std::to_string(step) + ", t = " + std::to_string(t) +
                        " s: " + problem + "; state at this step written";
      snapshot(step, t);
      break;
    }

    // 7. Observers, the series and snapshots.
    for (const auto& o : observers) o->after_step(dt);
    const bool final_step = t >= end;
    if (series_dt <= 0.0 || t >= static_cast<double>(next_series) * series_dt * (1.0 - 1e-12) || final_step) {
      row(t, dt);
      if (series_dt > 0.0) next_series = static_cast<long>(std::floor(t / series_dt * (1.0 + 1e-12))) + 1;
    }
    if (snapshots && (final_step || (snap_dt > 0.0 && on_event && t < end))) {
      snapshot(step, t);
    }
    if (on_event && snap_dt > 0.0 && t >= static_cast<double>(next_snap) * snap_dt * (1.0 - 1e-12)) ++next_snap;
    // Reordering permutes every per-particle array, rates included, so nothing is recomputed.
    if (scene.sph->reorder_interval > 0 && step % scene.sph->reorder_interval == 0) sph.reorder();
    progress.update(step, t, dt);
    dt = stepper.next_step();
  }
  const double loop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_loop).count();
  series.commit();

  // 8. Record.
  const std::string state_hash = sph_state_hash(P, stepper, step);

  const bool unstable = summary.status == "unstable";
  summary.steps = step;
  summary.time = time.value();
  summary.dt = dt;
  summary.threads = threads.count();
  summary.state_hash = state_hash;
  summary.out_dir = options.out_dir;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  if (!unstable) progress.finish(step, summary.time);
  nlohmann::json fields = {{"fluid_particles", P.fluid},
              {"wall_particles", P.wall},
              {"smoothing_length", sph.smoothing_length()},
              {"neighbour_pairs", sph.pair_evaluations()},
              {"fluid_particle_steps_per_s", loop_s > 0 ? static_cast<double>(P.fluid) * step / loop_s : 0.0},
              {"viscous_dissipation", viscous_dissipation(observers)}};
  if (structure) {
    fields["structure"] = structure_record(*structure);
    fields["structure_stable_step"] = stepper.structure_step();
  }
  if (sph.implicit_viscosity()) fields["implicit_viscosity_iterations_max"] = sph.implicit_iterations_max();
  finish_run(scene, structure ? "sph+structure" : "sph", snapshots != nullptr, loop_s, fields, options, summary);
  return summary;
}

}  // namespace sphfdem
