#include "harness/benchmark.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "harness/report.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "io/json_file.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

std::string num(double v) { return toml_number(v); }
std::string vec(double a, double b, double c) { return toml_vec3(a, b, c); }
std::string short_num(double v) {  // for prose: four significant digits
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// CaseDambreak at spacing dp: walls 4 dp thick around the tank, the column solid.
SceneOverrides dambreak(double dp, int steps) {
  const double t = 4.0 * dp;
  // About `steps` steps: dt = cfl h / c0 at rest, h = sqrt(3) dp.
  const double dt = 0.2 * std::sqrt(3.0) * dp / 34.3;
  return {"sph.dp=" + num(dp),
          "run.end_time=" + num(steps * dt),
          "output.snapshots=false",
          "output.snapshot_interval=0",
          "domain.min=" + vec(-t, -t, -t),
          "domain.max=" + vec(1.6 + t, 0.67 + t, 0.6),
          "wall_box.0.min=" + vec(-t, -t, -t),
          "wall_box.0.max=" + vec(1.6 + t, 0.67 + t, 0.0),
          "wall_box.1.min=" + vec(-t, -t, 0.0),
          "wall_box.1.max=" + vec(0.0, 0.67 + t, 0.4),
          "wall_box.2.min=" + vec(1.6, -t, 0.0),
          "wall_box.2.max=" + vec(1.6 + t, 0.67 + t, 0.4),
          "wall_box.3.max=" + vec(1.6, 0.0, 0.4),
          "wall_box.3.min=" + vec(0.0, -t, 0.0),
          "wall_box.4.max=" + vec(1.6, 0.67 + t, 0.4)};
}

int bench_dambreak(const BenchOptions& o) {
  const auto scene_file = o.root / "verification" / "benchmark_dambreak" / "dambreak.toml";
  const auto out = o.reports_dir / "benchmarks" / "dambreak";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  std::vector<double> sizes = {0.02, 0.0125, 0.0085};
  if (o.quick) sizes = {0.02};
  const int steps = 100;
  nlohmann::json rows = nlohmann::json::array();
  std::vector<std::vector<double>> table;
  for (double dp : sizes) {
    const Scene scene = read_scene(scene_file, SceneUse::run, dambreak(dp, steps));
    std::vector<double> rate_by_threads;
    for (int threads : {1, 2}) {
      std::vector<double> fluid_rate, all_rate, pair_rate;
      long fluid = 0, walls = 0, nsteps = 0;
      for (int rep = 0; rep < o.repeats; ++rep) {
        RunOptions ro;
        ro.quiet = true;
        ro.threads = threads;
        ro.out_dir = out / "run";
        const RunSummary s = run_scene(scene, ro);
        const double t = s.record["stepping_s"].get<double>();
        fluid = s.record["fluid_particles"].get<long>();
        walls = s.record["wall_particles"].get<long>();
        nsteps = s.steps;
        fluid_rate.push_back(static_cast<double>(fluid) * nsteps / t);
        all_rate.push_back(static_cast<double>(fluid + walls) * nsteps / t);
        pair_rate.push_back(static_cast<double>(s.record["neighbour_pairs"].get<long long>()) / t);
      }
      const double fr = median(fluid_rate);
      rate_by_threads.push_back(fr);
      rows.push_back({{"dp", dp}, {"threads", threads}, {"fluid_particles", fluid}, {"wall_particles", walls},
                      {"steps", nsteps}, {"repeats", o.repeats},
                      {"fluid_particle_steps_per_s", fr}, {"particle_steps_per_s", median(all_rate)},
                      {"neighbour_pairs_per_s", median(pair_rate)}, {"fluid_rate_runs", fluid_rate}});
      std::fprintf(stderr, "[bench] dambreak dp %.4g m, %ld fluid + %ld wall particles, %d thread(s): %.3g fluid particle-steps/s\n",
                   dp, fluid, walls, threads, fr);
    }
    table.push_back({dp, static_cast<double>(rows.back()["fluid_particles"].get<long>()), rate_by_threads[0],
                     rate_by_threads[1]});
  }
  std::filesystem::remove_all(out / "run");
  write_csv(out / "throughput.csv", {"dp [m]", "fluid_particles", "rate_1_thread", "rate_2_threads"}, table);
  Plot plot;
  plot.file = "throughput.png";
  plot.title = "dam break: fluid particle-steps per second (median of " + std::to_string(o.repeats) + " runs)";
  plot.xlabel = "fluid particles";
  plot.ylabel = "fluid particle-steps / s";
  plot.logx = true;
  plot.extra = {"set yrange [0:*]"};
  plot.series = {{"throughput.csv", "fluid_particles", "rate_1_thread", "sphfdem, 1 thread", "linespoints pt 6"},
                 {"throughput.csv", "fluid_particles", "rate_2_threads", "sphfdem, 2 threads", "linespoints pt 2"}};
  const std::string problem = render_plot(out, plot);
  if (!problem.empty()) std::fprintf(stderr, "[bench] %s\n", problem.c_str());
  // Cost per fluid particle-step, smallest to largest size, and the thread speed-up at the largest.
  const double cost_growth = table.front()[2] / table.back()[2];
  const double speedup = table.back()[3] / table.back()[2];
  write_json(out / "result.json",
             {{"benchmark", "dambreak"},
              {"program", program_info()},
              {"cores", omp_get_num_procs()},
              {"description", "DualSPHysics CaseDambreak geometry and physics, 100 steps from rest"},
              {"runs", rows},
              {"cost_per_particle_step_largest_over_smallest", cost_growth},
              {"speedup_2_threads_largest", speedup}});
  return 0;
}

// The CFL factor from 0.1 to 1.0 on the dam break (coarse, dp = 0.03 m, to 0.6 s: the surge
// has hit the column and the far wall): which factors stay stable to the end?
int bench_cfl_sweep(const BenchOptions& o) {
  const auto scene_file = o.root / "verification" / "benchmark_dambreak" / "dambreak.toml";
  const auto out = o.reports_dir / "benchmarks" / "cfl_sweep";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const double dp = 0.03, end = o.quick ? 0.1 : 0.6;
  nlohmann::json runs = nlohmann::json::array();
  std::vector<std::vector<double>> table;
  double largest_stable = 0.0;
  bool all_below_stable = true;
  for (int k = 1; k <= 10; ++k) {
    const double cfl = 0.1 * k;
    SceneOverrides ov = dambreak(dp, 1);
    ov.push_back("run.end_time=" + num(end));
    ov.push_back("sph.cfl=" + num(cfl));
    const Scene scene = read_scene(scene_file, SceneUse::run, ov);
    RunOptions ro;
    ro.quiet = true;
    ro.threads = 0;
    ro.out_dir = out / "run";
    std::string status = "stable", message;
    double reached = end, wall = 0.0;
    long steps = 0;
    try {
      const RunSummary s = run_scene(scene, ro);
      wall = s.wall_s, steps = s.steps;
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::instability) throw;
      status = "unstable";
      message = e.what();
      const auto rec = read_json(ro.out_dir / "run.json");
      reached = rec.value("time", 0.0), wall = rec.value("wall_s", 0.0), steps = rec.value("steps", 0L);
    }
    if (status == "stable" && all_below_stable) largest_stable = cfl;
    if (status != "stable") all_below_stable = false;
    runs.push_back({{"cfl", cfl}, {"status", status}, {"time_reached", reached}, {"steps", steps}, {"wall_s", wall},
                    {"message", message}});
    table.push_back({cfl, reached, status == "stable" ? 1.0 : 0.0, wall});
    std::fprintf(stderr, "[bench] cfl %.1f: %s to t = %.4g s (%ld steps, %.1f s)\n", cfl, status.c_str(), reached,
                 steps, wall);
  }
  std::filesystem::remove_all(out / "run");
  write_csv(out / "sweep.csv", {"cfl", "time_reached [s]", "stable", "wall [s]"}, table);
  const double default_cfl = 0.2;
  write_json(out / "result.json", {{"benchmark", "cfl_sweep"},
                                   {"program", program_info()},
                                   {"description", "dam break, dp = 0.03 m, to " + num(end) + " s, CFL 0.1 to 1.0"},
                                   {"runs", runs},
                                   {"largest_stable_cfl", largest_stable},
                                   {"default_cfl", default_cfl},
                                   {"default_margin", largest_stable / default_cfl}});
  return 0;
}

// The paper's check dam (verification/fdem_dam/dam_gravity.toml) under gravity: element-steps
// per second (tetrahedra + interface elements) on 1 and 2 threads, at the paper's block size and
// a finer one, so that the cost per element-step can be compared across sizes.
int bench_fdem_dam(const BenchOptions& o) {
  const auto scene_file = o.root / "verification" / "fdem_dam" / "dam_gravity.toml";
  const auto out = o.reports_dir / "benchmarks" / "fdem_dam";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  std::vector<double> sizes = {2.5, 1.6};
  if (o.quick) sizes = {2.5};
  const int steps = 300;
  nlohmann::json rows = nlohmann::json::array();
  std::vector<std::vector<double>> table;
  for (double size : sizes) {
    std::vector<double> rate_by_threads;
    long elements = 0;
    for (int threads : {1, 2}) {
      std::vector<double> rate;
      long tets = 0, cohesive = 0, nsteps = 0, blocks = 0;
      double dt = 0.0;
      for (int rep = 0; rep < o.repeats; ++rep) {
        // About `steps` steps: a first run's dt fixes the end time (the mesh does not change).
        Scene scene = read_scene(scene_file, SceneUse::run,
                                 {"structure.block_size=" + num(size), "output.snapshots=false",
                                  "output.snapshot_interval=0", "output.series_interval=0", "run.end_time=1e-5"});
        const Model probe = build_model(scene);
        scene = read_scene(scene_file, SceneUse::run,
                           {"structure.block_size=" + num(size), "output.snapshots=false", "output.snapshot_interval=0",
                            "output.series_interval=" + num(steps * probe.dt), "run.end_time=" + num(steps * probe.dt)});
        RunOptions ro;
        ro.quiet = true;
        ro.threads = threads;
        ro.out_dir = out / "run";
        const RunSummary s = run_scene(scene, ro);
        const auto& st = s.record["structure"];
        tets = st["tetrahedra"].get<long>();
        cohesive = st["cohesive_elements"].get<long>();
        blocks = st["blocks"].get<long>();
        nsteps = s.steps;
        dt = s.dt;
        rate.push_back(s.record["element_steps_per_s"].get<double>());
      }
      elements = tets + cohesive;
      const double r = median(rate);
      rate_by_threads.push_back(r);
      rows.push_back({{"block_size", size}, {"threads", threads}, {"blocks", blocks}, {"tetrahedra", tets},
                      {"cohesive_elements", cohesive}, {"steps", nsteps}, {"dt", dt}, {"repeats", o.repeats},
                      {"element_steps_per_s", r}, {"rate_runs", rate}});
      std::fprintf(stderr, "[bench] fdem_dam block %.3g m, %ld tetrahedra + %ld interfaces, %d thread(s): %.3g element-steps/s\n",
                   size, tets, cohesive, threads, r);
    }
    table.push_back({size, static_cast<double>(elements), rate_by_threads[0], rate_by_threads[1]});
  }
  std::filesystem::remove_all(out / "run");
  write_csv(out / "throughput.csv", {"block_size [m]", "elements", "rate_1_thread", "rate_2_threads"}, table);
  write_json(out / "result.json",
             {{"benchmark", "fdem_dam"},
              {"program", program_info()},
              {"cores", omp_get_num_procs()},
              {"description", "the paper's 150 x 20 x 4 m check dam of Voronoi blocks under gravity, " +
                                  std::to_string(steps) + " steps, intact (contact pass skipped)"},
              {"runs", rows},
              {"cost_per_element_step_largest_over_smallest", table.front()[2] / table.back()[2]},
              {"speedup_2_threads_largest", table.back()[3] / table.back()[2]}});
  return 0;
}

// The G62 flow at the paper's 0.6 m (verification/g62_fan/g62.toml): a window of the first 20 s
// of flow (5 s with --quick), its wall time per simulated second and cost per particle-step, and
// the wall time of the whole 240 s run projected from them: the particles in the domain follow
// the hydrograph exactly (N(t) = V(t) / dp^3, all of it after 120 s), the step stays the
// window's mean (the acoustic limit, c0 = 320 m/s, dominates the flow's speed), and the cost per
// particle-step stays the window's (the dam break's cost per particle-step is flat to within 15 %
// from 10k to 128k particles, benchmark dambreak). A window at the hydrograph's peak would need
// the first 60 s simulated first (hours; there is no restart yet).
int bench_g62_window(const BenchOptions& o) {
  const auto scene_file = o.root / "verification" / "g62_fan" / "g62.toml";
  const auto out = o.reports_dir / "benchmarks" / "g62_window";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const Scene base = read_scene(scene_file);
  const double dp = 0.6, window = o.quick ? 5.0 : 20.0;
  const MaterialParams& m = *base.material;
  const double stiffness = 10.0 * m.reference_density * m.sound_speed * m.sound_speed * dp;  // as g62_fan
  const Scene scene = read_scene(scene_file, SceneUse::run,
                                 {"sph.dp=" + num(dp), "terrain.stiffness=" + num(stiffness), "run.end_time=" + num(window),
                                  "output.snapshots=false", "output.snapshot_interval=0"});
  RunOptions ro;
  ro.quiet = true;
  ro.threads = 0;
  ro.out_dir = out / "run";
  const RunSummary s = run_scene(scene, ro);
  const double stepping = s.record["stepping_s"].get<double>();
  // Particle-steps of the window from the series rows (1 s apart): N at a row times the steps of
  // the second before it, at the window's mean step (a row's own dt is the step cut short to
  // land on the row's time).
  const CsvTable series = read_csv(ro.out_dir / "series.csv");
  const auto time = series.values("time [s]"), fluid = series.values("fluid_particles");
  const double dt = window / static_cast<double>(s.steps);
  double particle_steps = 0.0;
  for (std::size_t k = 1; k < time.size(); ++k) particle_steps += fluid[k] * (time[k] - time[k - 1]) / dt;
  const double cost = stepping / particle_steps;  // s per particle-step
  // The whole run: sum over steps of N(t) = (1/dt) * integral of N over 0..end.
  const InflowParams& f = base.inflows.at(0);
  const double volume = f.triangular_volume, duration = f.triangular_duration, peak = f.triangular_peak_time;
  const double end = base.run.end_time;
  auto released = [&](double t) {  // V(t) of the triangular hydrograph
    if (t <= 0.0) return 0.0;
    if (t >= duration) return volume;
    const double qp = 2.0 * volume / duration;
    if (t <= peak) return 0.5 * qp * t * t / peak;
    const double r = duration - t;
    return volume - 0.5 * qp * r * r / (duration - peak);
  };
  double integral = 0.0;  // particle-seconds
  const int n = 24000;
  for (int k = 0; k < n; ++k) integral += released((k + 0.5) * end / n) / (dp * dp * dp) * end / n;
  const double projected = cost * integral / dt;
  const double per_second = s.wall_s / window;
  std::filesystem::remove_all(out / "run");
  write_json(out / "result.json",
             {{"benchmark", "g62_window"},
              {"program", program_info()},
              {"cores", omp_get_num_procs()},
              {"threads", s.threads},
              {"description", "the G62 flow at dp = 0.6 m, the first " + num(window) + " s, projected to the " +
                                  num(end) + " s run"},
              {"window_s", window},
              {"wall_s", s.wall_s},
              {"steps", s.steps},
              {"mean_dt", dt},
              {"particles_at_end_of_window", s.record["fluid_particles"].get<long>()},
              {"wall_per_simulated_second", per_second},
              {"cost_per_particle_step_s", cost},
              {"particle_steps_window", particle_steps},
              {"projected_particle_steps", integral / dt},
              {"projected_wall_s", projected},
              {"projected_wall_h", projected / 3600.0},
              {"target_h", 4.0}});
  std::fprintf(stderr,
               "[bench] g62 dp 0.6 m: %.0f s of flow in %.0f s on %d threads (%.1f s per simulated s, %ld particles at "
               "the end); %.3g s per particle-step; the %.0f s run projected at %.2f h\n",
               window, s.wall_s, s.threads, per_second, s.record["fluid_particles"].get<long>(), cost, end,
               projected / 3600.0);
  return 0;
}

// Sleeping deposits ([sph] sleep_speed, issue 16 item 4): what they save on a settling case and
// how far the deposit moves. The case is tests/data/sleeping_slump.toml at dp = 1/60 m (1728
// particles): a Bingham column slumps and comes to rest by about 0.5 s, a jet strikes the
// deposit from 0.6 to 0.75 s and it settles again by 1.2 s. The awake and the sleeping run
// alternate, `repeats` times each; the deposit (the largest distance of a particle's edge from
// the column's axis, and its top) is compared with the awake run's, against one dp.
int bench_sleeping(const BenchOptions& o) {
  const auto scene_file = o.root / "tests" / "data" / "sleeping_slump.toml";
  const auto out = o.reports_dir / "benchmarks" / "sleeping";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const double dp = o.quick ? 0.025 : 1.0 / 60.0;
  const double sleep_speed = read_scene(scene_file).sph->sleep_speed;
  struct Measured {
    std::vector<double> stepping;
    double radius = 0.0, top = 0.0, imbalance = 0.0, scale = 0.0, asleep_fraction = 0.0;
    long steps = 0, particles = 0;
    std::string hash;
  };
  Measured awake, sleeping;
  for (int rep = 0; rep < o.repeats; ++rep) {
    for (Measured* m : {&awake, &sleeping}) {
      const bool on = m == &sleeping;
      const Scene scene = read_scene(scene_file, SceneUse::run,
                                     {"sph.dp=" + num(dp), "sph.sleep_speed=" + num(on ? sleep_speed : 0.0)});
      RunOptions ro;
      ro.quiet = true;
      ro.threads = 0;
      ro.out_dir = out / (on ? "sleeping" : "awake");
      const RunSummary s = run_scene(scene, ro);
      m->stepping.push_back(s.record["stepping_s"].get<double>());
      m->steps = s.steps, m->hash = s.state_hash, m->particles = s.record["fluid_particles"].get<long>();
      if (rep > 0) continue;
      std::vector<std::filesystem::path> snaps;
      for (const auto& e : std::filesystem::directory_iterator(ro.out_dir / "snapshots"))
        if (e.path().extension() == ".h5") snaps.push_back(e.path());
      std::sort(snaps.begin(), snaps.end());
      const std::vector<double> x = read_hdf5_dataset(snaps.back(), "/nodes/position").values;
      const std::vector<double> wall = read_hdf5_dataset(snaps.back(), "/nodes/wall").values;
      for (std::size_t i = 0; i < wall.size(); ++i) {
        if (wall[i] != 0.0) continue;
        m->radius = std::max(m->radius, std::hypot(x[3 * i], x[3 * i + 1]) + 0.5 * dp);
        m->top = std::max(m->top, x[3 * i + 2] + 0.5 * dp);
      }
      const CsvTable t = read_csv(ro.out_dir / "series.csv");
      m->imbalance = t.values("energy_imbalance [J]").back();
      m->scale = t.values("energy_scale [J]").back();
      if (on) {  // the particle-rows asleep over all particle-rows
        const auto a = t.values("sleeping_particles"), n = t.values("fluid_particles");
        double sa = 0.0, sn = 0.0;
        for (std::size_t k = 0; k < a.size(); ++k) sa += a[k], sn += n[k];
        m->asleep_fraction = sn > 0.0 ? sa / sn : 0.0;
      }
    }
  }
  std::filesystem::remove_all(out / "awake");
  std::filesystem::remove_all(out / "sleeping");
  const double ta = median(awake.stepping), ts = median(sleeping.stepping);
  write_json(out / "result.json",
             {{"benchmark", "sleeping"},
              {"program", program_info()},
              {"cores", omp_get_num_procs()},
              {"threads", omp_get_max_threads()},
              {"description", "a Bingham slump that settles, is struck by a jet and settles again "
                              "(tests/data/sleeping_slump.toml at dp = " + short_num(dp) + " m), awake and with sleep_speed = " +
                              short_num(sleep_speed) + " m/s, run alternately"},
              {"dp", dp},
              {"sleep_speed", sleep_speed},
              {"repeats", o.repeats},
              {"particles", sleeping.particles},
              {"steps_awake", awake.steps},
              {"steps_sleeping", sleeping.steps},
              {"stepping_s_awake", ta},
              {"stepping_s_sleeping", ts},
              {"stepping_runs_awake", awake.stepping},
              {"stepping_runs_sleeping", sleeping.stepping},
              {"speedup", ta / ts},
              {"asleep_fraction_of_particle_rows", sleeping.asleep_fraction},
              {"radius_awake", awake.radius},
              {"radius_sleeping", sleeping.radius},
              {"top_awake", awake.top},
              {"top_sleeping", sleeping.top},
              {"radius_difference_over_dp", std::fabs(sleeping.radius - awake.radius) / dp},
              {"top_difference_over_dp", std::fabs(sleeping.top - awake.top) / dp},
              {"energy_imbalance_over_scale_awake", std::fabs(awake.imbalance) / awake.scale},
              {"energy_imbalance_over_scale_sleeping", std::fabs(sleeping.imbalance) / sleeping.scale}});
  std::fprintf(stderr,
               "[bench] sleeping: %ld particles, awake %.2f s, sleeping %.2f s (x%.2f; %.0f %% of particle-rows asleep); "
               "deposit radius %.4f / %.4f m, top %.4f / %.4f m (dp %.4f m)\n",
               sleeping.particles, ta, ts, ta / ts, 100.0 * sleeping.asleep_fraction, awake.radius, sleeping.radius,
               awake.top, sleeping.top, dp);
  return 0;
}

}  // namespace

int run_benchmarks(const std::vector<std::string>& names, const BenchOptions& options) {
  const std::vector<std::string> known = {"dambreak", "cfl_sweep", "fdem_dam", "sleeping", "g62_window"};
  const std::vector<std::string> selected = names.empty() ? known : names;
  for (const auto& n : selected) {
    SPHFDEM_REQUIRE(input, std::find(known.begin(), known.end(), n) != known.end(),
                    "unknown benchmark \"" << n << "\"; known: dambreak, cfl_sweep, fdem_dam, sleeping, g62_window");
    if (n == "dambreak") bench_dambreak(options);
    if (n == "cfl_sweep") bench_cfl_sweep(options);
    if (n == "fdem_dam") bench_fdem_dam(options);
    if (n == "sleeping") bench_sleeping(options);
    if (n == "g62_window") bench_g62_window(options);
  }
  return 0;
}

}  // namespace sphfdem::verification
