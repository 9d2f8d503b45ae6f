// An SPH scene, with or without a structure: its build, its stepper for the shared time loop
// (model/run_loop.hpp: events, health, progress), its state hash and its record. The step
// itself is model/coupled_stepper.hpp, the series' columns and values
// model/series_observers.hpp.
#include "model/sph_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"
#include "core/progress.hpp"
#include "core/state_hash.hpp"
#include "core/threads.hpp"
#include "fdem/fdem_system.hpp"
#include "geometry/height_field.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "io/json_file.hpp"
#include "model/checkpointing.hpp"
#include "model/run_loop.hpp"
#include "model/runout_maps.hpp"
#include "model/sph_setup.hpp"
#include "model/coupled_stepper.hpp"
#include "model/series_observers.hpp"
#include "sph/sph_system.hpp"

namespace sphfdem {

namespace {

// The state hash: every particle's hashed fields (particle_fields()), in id order so that
// memory order cannot matter; the structure's displacement and velocity; the step count.
std::string sph_state_hash(const ParticleArrays& P, const CoupledStepper& stepper, long step) {
  // Indices in ascending id (ids have gaps once particles have left the domain).
  std::vector<std::int64_t> by_id(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) by_id[i] = static_cast<std::int64_t>(i);
  std::sort(by_id.begin(), by_id.end(), [&](std::int64_t a, std::int64_t b) { return P.id[a] < P.id[b]; });
  std::vector<const std::vector<double>*> hashed;  // the fields marked for the hash, in list order
  for (const auto& f : particle_fields())
    if (f.use & field_hash) hashed.push_back(&(P.*f.member));
  for (const auto& f : P.material)  // the flow material's own, after the common ones
    if (f.spec.use & field_hash) hashed.push_back(&f.values);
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

// A flow, with or without a structure: kick-drift-kick at the adaptive step of
// model/coupled_stepper.hpp; an unstable run keeps the state of the step that went bad (SPH
// has no cheap copy of the previous state; every earlier snapshot stays valid).
class SphSceneStepper final : public SceneStepper {
 public:
  SphSceneStepper(const Scene& scene, SphSystem& sph, CoupledStepper& stepper,
                  std::vector<std::unique_ptr<SeriesObserver>>& observers, CsvSeriesWriter& series,
                  const std::filesystem::path& out_dir)
      : scene_(scene), sph_(sph), stepper_(stepper), observers_(observers), series_(series), out_dir_(out_dir) {
    if (scene.output.snapshots) snapshots_ = std::make_unique<SnapshotWriter>(out_dir / "snapshots");
  }
  bool fixed_step() const override { return false; }
  double first_step() override { return stepper_.first_step(); }
  double next_step() override { return stepper_.next_step(); }
  void advance(double t, double dt, double t_next) override {
    step_failure_ = stepper_.step(t, dt, t_next);
    if (step_failure_.empty()) sph_.update_sleep(dt, t_next);  // sleeping deposits (a no-op without)
    sph_.remove_outside();  // particles beyond a closed side of the domain leave the run
  }
  // The structure finite and within its limit, the implicit solve converged, every fluid
  // particle finite, within the density band and admissible.
  std::string health() override {
    std::string problem = stepper_.structure_health();
    if (problem.empty()) problem = step_failure_;
    if (problem.empty()) {
      const std::size_t bad = sph_.first_bad_particle();
      if (bad < sph_.particles().fluid) problem = sph_.describe(bad);
    }
    return problem;
  }
  std::string keep_state_after_failure(long step, double t, long&, double&) override {
    snapshot(step, t);
    return "state at this step written";
  }
  void after_step(long, double dt) override {
    for (const auto& o : observers_) o->after_step(dt);
  }
  // Reordering permutes every per-particle array, rates included, so nothing is recomputed; it
  // comes after the row, whose sums run in particle order.
  void end_of_step(long step) override {
    if (scene_.sph->reorder_interval > 0 && step % scene_.sph->reorder_interval == 0) sph_.reorder();
  }
  void series_row(double t, double dt) override {
    SeriesRow r;
    r.t = t, r.dt = dt;
    r.flow = sph_.diagnostics();  // the full diagnostics only when a row is written
    r.structure = stepper_.structure_energies();
    std::vector<double> values;
    for (const auto& o : observers_) o->values(r, values);
    series_.row(values);
  }
  void snapshot(long n, double t) override {
    if (!snapshots_) return;
    snapshots_->write(n, t, sph_.mesh_fields());
    if (n == 0) write_terrain();
    const FdemSystem* structure = stepper_.structure();
    if (!structure) return;
    const auto& su = stepper_.structure_displacement();
    const auto& sv = stepper_.structure_velocity();
    std::vector<std::pair<std::string, MeshFields>> meshes = {{"structure", structure->mesh_fields(su, sv)}};
    for (auto& m : structure->extra_meshes(su, sv)) meshes.push_back(std::move(m));
    for (auto& [name, mesh] : meshes) {
      auto& writer = structure_snapshots_[name];
      if (!writer) writer = std::make_unique<SnapshotWriter>(out_dir_ / name);
      writer->write(n, t, mesh);
    }
  }
  bool writes_snapshots() const { return snapshots_ != nullptr; }
  // The flow and the structure, the observers' integrals, where the series and the snapshot
  // indices stand.
  void save_state(StateArchive& a) override {
    stepper_.save_state(a);
    for (std::size_t k = 0; k < observers_.size(); ++k) observers_[k]->save_state(a, "observer." + std::to_string(k) + ".");
    save_series_mark(a, series_.mark());
    std::map<std::string, const SnapshotWriter*> writers;
    if (snapshots_) writers["snapshots"] = snapshots_.get();
    for (const auto& [name, w] : structure_snapshots_) writers[name] = w.get();
    save_snapshot_indices(a, writers);
  }
  void restore_state(const StateArchive& a) override {
    stepper_.restore_state(a);
    for (std::size_t k = 0; k < observers_.size(); ++k)
      observers_[k]->restore_state(a, "observer." + std::to_string(k) + ".");
    resume_snapshot_writers(a, snapshots_.get(), structure_snapshots_, out_dir_);
  }

 private:
  // The [terrain], once, as a triangle surface with its elevation, so that ParaView shows the
  // flow over its ground (terrain/snapshots.xdmf).
  void write_terrain() {
    const ParticleSurfaceContact* contact = sph_.surface_contact();
    if (!contact) return;
    for (std::size_t k = 0; k < contact->surfaces(); ++k) {
      const HeightField& f = contact->surface(k).height;
      if (f.nx == 0) continue;
      const TriangleMesh tm = height_field_mesh(f);
      MeshFields m;
      m.topology = "Triangle";
      m.nodes_per_cell = 3;
      std::vector<double> elevation;
      for (const Vec3& v : tm.vertices) {
        m.positions.insert(m.positions.end(), {v.x(), v.y(), v.z()});
        elevation.push_back(v.z());
      }
      for (const auto& t : tm.triangles) m.cells.insert(m.cells.end(), {t[0], t[1], t[2]});
      m.node_fields.push_back({"elevation", std::move(elevation)});
      SnapshotWriter(out_dir_ / contact->surface(k).name).write(0, 0.0, m);
    }
  }

  const Scene& scene_;
  SphSystem& sph_;
  CoupledStepper& stepper_;
  std::vector<std::unique_ptr<SeriesObserver>>& observers_;
  CsvSeriesWriter& series_;
  std::filesystem::path out_dir_;
  std::unique_ptr<SnapshotWriter> snapshots_;
  std::map<std::string, std::unique_ptr<SnapshotWriter>> structure_snapshots_;
  std::string step_failure_;
};

}  // namespace

RunSummary run_sph_scene(const Scene& scene, const RunOptions& run_options) {
  const auto t_start = std::chrono::steady_clock::now();
  // 0. A restart: its checkpoint, checked against the scene and the program before anything
  // is built; the run goes on in its own folder.
  RunOptions options = run_options;
  std::optional<RestartPoint> restart;
  if (!options.restart.empty()) {
    restart = find_restart(scene, options.restart);
    options.out_dir = restart->out_dir;
  }
  // 1. Build: particles, grid, EOS, rheology, and the structure. Input errors surface here,
  // before any output.
  nlohmann::json setup_record = nlohmann::json::object();  // the files the set-up read
  SphSystem sph(sph_setup(scene, &setup_record));
  ThreadScope threads(options.threads >= 0 ? options.threads : static_cast<int>(scene.run.threads));
  const ParticleArrays& P = sph.particles();
  if (!options.quiet && options.log != nullptr) {
    print_scene(scene, options.log);
    std::fprintf(options.log,
                 "# model sph: %zu fluid and %zu wall particles, h = %.6g m, energy equation %s, %d threads\n",
                 P.fluid, P.wall, sph.smoothing_length(), sph.energy_equation() ? "on" : "off (EOS ignores E)",
                 threads.count());
    if (setup_record.contains("terrain")) {
      const auto& t = setup_record["terrain"];
      std::fprintf(options.log, "# terrain: %s (%s), %s x %s cells of %s x %s m, CRS %s, checksum %s\n",
                   t["file"].get<std::string>().c_str(), t["driver"].get<std::string>().c_str(),
                   t["cells"][0].dump().c_str(), t["cells"][1].dump().c_str(), t["cell_size"][0].dump().c_str(),
                   t["cell_size"][1].dump().c_str(), t["crs"].get<std::string>().c_str(),
                   t["checksum_fnv1a64"].get<std::string>().c_str());
    }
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
  sph.track_energy(sph.surface_contact() != nullptr || sph.wall_friction());

  // 2. Initial rates; the observers of the series, and the outputs.
  stepper.initial_rates();
  std::vector<std::unique_ptr<SeriesObserver>> observers = sph_series_observers(sph, stepper);
  // The run-out maps of a flow over a terrain (none without one: nothing to map onto).
  RunoutMaps* maps = nullptr;
  if (scene.terrain && sph.surface_contact()) {
    const ParticleSurfaceContact& contact = *sph.surface_contact();
    for (std::size_t k = 0; k < contact.surfaces(); ++k) {
      if (contact.surface(k).height.nx == 0) continue;
      auto m = std::make_unique<RunoutMaps>(sph, contact.surface(k).height,
                                            setup_record["terrain"].value("crs_wkt", std::string()));
      maps = m.get();
      observers.push_back(std::move(m));
      break;
    }
  }
  if (restart && options.log != nullptr) print_restart(*restart, options.log);
  const StateArchive* resume = restart ? &restart->checkpoint.state : nullptr;
  std::filesystem::create_directories(options.out_dir);
  std::vector<std::string> columns;
  for (const auto& o : observers) o->columns(columns);
  CsvSeriesWriter series(options.out_dir / "series.csv", columns, series_mark(resume));

  // 3. The time loop (model/run_loop.hpp); a restart restores the state in it.
  SphSceneStepper scene_stepper(scene, sph, stepper, observers, series, options.out_dir);
  Progress progress(scene.run.end_time, options.log, options.quiet);
  const LoopParams loop_params = loop_params_of(scene, options.out_dir, resume);
  const LoopResult loop = run_loop(scene_stepper, loop_params, progress);
  const double loop_s = loop.stepping_s;
  series.commit();
  const nlohmann::json map_record = maps ? maps->write(options.out_dir) : nlohmann::json();

  // 4. Record.
  RunSummary summary;
  summary.status = loop.unstable ? "unstable" : "completed";
  summary.message = loop.message;
  summary.steps = loop.steps;
  summary.time = loop.time;
  summary.dt = loop.last_dt;
  summary.threads = threads.count();
  summary.state_hash = sph_state_hash(P, stepper, loop.steps);
  summary.out_dir = options.out_dir;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  nlohmann::json fields = {{"fluid_particles", P.fluid},
              {"removed_particles", sph.removed_particles()},
              {"removed_mass", sph.removed_mass()},
              {"wall_particles", P.wall},
              {"smoothing_length", sph.smoothing_length()},
              {"neighbour_pairs", sph.pair_evaluations()},
              {"fluid_particle_steps_per_s", loop_s > 0 ? static_cast<double>(P.fluid) * loop.steps / loop_s : 0.0},
              {"viscous_dissipation", viscous_dissipation(observers)}};
  if (structure) {
    fields["structure"] = structure_record(*structure);
    fields["structure_stable_step"] = stepper.structure_step();
  }
  for (const auto& [key, value] : setup_record.items()) fields[key] = value;
  if (maps) fields["maps"] = map_record;
  if (sph.implicit_viscosity()) fields["implicit_viscosity_iterations_max"] = sph.implicit_iterations_max();
  add_checkpoint_record(restart ? &*restart : nullptr, loop, fields);
  finish_run(scene, structure ? "sph+structure" : "sph", scene_stepper.writes_snapshots(), loop_s, fields, options, summary);
  return summary;
}

}  // namespace sphfdem
