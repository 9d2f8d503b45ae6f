// moriguchi_flume: dry sand released down a 45-degree flume onto a rigid measuring plate
// (Moriguchi et al. 2009, Acta Geotechnica 4:57-71), as modelled by Bao et al. 2023 (Section
// 3.3, Fig. 8-9): the Bingham flow with a friction-angle yield stress, penalty contact with
// Coulomb friction on the flume (Eq. 8-9). Gates, at the paper's 2880 particles: the peak
// impact force inside the five experimental peaks' range, and the onset of the impact in the
// experiment's window. Reported: the same at a finer resolution with its cost, and the peak's
// sensitivity to the penalty stiffness k_p; the extended part (verify --extended) adds a third
// resolution (19 min of the main job's budget). See README.md.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "io/csv_series.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

// The experiment (Moriguchi et al. 2009 via Bao et al. 2023, Section 3.3).
constexpr double peak_low = 168.9, peak_high = 212.7;  // N: the five tests' peaks
// The onset window has no measured spread behind it: the paper gives the experiment's onset as
// "0.75 s" and its own SPH-FEM's as 0.8 s (Section 3.3), with no uncertainty. The window spans
// both, each widened by 0.05 s as an allowance for reading them (README.md). The onset is
// sampled every 5 ms (the series interval), so it is known to that step.
constexpr double onset_low = 0.70, onset_high = 0.85;  // s
constexpr double paper_peak = 234.0, paper_time = 0.8; // N, s: the paper's SPH-FEM
constexpr double plateau = 192.0;                      // N: the experiment's mean plateau
// Measurement: the force is averaged over 0.05 s (a load cell's response; the raw penalty
// force of a few hundred particles rattles), and the onset is the first time the raw force
// exceeds 5 % of the plateau.
constexpr double smoothing_window = 0.05;              // s
constexpr double onset_threshold = 0.05 * plateau;     // N

struct FlumeRun {
  std::string label;
  double dp = 0.0, kp_factor = 1.0, peak = 0.0, peak_time = 0.0, raw_peak = 0.0, onset = NAN, late = 0.0;
  double imbalance = 0.0, moved = 0.0, wall_s = 0.0;
  long particles = 0, steps = 0;
  std::string hash;
  int threads = 0;
  std::vector<double> time, force, smooth;
};

FlumeRun run_flume(const CaseContext& ctx, const Scene& base, double dp, double kp_factor, const std::string& label) {
  SceneOverrides o = {"sph.dp=" + toml_number(dp)};
  // k_p: the default rule 100 rho0 c0^2 dp, times the factor, on every surface of the flume.
  const double rho0 = base.material->reference_density, c0 = base.material->sound_speed;
  if (kp_factor != 1.0)
    for (std::size_t k = 0; k < base.surfaces.size(); ++k)
      o.push_back("surface." + std::to_string(k) + ".stiffness=" + toml_number(kp_factor * 100.0 * rho0 * c0 * c0 * dp));
  const Scene scene = read_scene(ctx.case_dir / "flume.toml", SceneUse::run, o);
  const RunOptions opt = case_run_options(ctx, ctx.report_dir / "runs" / label);
  const RunSummary run = run_scene(scene, opt);
  FlumeRun f;
  f.label = label, f.dp = dp, f.kp_factor = kp_factor, f.wall_s = run.wall_s, f.steps = run.steps;
  f.hash = run.state_hash, f.threads = run.threads;
  f.particles = run.record["fluid_particles"].get<long>();
  const CsvTable s = read_csv(opt.out_dir / "series.csv");
  f.time = s.values("time [s]"), f.force = s.values("force_plate_x [N]");
  const auto imbalance = s.values("energy_imbalance [J]"), scale = s.values("energy_scale [J]");
  for (double v : imbalance) f.imbalance = std::max(f.imbalance, std::fabs(v));
  f.moved = scale.back();
  // Centred moving average over the window (rows are evenly spaced by the series interval).
  const std::size_t n = f.time.size();
  const double dt = n > 1 ? f.time[1] - f.time[0] : 1.0;
  const long half = std::max(0L, static_cast<long>(std::lround(0.5 * smoothing_window / dt)));
  f.smooth.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const long a = std::max(0L, static_cast<long>(i) - half), b = std::min(static_cast<long>(n) - 1, static_cast<long>(i) + half);
    double sum = 0.0;
    for (long k = a; k <= b; ++k) sum += f.force[k];
    f.smooth[i] = sum / static_cast<double>(b - a + 1);
  }
  double late_sum = 0.0, late_n = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(f.onset) && f.force[i] > onset_threshold) f.onset = f.time[i];
    if (f.smooth[i] > f.peak) f.peak = f.smooth[i], f.peak_time = f.time[i];
    f.raw_peak = std::max(f.raw_peak, f.force[i]);
    if (f.time[i] >= f.time.back() - 0.2) late_sum += f.force[i], late_n += 1.0;
  }
  f.late = late_n > 0.0 ? late_sum / late_n : 0.0;
  return f;
}

}  // namespace

CaseResult run_moriguchi_flume(const CaseContext& ctx) {
  CaseResult r;
  r.description = "sand down a 45-degree flume onto a rigid plate: peak impact force and onset against the experiment";
  const Scene base = read_scene(ctx.case_dir / "flume.toml");
  const double dp0 = base.sph->dp;
  std::vector<FlumeRun> runs;
  std::vector<double> resolutions = {dp0, 0.02};
  if (ctx.extended) resolutions.push_back(1.0 / 60.0);
  for (double dp : resolutions) {
    char label[32];
    std::snprintf(label, sizeof label, "dp%.4g", dp);
    runs.push_back(run_flume(ctx, base, dp, 1.0, label));
  }
  std::vector<FlumeRun> kp;
  for (double factor : {0.3, 3.0}) {
    char label[32];
    std::snprintf(label, sizeof label, "dp%.4g_kp%g", dp0, factor);
    kp.push_back(run_flume(ctx, base, dp0, factor, label));
  }
  const FlumeRun& paper = runs.front();

  r.metrics.push_back({"peak_impact_force", paper.peak, peak_low, peak_high, 0.0, "range", "N", "experiment",
                       "2880 particles: largest 0.05 s mean of the plate's normal force, against the five "
                       "experimental peaks (Moriguchi et al. 2009; the paper's SPH-FEM gave 234 N)"});
  r.metrics.push_back({"impact_onset", paper.onset, onset_low, onset_high, 0.0, "range", "s", "experiment",
                       "2880 particles: first time the plate's force exceeds 5 % of the 192 N plateau (experiment "
                       "about 0.75 s)"});

  // The force histories, smoothed, with the experiment's band, onset and the paper's value.
  std::vector<std::vector<double>> rows;
  std::size_t n = paper.time.size();
  for (const auto* v : {&runs, &kp})
    for (const FlumeRun& f : *v) n = std::min(n, f.time.size());
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> row = {paper.time[i]};
    for (const FlumeRun& f : runs) row.push_back(f.smooth[i]);
    for (const FlumeRun& f : kp) row.push_back(f.smooth[i]);
    row.push_back(paper.force[i]);
    rows.push_back(std::move(row));
  }
  std::vector<std::string> columns = {"time_s", "dp0025_N", "dp002_N"};
  if (ctx.extended) columns.push_back("dp00167_N");
  for (const char* c : {"kp03_N", "kp3_N", "dp0025_raw_N"}) columns.push_back(c);
  write_csv(ctx.report_dir / "force.csv", columns, rows);
  std::vector<std::vector<double>> cost;
  for (const FlumeRun& f : runs) cost.push_back({f.dp, static_cast<double>(f.particles), f.wall_s, f.peak, f.onset});
  write_csv(ctx.report_dir / "convergence.csv", {"dp_m", "particles", "wall_s", "peak_N", "onset_s"}, cost);
  char band[256];
  Plot force;
  force.file = "impact_force.png";
  force.title = "impact force on the measuring plate (0.05 s means)";
  force.xlabel = "time [s]";
  force.ylabel = "force [N]";
  force.series = {{"force.csv", "time_s", "dp0025_N", "2880 particles (dp = 0.025 m)", "lines"},
                  {"force.csv", "time_s", "dp002_N", "dp = 0.02 m", "lines"}};
  if (ctx.extended) force.series.push_back({"force.csv", "time_s", "dp00167_N", "dp = 0.0167 m", "lines"});
  std::snprintf(band, sizeof band,
                "set object 1 rect from graph 0, first %g to graph 1, first %g fc rgb '#dddddd' fs solid 0.5 behind",
                peak_low, peak_high);
  force.extra = {band};
  std::snprintf(band, sizeof band, "set object 2 rect from first %g, graph 0 to first %g, graph 1 fc rgb '#ddeeff' fs solid 0.5 behind",
                onset_low, onset_high);
  force.extra.push_back(band);
  std::snprintf(band, sizeof band, "set label 1 'paper SPH-FEM %g N' at first %g, first %g point pt 7", paper_peak,
                paper_time, paper_peak);
  force.extra.push_back(band);
  std::snprintf(band, sizeof band, "set label 2 'experiment: peaks %g-%g N, onset about 0.75 s' at graph 0.02, graph 0.95",
                peak_low, peak_high);
  force.extra.push_back(band);
  r.plots.push_back(force);
  Plot sens;
  sens.file = "penalty_sensitivity.png";
  sens.title = "impact force against the penalty stiffness k_p (2880 particles)";
  sens.xlabel = "time [s]";
  sens.ylabel = "force [N]";
  sens.series = {{"force.csv", "time_s", "kp03_N", "0.3 x 100 rho0 c0^2 dp", "lines"},
                 {"force.csv", "time_s", "dp0025_N", "100 rho0 c0^2 dp (default)", "lines"},
                 {"force.csv", "time_s", "kp3_N", "3 x 100 rho0 c0^2 dp", "lines"}};
  sens.extra = {force.extra[0]};
  r.plots.push_back(sens);

  char note[512];
  for (const auto* v : {&runs, &kp})
    for (const FlumeRun& f : *v) {
      std::snprintf(note, sizeof note,
                    "dp = %.4g m, k_p x %g: %ld particles, %ld steps, %.1f s; peak %.1f N at %.3f s (raw %.1f N), "
                    "onset %.3f s, force over the last 0.2 s %.1f N, budget imbalance %.3g J of %.4g J moved (%.2f %%)",
                    f.dp, f.kp_factor, f.particles, f.steps, f.wall_s, f.peak, f.peak_time, f.raw_peak, f.onset, f.late,
                    f.imbalance, f.moved, 100.0 * f.imbalance / f.moved);
      r.notes.push_back(note);
    }
  if (!ctx.extended)
    r.notes.push_back("the third resolution (dp = 0.0167 m, 9720 particles, about 19 min) is the extended part of "
                      "this case: sphfdem verify moriguchi_flume --extended");
  // Regression: every run's measured numbers at 1e-9, so that a change of the flow shows even
  // while the gates fail (or pass) either way; the extended run's in a series of its own.
  std::vector<std::vector<double>> keys, extended_keys;
  for (const auto* v : {&runs, &kp})
    for (const FlumeRun& f : *v)
      (v == &runs && f.dp < 0.02 ? extended_keys : keys)
          .push_back({f.dp, f.kp_factor, static_cast<double>(f.steps), f.peak, f.peak_time, f.raw_peak, f.onset,
                      f.late, f.imbalance, f.moved});
  const std::vector<std::string> key_columns = {"dp [m]", "kp_factor [1]", "steps [1]", "peak [N]",
                                                "peak_time [s]", "raw_peak [N]", "onset [s]", "late_force [N]",
                                                "max_imbalance [J]", "energy_scale [J]"};
  write_csv(ctx.report_dir / "regression" / "flume_runs.csv", key_columns, keys);
  r.regression.push_back({"flume_runs", 1e-9, 1e-12});
  if (!extended_keys.empty()) {
    write_csv(ctx.report_dir / "regression" / "flume_runs_extended.csv", key_columns, extended_keys);
    r.regression.push_back({"flume_runs_extended", 1e-9, 1e-12});
  }
  r.state_hash = paper.hash;
  r.steps = paper.steps;
  r.threads = paper.threads;
  r.particles = paper.particles;
  return r;
}

}  // namespace sphfdem::verification
