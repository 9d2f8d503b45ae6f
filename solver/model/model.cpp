#include "model/model.hpp"

#include "model/checkpointing.hpp"
#include "model/run_loop.hpp"
#include "model/sph_run.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <numbers>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/random.hpp"
#include "core/state_hash.hpp"
#include "core/threads.hpp"
#include "fdem/fdem_system.hpp"
#include "fdem/lumped_bar.hpp"
#include "fdem/spring_mass.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "io/json_file.hpp"
#include "geometry/gmsh_reader.hpp"
#include "geometry/voronoi_blocks.hpp"
#include "time/central_difference.hpp"

namespace sphfdem {

namespace {

std::vector<double> bar_initial_field(const Scene& scene, const LumpedBar& bar) {
  const BarParams& p = *scene.bar;
  const std::size_t nodes = bar.dof_count();
  std::vector<double> u(nodes, 0.0);
  if (p.initial_displacement == BarInitialDisplacement::random) {
    Random rng(static_cast<std::uint64_t>(p.seed));
    for (std::size_t i = 0; i < nodes; ++i) u[i] = rng.uniform(-p.amplitude, p.amplitude);
  } else if (p.initial_displacement == BarInitialDisplacement::first_mode) {
    const bool left = bar.params().fix_left, right = bar.params().fix_right;
    for (std::size_t i = 0; i < nodes; ++i) {
      const double s = static_cast<double>(i) / static_cast<double>(nodes - 1);  // x / L
      const double pi = std::numbers::pi;
      if (left && right) u[i] = std::sin(pi * s);
      else if (left) u[i] = std::sin(0.5 * pi * s);
      else if (right) u[i] = std::cos(0.5 * pi * s);
      else u[i] = std::cos(pi * s);
      u[i] *= p.amplitude;
    }
  } else {
    const CsvTable table = read_csv(p.initial_file);
    const std::vector<double> values = table.values("displacement");
    SPHFDEM_REQUIRE(input, values.size() == nodes,
                    scene.where("bar.initial_file") << "[bar] initial_file = \"" << p.initial_file << "\" has "
                                                    << values.size() << " displacements; the bar has " << nodes
                                                    << " nodes (elements + 1)");
    for (std::size_t i = 0; i < nodes; ++i) {
      SPHFDEM_REQUIRE(input, std::isfinite(values[i]) && std::fabs(values[i]) < scene.run.displacement_limit,
                      p.initial_file << ": displacement of node " << i << " is " << values[i]
                                     << "; allowed: finite and below [run] displacement_limit");
      u[i] = values[i];
    }
  }
  for (std::size_t i = 0; i < nodes; ++i) {
    if (bar.is_fixed(i)) u[i] = 0.0;  // fixed nodes do not move
  }
  return u;
}

std::vector<std::string> series_columns(const MechanicalSystem& system) {
  std::vector<std::string> c = {"time [s]",           "probe_displacement [m]", "probe_velocity [m/s]",
                                "max_abs_displacement [m]", "kinetic_energy [J]", "strain_energy [J]",
                                "total_energy [J]"};
  for (auto& extra : system.extra_series_columns()) c.push_back(std::move(extra));
  return c;
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

}  // namespace

std::unique_ptr<FdemSystem> build_structure(const Scene& scene) {
  const StructureParams& st = *scene.structure;
  const CohesiveParams& co = *scene.cohesive;
  const Vec3 lo(st.min[0], st.min[1], st.min[2]), hi(st.max[0], st.max[1], st.max[2]);
  BlockMesh mesh;
  if (st.blocks == BlockGenerator::voronoi) {
    VoronoiBlockParams vp;
    vp.min = lo;
    vp.max = hi;
    vp.block_size = st.block_size;
    vp.seed = st.seed;
    vp.lloyd_iterations = static_cast<int>(st.lloyd_iterations);
    vp.merge_fraction = st.merge_fraction;
    mesh = voronoi_blocks(vp);
  } else if (st.blocks == BlockGenerator::gmsh) {
    mesh = read_gmsh_blocks(st.mesh_file);
  } else {
    std::array<int, 3> n{};
    for (int d = 0; d < 3; ++d) n[d] = std::max(1, static_cast<int>(std::lround((hi[d] - lo[d]) / st.block_size)));
    mesh = box_blocks(lo, hi, n);
  }
  FdemParams fp;
  fp.rock = {st.density, st.youngs_modulus, st.poisson_ratio};
  fp.cohesive = {co.stiffness,     co.normal_strength, co.shear_strength, co.mode_I_energy,
                 co.mode_II_energy,
                 co.criterion,
                 co.exponent};
  fp.gravity = Vec3(st.gravity[0], st.gravity[1], st.gravity[2]);
  fp.contact = st.contact;
  fp.contact_stiffness = st.contact_stiffness;
  fp.friction = st.friction;
  fp.restitution = st.restitution;
  fp.fixed_nodes.assign(mesh.nodes.size(), 0);
  if (st.fixed == StructureFixed::base) {
    double base = INFINITY;
    for (const auto& x : mesh.nodes) base = std::min(base, x.z());
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) fp.fixed_nodes[i] = mesh.nodes[i].z() == base ? 1 : 0;
  }
  return std::make_unique<FdemSystem>(std::move(mesh), std::move(fp));
}

nlohmann::json structure_record(const FdemSystem& s) {
  const BlockMesh& m = s.mesh();
  long fixed = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) fixed += s.inverse_mass()[3 * i] == 0.0 ? 1 : 0;
  const DamageStatistics d = s.damage_statistics();
  return {{"mesh", m.source},
          {"blocks", m.blocks},
          {"nodes", m.nodes.size()},
          {"fixed_nodes", fixed},
          {"tetrahedra", m.tetrahedra.size()},
          {"cohesive_elements", m.interfaces.size()},
          {"outer_faces", m.outer_faces.size()},
          {"worst_aspect_ratio", worst_aspect_ratio(m)},
          {"mesh_volume", mesh_volume(m)},
          {"box_volume", m.box_volume},
          {"tetrahedra_step", s.tetrahedra_step()},
          {"eq32_step", s.eq32_step()},
          {"cohesive_step", s.cohesive_step()},
          {"contact_step", s.contact_step()},
          {"damaged_interfaces", d.damaged},
          {"failed_interfaces", d.failed},
          {"failed_area", d.failed_area},
          {"fracture_energy", d.fracture_energy},
          {"max_damage", d.max_damage}};
}

Model build_model(const Scene& scene) {
  Model m;
  if (scene.spring_mass) {
    m.kind = "spring_mass";
    const SpringMassParams& p = *scene.spring_mass;
    m.system = std::make_unique<SpringMass>(p.mass, p.stiffness);
    m.u0 = {p.initial_displacement};
    m.v0 = {p.initial_velocity};
  } else if (scene.bar) {
    m.kind = "bar";
    const BarParams& p = *scene.bar;
    LumpedBarParams bp{p.length, p.area, p.density, p.youngs_modulus, p.elements,
                       p.fixed_end == BarFixedEnd::left || p.fixed_end == BarFixedEnd::both,
                       p.fixed_end == BarFixedEnd::right || p.fixed_end == BarFixedEnd::both};
    auto bar = std::make_unique<LumpedBar>(bp);
    m.u0 = bar_initial_field(scene, *bar);
    m.v0.assign(bar->dof_count(), 0.0);
    m.system = std::move(bar);
  } else if (scene.structure) {
    m.kind = "structure";
    auto structure = build_structure(scene);
    m.u0.assign(structure->dof_count(), 0.0);
    m.v0.assign(structure->dof_count(), 0.0);
    m.system = std::move(structure);
  } else {
    SPHFDEM_FAIL(input, scene.file.string() << ": nothing to simulate");
  }
  m.stable_step = m.system->stable_step();
  if (scene.run.dt > 0.0) {
    SPHFDEM_REQUIRE(input, scene.run.allow_unstable_dt || scene.run.dt <= m.stable_step,
                    scene.where("run.dt") << "[run] dt = " << scene.run.dt << " s exceeds the stable-step estimate "
                                          << m.stable_step << " s (Eq. 32) of this " << m.kind
                                          << "; allowed: <= " << m.stable_step
                                          << " s, or 0 for automatic, or set allow_unstable_dt = true");
    m.dt = scene.run.dt;
  } else {
    m.dt = scene.run.dt_safety * m.stable_step;
  }
  const double n = std::ceil(scene.run.end_time / m.dt - 1e-9);
  SPHFDEM_REQUIRE(input, n <= static_cast<double>(scene.run.max_steps),
                  scene.where("run.end_time") << "[run] end_time = " << scene.run.end_time << " s needs " << n
                                              << " steps of " << m.dt << " s, more than [run] max_steps = "
                                              << scene.run.max_steps);
  m.steps = static_cast<long>(n);
  return m;
}

void print_scene(const Scene& scene, std::FILE* out) {
  std::fprintf(out, "# scene %s (every option, defaults filled in)\n", scene.file.string().c_str());
  for (const auto& [section, keys] : scene.echo.items()) {
    if (section == "overrides") {
      for (const auto& o : keys) std::fprintf(out, "# override: %s\n", o.get<std::string>().c_str());
      continue;
    }
    const bool list = keys.is_array();
    for (std::size_t i = 0; i < (list ? keys.size() : 1); ++i) {
      const auto& table = list ? keys[i] : keys;
      std::fprintf(out, list ? "[[%s]]\n" : "[%s]\n", section.c_str());
      for (const auto& [key, value] : table.items()) {
        std::fprintf(out, "  %s = %s\n", key.c_str(), value.dump().c_str());
      }
    }
  }
}

void finish_run(const Scene& scene, const std::string& model, bool snapshots, double stepping_s,
                const nlohmann::json& model_fields, const RunOptions& options, RunSummary& summary) {
  nlohmann::json outputs = {"series.csv"};
  if (snapshots) outputs.push_back("snapshots/snapshots.xdmf");
  summary.record = {{"program", program_info()},
                    {"scene_file", std::filesystem::absolute(scene.file).string()},
                    {"scene", scene.echo},
                    {"model", model},
                    {"status", summary.status},
                    {"message", summary.message},
                    {"threads", summary.threads},
                    {"steps", summary.steps},
                    {"time", summary.time},
                    {"wall_s", summary.wall_s},
                    {"stepping_s", stepping_s},
                    {"state_hash", summary.state_hash},
                    {"outputs", outputs}};
  for (const auto& [key, value] : model_fields.items()) summary.record[key] = value;
  write_json(options.out_dir / "run.json", summary.record);
  SPHFDEM_REQUIRE(instability, summary.status != "unstable", summary.message);
}

namespace {

// A structure alone (spring, bar or FDEM blocks): central difference at a fixed step, the last
// good state kept for an unstable run.
class StructureStepper final : public SceneStepper {
 public:
  StructureStepper(const Scene& scene, const Model& model, const RunOptions& options, const StateArchive* resume)
      : scene_(scene),
        model_(model),
        system_(*model.system),
        series_(options.out_dir / "series.csv", series_columns(system_), series_mark(resume)),
        integrator_(system_, model.u0, model.v0, model.dt),
        probe_(system_.probe_dof()),
        out_dir_(options.out_dir) {
    if (scene.output.snapshots) snapshots_ = std::make_unique<SnapshotWriter>(options.out_dir / "snapshots");
  }
  bool fixed_step() const override { return true; }
  long fixed_steps() const override { return model_.steps; }
  double first_step() override { return model_.dt; }
  double next_step() override { return model_.dt; }
  void advance(double, double, double) override {
    integrator_.save(last_good_);
    integrator_.step();
  }
  // The system's own check (e.g. an inverted element), then every displacement and
  // acceleration finite and every displacement within [run] displacement_limit.
  std::string health() override {
    const auto& u = integrator_.displacement();
    const auto& a = integrator_.acceleration();
    const double limit = scene_.run.displacement_limit;
    char b[640];
    const std::string own = system_.health();
    if (!own.empty()) {
      std::snprintf(b, sizeof b, "%s; dt = %.6g s against the stable-step estimate %.6g s", own.c_str(), model_.dt,
                    model_.stable_step);
      return b;
    }
    for (std::size_t i = 0; i < u.size(); ++i) {
      if (std::isfinite(u[i]) && std::isfinite(a[i]) && std::fabs(u[i]) <= limit) continue;
      std::snprintf(b, sizeof b,
                    "%s has displacement %.6g m and acceleration %.6g m/s^2 (limit %.6g m, [run] "
                    "displacement_limit); dt = %.6g s against the stable-step estimate %.6g s",
                    system_.dof_name(i).c_str(), u[i], a[i], limit, model_.dt, model_.stable_step);
      return b;
    }
    return {};
  }
  std::string keep_state_after_failure(long, double, long& kept_step, double& kept_time) override {
    failed_ = true;
    kept_step = last_good_.step;
    kept_time = static_cast<double>(last_good_.step) * model_.dt;
    write_snapshot(kept_step, kept_time, last_good_.u, integrator_.velocity(last_good_));
    return "last good state (step " + std::to_string(last_good_.step) + ") written";
  }
  void after_step(long, double) override {}
  void series_row(double t, double) override {
    const auto& u = integrator_.displacement();
    const std::vector<double> v = integrator_.velocity();
    const double kinetic = integrator_.kinetic_energy(), strain = system_.strain_energy(u);
    std::vector<double> row = {t, u[probe_], v[probe_], max_abs(u), kinetic, strain, kinetic + strain};
    for (double x : system_.extra_series_values(u)) row.push_back(x);
    series_.row(row);
  }
  void snapshot(long step, double t) override {
    write_snapshot(step, t, integrator_.displacement(), integrator_.velocity());
  }
  // The integrator, the system's history, the last good state (kept for a failure in the next
  // step), where the series and the snapshot indices stand.
  void save_state(StateArchive& a) override {
    integrator_.save_state(a, "integrator.");
    system_.save_state(a, "system.");
    a.put_integer("last_good.step", last_good_.step);
    a.put("last_good.u", std::span<const double>(last_good_.u));
    a.put("last_good.v_half", std::span<const double>(last_good_.v_half));
    a.put("last_good.a", std::span<const double>(last_good_.a));
    save_outputs(a);
  }
  void restore_state(const StateArchive& a) override {
    integrator_.restore_state(a, "integrator.");
    system_.restore_state(a, "system.");
    last_good_.step = static_cast<long>(a.integer("last_good.step"));
    last_good_.u = a.doubles("last_good.u");
    last_good_.v_half = a.doubles("last_good.v_half");
    last_good_.a = a.doubles("last_good.a");
    restore_outputs(a);
  }
  void commit_series() { series_.commit(); }
  bool writes_snapshots() const { return snapshots_ != nullptr; }
  // The state the run ends with (the last good one if it failed), its step count included.
  std::string state_hash() const {
    const std::vector<double>& u = failed_ ? last_good_.u : integrator_.displacement();
    const std::vector<double> v = failed_ ? integrator_.velocity(last_good_) : integrator_.velocity();
    const std::int64_t steps = failed_ ? last_good_.step : integrator_.step_index();
    StateHash hash;
    hash.add(u);
    hash.add(v);
    hash.add(std::span<const std::int64_t>(&steps, 1));
    return hash.hex();
  }

 private:
  void write_snapshot(long step, double t, const std::vector<double>& u, const std::vector<double>& v) {
    if (!snapshots_) return;
    snapshots_->write(step, t, system_.mesh_fields(u, v));
    for (auto& [name, mesh] : system_.extra_meshes(u, v)) {
      auto& writer = extra_snapshots_[name];
      if (!writer) writer = std::make_unique<SnapshotWriter>(out_dir_ / name);
      writer->write(step, t, mesh);
    }
  }
  void save_outputs(StateArchive& a) {
    save_series_mark(a, series_.mark());
    std::map<std::string, const SnapshotWriter*> writers;
    if (snapshots_) writers["snapshots"] = snapshots_.get();
    for (const auto& [name, w] : extra_snapshots_) writers[name] = w.get();
    save_snapshot_indices(a, writers);
  }
  void restore_outputs(const StateArchive& a) {
    resume_snapshot_writers(a, snapshots_.get(), extra_snapshots_, out_dir_);
  }
  const Scene& scene_;
  const Model& model_;
  MechanicalSystem& system_;
  CsvSeriesWriter series_;
  CentralDifference integrator_;
  std::size_t probe_;
  std::filesystem::path out_dir_;
  std::unique_ptr<SnapshotWriter> snapshots_;
  std::map<std::string, std::unique_ptr<SnapshotWriter>> extra_snapshots_;
  IntegratorState last_good_;
  bool failed_ = false;
};

}  // namespace

RunSummary run_scene(const Scene& scene, const RunOptions& run_options) {
  if (scene.sph) return run_sph_scene(scene, run_options);
  const auto t_start = std::chrono::steady_clock::now();
  // 0. A restart: its checkpoint, checked against the scene and the program before anything
  // is built; the run goes on in its own folder.
  RunOptions options = run_options;
  std::optional<RestartPoint> restart;
  if (!options.restart.empty()) {
    restart = find_restart(scene, options.restart);
    options.out_dir = restart->out_dir;
  }
  // 1. Build the model: every input error surfaces here, before anything is written.
  Model model = build_model(scene);
  if (options.dt_override > 0.0) {
    model.dt = options.dt_override;
    model.steps = static_cast<long>(std::ceil(scene.run.end_time / model.dt - 1e-9));
  }
  ThreadScope threads(options.threads >= 0 ? options.threads : static_cast<int>(scene.run.threads));

  // 2. Say what will be run.
  if (!options.quiet && options.log != nullptr) {
    print_scene(scene, options.log);
    if (const auto* fdem = dynamic_cast<const FdemSystem*>(model.system.get()))
      std::fprintf(options.log, "# structure: %s\n", structure_record(*fdem).dump().c_str());
    std::fprintf(options.log, "# model %s: %zu degrees of freedom, stable step %.6e s, dt %.6e s, %ld steps, %d threads\n",
                 model.kind.c_str(), model.system->dof_count(), model.stable_step, model.dt, model.steps,
                 threads.count());
  }
  if (restart && options.log != nullptr) print_restart(*restart, options.log);

  // 3. Outputs, and 4. the time loop (model/run_loop.hpp).
  std::filesystem::create_directories(options.out_dir);
  const StateArchive* resume = restart ? &restart->checkpoint.state : nullptr;
  StructureStepper stepper(scene, model, options, resume);
  Progress progress(scene.run.end_time, options.log, options.quiet);
  const LoopParams loop_params = loop_params_of(scene, options.out_dir, resume);
  const LoopResult loop = run_loop(stepper, loop_params, progress);
  stepper.commit_series();

  // 5. The record of the run. The hash covers the final (or last good) state exactly.
  RunSummary summary;
  summary.status = loop.unstable ? "unstable" : "completed";
  summary.message = loop.message;
  summary.steps = loop.steps;
  summary.time = static_cast<double>(loop.steps) * model.dt;
  summary.dt = model.dt;
  summary.stable_step = model.stable_step;
  summary.threads = threads.count();
  summary.state_hash = stepper.state_hash();
  summary.out_dir = options.out_dir;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  const MechanicalSystem& system = *model.system;
  nlohmann::json fields = {{"degrees_of_freedom", system.dof_count()},
                           {"dt", model.dt},
                           {"stable_step_estimate", model.stable_step}};
  if (const auto* fdem = dynamic_cast<const FdemSystem*>(&system)) {
    fields["structure"] = structure_record(*fdem);
    fields["element_steps_per_s"] =
        loop.stepping_s > 0.0
            ? static_cast<double>(fdem->mesh().tetrahedra.size() + fdem->mesh().interfaces.size()) *
                  static_cast<double>(loop.steps) / loop.stepping_s
            : 0.0;
  }
  add_checkpoint_record(restart ? &*restart : nullptr, loop, fields);
  finish_run(scene, model.kind, stepper.writes_snapshots(), loop.stepping_s, fields, options, summary);
  return summary;
}

}  // namespace sphfdem
