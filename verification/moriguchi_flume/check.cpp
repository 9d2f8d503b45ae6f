// moriguchi_flume: dry sand released down a 45-degree flume onto a rigid measuring plate
// (Moriguchi et al. 2009, Acta Geotechnica 4:57-71), run with two materials:
//  - the granular row (flume_granular.toml): the Drucker-Prager soil of Bui et al. 2008
//    (issue 17), gated on the experiment: the peak impact force inside the five tests' range and
//    the onset of the impact in the experiment's window; its sensitivity to the friction angle
//    (+-3 deg) and to the bed's and side walls' friction (+-0.1) is reported;
//  - the Bingham row (flume.toml): the paper's own model (Bao et al. 2023, Section 3.3, Eq. 21
//    with a friction-angle yield stress), gated only on what the paper shows, its 234 N peak.
// Both at the paper's 2880 particles, with penalty contact and Coulomb friction on the flume
// (Eq. 8-9). The static load at rest is decomposed over the plate, the bed, the side walls and
// the back wall, beside a rigid block's and Rankine's estimates. The extended part (verify
// --extended) adds the granular row's sensitivities, the finer resolutions of both rows and the
// Bingham run's penalty-stiffness sensitivity.
// See README.md.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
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
constexpr double paper_tolerance = 0.25;               // issue 17: the Bingham row within 25 % of it
constexpr double plateau = 192.0;                      // N: the experiment's mean plateau
constexpr double slope = 45.0 * M_PI / 180.0;          // the flume's inclination
// Measurement: the force is averaged over 0.05 s (a load cell's response; the raw penalty
// force of a few hundred particles rattles), as the change of the plate's impulse over the
// window divided by its length: the series samples the force every 5 ms, and a particle's blow
// lasts a few steps, so a mean of the samples counted a lone blow caught by a sample at 5 ms's
// worth (one particle at 0.690 s made a 236 N "mean") and missed the others. The onset is the
// first time that mean exceeds 5 % of the plateau. The static load is each surface's mean over
// the run's last 0.2 s, from its impulse in the same way.
constexpr double smoothing_window = 0.05;              // s
constexpr double onset_threshold = 0.05 * plateau;     // N
constexpr double late_window = 0.2;                    // s

// The flume's surfaces, as named in both scenes, and the plate's face (x).
const std::vector<std::string> surface_names = {"plate", "bed", "side_left", "side_right", "back"};
constexpr double plate_x = 2.3;  // m

struct FlumeRun {
  std::string label, material;
  double dp = 0.0, kp_factor = 1.0, phi = 0.0, bed_mu = 0.0, side_mu = 0.0;
  double peak = 0.0, peak_time = 0.0, raw_peak = 0.0, onset = NAN, late = 0.0;
  double imbalance = 0.0, moved = 0.0, wall_s = 0.0, cost_ns = 0.0;
  double mass = 0.0, height_at_plate = 0.0, max_speed_end = 0.0;
  double held_mass = 0.0, over_mass = 0.0;  // at the end: the sand before the plate, and the rest (over it)
  double plate_height = 0.0;                // m
  std::vector<double> late_x;  // each surface's mean along-slope force over the last 0.2 s [N]
  long particles = 0, steps = 0;
  std::string hash;
  int threads = 0;
  std::vector<double> time, force, smooth;
};

// A force's mean over rows [a, b] of the series: its impulse's change over that time (the
// measurement above); the sample at a where the span is empty.
double mean_from_impulse(const std::vector<double>& impulse, const std::vector<double>& time,
                         const std::vector<double>& force, std::size_t a, std::size_t b) {
  return b > a ? (impulse[b] - impulse[a]) / (time[b] - time[a]) : force[a];
}

// One run of a scene of the case: dp, the penalty stiffness's factor on the default rule, and
// further overrides (the sensitivities).
FlumeRun run_flume(const CaseContext& ctx, const std::string& scene_file, double dp, double kp_factor,
                   SceneOverrides extra, const std::string& label) {
  const Scene base = read_scene(ctx.case_dir / scene_file);
  SceneOverrides o = {"sph.dp=" + toml_number(dp)};
  // k_p: the default rule 100 rho0 c0^2 dp, times the factor, on every surface of the flume.
  const double rho0 = base.material->reference_density, c0 = base.material->sound_speed;
  if (kp_factor != 1.0)
    for (std::size_t k = 0; k < base.surfaces.size(); ++k)
      o.push_back("surface." + std::to_string(k) + ".stiffness=" + toml_number(kp_factor * 100.0 * rho0 * c0 * c0 * dp));
  o.insert(o.end(), extra.begin(), extra.end());
  const Scene scene = read_scene(ctx.case_dir / scene_file, SceneUse::run, o);
  const RunOptions opt = case_run_options(ctx, ctx.report_dir / "runs" / label);
  const RunSummary run = run_scene(scene, opt);
  FlumeRun f;
  f.label = label, f.dp = dp, f.kp_factor = kp_factor, f.wall_s = run.wall_s, f.steps = run.steps;
  f.material = scene.material->rheology == RheologyModel::drucker_prager ? "drucker_prager" : "bingham";
  f.phi = scene.material->friction_angle;
  for (const SurfaceParams& s : scene.surfaces) {
    if (s.name == "bed") f.bed_mu = s.friction;
    if (s.name == "side_left") f.side_mu = s.friction;
  }
  f.hash = run.state_hash, f.threads = run.threads;
  // Every particle of the box: those that went over the plate and left the flume are removed.
  const long removed = run.record["removed_particles"].get<long>();
  f.particles = run.record["fluid_particles"].get<long>() + removed;
  for (const SurfaceParams& p : scene.surfaces)
    if (p.name == "plate") f.plate_height = std::sqrt(p.edge1[0] * p.edge1[0] + p.edge1[1] * p.edge1[1] + p.edge1[2] * p.edge1[2]);
  const double rate = run.record["fluid_particle_steps_per_s"].get<double>();
  f.cost_ns = rate > 0.0 ? 1e9 / rate : 0.0;
  const CsvTable s = read_csv(opt.out_dir / "series.csv");
  f.time = s.values("time [s]"), f.force = s.values("force_plate_x [N]");
  const auto imbalance = s.values("energy_imbalance [J]"), scale = s.values("energy_scale [J]");
  for (double v : imbalance) f.imbalance = std::max(f.imbalance, std::fabs(v));
  f.moved = scale.back();
  // The centred mean over the window, from the impulse (rows are evenly spaced by the series
  // interval; the window shrinks at the ends of the run).
  const std::size_t n = f.time.size();
  const double dt = n > 1 ? f.time[1] - f.time[0] : 1.0;
  const long half = std::max(1L, static_cast<long>(std::lround(0.5 * smoothing_window / dt)));
  const auto impulse = s.values("impulse_plate_x [N s]");
  f.smooth.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const long a = std::max(0L, static_cast<long>(i) - half), b = std::min(static_cast<long>(n) - 1, static_cast<long>(i) + half);
    f.smooth[i] = mean_from_impulse(impulse, f.time, f.force, static_cast<std::size_t>(a), static_cast<std::size_t>(b));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(f.onset) && f.smooth[i] > onset_threshold) f.onset = f.time[i];
    if (f.smooth[i] > f.peak) f.peak = f.smooth[i], f.peak_time = f.time[i];
    f.raw_peak = std::max(f.raw_peak, f.force[i]);
  }
  // The static load: each surface's mean along-slope force over the last 0.2 s (its impulse's
  // change over that time).
  std::size_t first_late = n - 1;
  while (first_late > 0 && f.time[first_late - 1] >= f.time.back() - late_window) --first_late;
  for (const std::string& name : surface_names) {
    const auto fx = s.values("force_" + name + "_x [N]");
    f.late_x.push_back(mean_from_impulse(s.values("impulse_" + name + "_x [N s]"), f.time, fx, first_late, n - 1));
  }
  f.late = f.late_x.front();
  // The deposit at the end: its mean depth against the plate (the particles' lattice volume
  // within 0.1 m of its face over that strip's area; the highest particle there may be one that
  // splashed up the plate) and the largest speed; the sand's mass from the lattice (rho0 dp^3 per
  // particle; a hydrostatic start adds under 0.1 %, the Bingham run's).
  const auto last = snapshot_at(snapshots_by_time(run.out_dir), scene.run.end_time);
  const auto x = read_hdf5_dataset(last, "/nodes/position").values;
  const auto v = read_hdf5_dataset(last, "/nodes/velocity").values;
  constexpr double strip = 0.1, width = 0.3;  // m: along the flume, and the flume's width
  const double particle_mass = rho0 * dp * dp * dp;
  for (std::size_t i = 0; 3 * i < x.size(); ++i) {
    if (x[3 * i] >= plate_x) continue;  // beyond the plate, on its way out
    f.held_mass += particle_mass;
    if (x[3 * i] > plate_x - strip) f.height_at_plate += dp * dp * dp / (strip * width);
    f.max_speed_end = std::max(f.max_speed_end, std::sqrt(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]));
  }
  f.mass = static_cast<double>(f.particles) * particle_mass;
  f.over_mass = f.mass - f.held_mass;  // removed, or beyond the plate
  return f;
}

// A plot of the plate's force against time (the case's three share their axes).
Plot force_plot(const char* file, const char* title) {
  Plot p;
  p.file = file;
  p.title = title;
  p.xlabel = "time [s]";
  p.ylabel = "force [N]";
  return p;
}

std::string label_of(const char* stem, double dp) {
  char label[48];
  std::snprintf(label, sizeof label, "%s_dp%.4g", stem, dp);
  return label;
}

}  // namespace

CaseResult run_moriguchi_flume(const CaseContext& ctx) {
  CaseResult r;
  r.description = "sand down a 45-degree flume onto a rigid plate: peak impact force and onset against the experiment "
                  "(Drucker-Prager soil) and the paper (Bingham)";
  const Scene granular_scene = read_scene(ctx.case_dir / "flume_granular.toml");
  const double dp0 = granular_scene.sph->dp, phi0 = granular_scene.material->friction_angle;
  double bed0 = 0.0, side0 = 0.0;
  std::vector<int> bed_index, side_index;
  for (std::size_t k = 0; k < granular_scene.surfaces.size(); ++k) {
    const SurfaceParams& s = granular_scene.surfaces[k];
    if (s.name == "bed") bed0 = s.friction, bed_index.push_back(static_cast<int>(k));
    if (s.name == "side_left" || s.name == "side_right") side0 = s.friction, side_index.push_back(static_cast<int>(k));
  }
  const auto wall_friction = [&](double dmu) {
    SceneOverrides o;
    for (int k : bed_index) o.push_back("surface." + std::to_string(k) + ".friction=" + toml_number(bed0 + dmu));
    for (int k : side_index) o.push_back("surface." + std::to_string(k) + ".friction=" + toml_number(std::max(0.0, side0 + dmu)));
    return o;
  };

  // 1. The granular row at the paper's resolution.
  std::vector<FlumeRun> granular = {run_flume(ctx, "flume_granular.toml", dp0, 1.0, {}, label_of("granular", dp0))};
  std::vector<FlumeRun> sensitivity;
  // 2. The Bingham row (the paper's model) at the same resolution.
  std::vector<FlumeRun> bingham = {run_flume(ctx, "flume.toml", dp0, 1.0, {}, label_of("bingham", dp0))};
  // 3. The extended part: the granular row's sensitivities, finer resolutions of both, and the
  //    Bingham run's penalty stiffness.
  std::vector<FlumeRun> kp, tall;
  if (ctx.extended) {
    // The extended granular runs stop at 1.5 s, as before the gated run went on to rest: five runs
    // to 2.5 s would push the heavy ctest past its 90 min. Their late load is at 1.5 s (README).
    const std::string to_1_5 = "run.end_time=1.5";
    for (double dphi : {-3.0, 3.0}) {
      char label[48];
      std::snprintf(label, sizeof label, "granular_phi%g", phi0 + dphi);
      sensitivity.push_back(run_flume(ctx, "flume_granular.toml", dp0, 1.0,
                                      {"material.friction_angle=" + toml_number(phi0 + dphi), to_1_5}, label));
    }
    for (double dmu : {-0.1, 0.1}) {
      char label[48];
      std::snprintf(label, sizeof label, "granular_walls%+g", dmu);
      SceneOverrides o = wall_friction(dmu);
      o.push_back(to_1_5);
      sensitivity.push_back(run_flume(ctx, "flume_granular.toml", dp0, 1.0, o, label));
    }
    granular.push_back(run_flume(ctx, "flume_granular.toml", 0.02, 1.0, {to_1_5}, label_of("granular", 0.02)));
    for (double dp : {0.02, 1.0 / 60.0}) bingham.push_back(run_flume(ctx, "flume.toml", dp, 1.0, {}, label_of("bingham", dp)));
    // The plate 1.5 m high, which no sand overtops (the scenes before 2026-12-25), both rows to
    // their scenes' end: the plate's height is an assumption (reference_data README).
    for (const char* scene : {"flume_granular.toml", "flume.toml"}) {
      const Scene sc = read_scene(ctx.case_dir / scene);
      SceneOverrides o;
      for (std::size_t k = 0; k < sc.surfaces.size(); ++k)
        if (sc.surfaces[k].name == "plate") o.push_back("surface." + std::to_string(k) + ".edge1=[0.0, 0.0, 1.5]");
      tall.push_back(run_flume(ctx, scene, dp0, 1.0, o,
                               std::string(sc.material->rheology == RheologyModel::drucker_prager ? "granular" : "bingham") +
                                   "_plate1.5"));
    }
    for (double factor : {0.3, 3.0}) {
      char label[48];
      std::snprintf(label, sizeof label, "bingham_dp%.4g_kp%g", dp0, factor);
      kp.push_back(run_flume(ctx, "flume.toml", dp0, factor, {}, label));
    }
  }
  const FlumeRun& g = granular.front();
  const FlumeRun& b = bingham.front();

  r.metrics.push_back({"granular_peak_impact_force", g.peak, peak_low, peak_high, 0.0, "range", "N", "experiment",
                       "Drucker-Prager soil, 2880 particles: largest 0.05 s mean of the plate's normal force (from its "
                       "impulse), against "
                       "the five experimental peaks (Moriguchi et al. 2009)"});
  r.metrics.push_back({"granular_impact_onset", g.onset, onset_low, onset_high, 0.0, "range", "s", "experiment",
                       "Drucker-Prager soil, 2880 particles: first time the plate's 0.05 s mean force exceeds 5 % of the 192 N "
                       "plateau (experiment about 0.75 s)"});
  r.metrics.push_back({"bingham_peak_impact_force", b.peak, paper_peak, 0.0, paper_tolerance, "rel", "N", "published",
                       "the paper's Bingham model (Eq. 21 with tan 35 deg), 2880 particles: largest 0.05 s mean, against the paper's own "
                       "SPH-FEM peak, 234 N (Bao et al. 2023, Section 3.3), within 25 %"});

  // The force histories, smoothed, with the experiment's band, onset and the paper's value.
  std::vector<const FlumeRun*> all;
  for (const auto* v : {&granular, &sensitivity, &bingham, &kp, &tall})
    for (const FlumeRun& f : *v) all.push_back(&f);
  std::size_t n = g.time.size();
  for (const FlumeRun* f : all) n = std::min(n, f->time.size());
  std::vector<std::string> columns = {"time_s"};
  for (const FlumeRun* f : all) columns.push_back(f->label + "_N");
  columns.push_back(g.label + "_raw_N");
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> row = {g.time[i]};
    for (const FlumeRun* f : all) row.push_back(f->smooth[i]);
    row.push_back(g.force[i]);
    rows.push_back(std::move(row));
  }
  write_csv(ctx.report_dir / "force.csv", columns, rows);
  std::vector<std::vector<double>> cost;
  for (const auto* v : {&granular, &bingham})
    for (const FlumeRun& f : *v)
      cost.push_back({f.material == "drucker_prager" ? 1.0 : 0.0, f.dp, static_cast<double>(f.particles), f.wall_s,
                      f.cost_ns, f.peak, f.onset});
  write_csv(ctx.report_dir / "convergence.csv",
            {"drucker_prager", "dp_m", "particles", "wall_s", "ns_per_particle_step", "peak_N", "onset_s"}, cost);

  char text[256];
  std::vector<std::string> bands;
  std::snprintf(text, sizeof text,
                "set object 1 rect from graph 0, first %g to graph 1, first %g fc rgb '#dddddd' fs solid 0.5 behind",
                peak_low, peak_high);
  bands.push_back(text);
  std::snprintf(text, sizeof text,
                "set object 2 rect from first %g, graph 0 to first %g, graph 1 fc rgb '#ddeeff' fs solid 0.5 behind",
                onset_low, onset_high);
  bands.push_back(text);
  std::snprintf(text, sizeof text, "set label 1 'paper SPH-FEM %g N' at first %g, first %g point pt 7", paper_peak,
                paper_time, paper_peak);
  bands.push_back(text);
  std::snprintf(text, sizeof text, "set label 2 'experiment: peaks %g-%g N, onset about 0.75 s' at graph 0.02, graph 0.95",
                peak_low, peak_high);
  bands.push_back(text);
  Plot force = force_plot("impact_force.png", "impact force on the measuring plate (0.05 s means)");
  for (const auto* v : {&granular, &bingham})
    for (const FlumeRun& f : *v) {
      std::snprintf(text, sizeof text, "%s, dp = %.4g m", f.material == "drucker_prager" ? "Drucker-Prager" : "Bingham", f.dp);
      force.series.push_back({"force.csv", "time_s", f.label + "_N", text, "lines"});
    }
  force.extra = bands;
  r.plots.push_back(force);
  if (!sensitivity.empty()) {
    Plot sens = force_plot("granular_sensitivity.png",
                           "Drucker-Prager soil: impact force against phi and the walls' friction (2880 particles)");
    sens.series.push_back({"force.csv", "time_s", g.label + "_N", "as the scene", "lines"});
    const char* sens_labels[] = {"phi - 3 deg", "phi + 3 deg", "bed and side friction - 0.1", "bed and side friction + 0.1"};
    for (std::size_t k = 0; k < sensitivity.size(); ++k)
      sens.series.push_back({"force.csv", "time_s", sensitivity[k].label + "_N", sens_labels[k], "lines"});
    if (!tall.empty()) sens.series.push_back({"force.csv", "time_s", tall[0].label + "_N", "plate 1.5 m high (no overtopping)", "lines"});
    sens.extra = {bands[0], bands[1]};
    r.plots.push_back(sens);
  }
  if (!kp.empty()) {
    Plot pen = force_plot("penalty_sensitivity.png", "Bingham: impact force against the penalty stiffness k_p (2880 particles)");
    pen.series = {{"force.csv", "time_s", kp[0].label + "_N", "0.3 x 100 rho0 c0^2 dp", "lines"},
                  {"force.csv", "time_s", b.label + "_N", "100 rho0 c0^2 dp (default)", "lines"},
                  {"force.csv", "time_s", kp[1].label + "_N", "3 x 100 rho0 c0^2 dp", "lines"}};
    pen.extra = {bands[0]};
    r.plots.push_back(pen);
  }

  char note[1024];
  for (const FlumeRun* f : all) {
    std::snprintf(note, sizeof note,
                  "%s: %s, dp = %.4g m, phi %g deg, bed friction %g, side friction %g, k_p x %g, plate %g m high: %ld "
                  "particles, %.1f kg of %.1f kg over the plate by the end, %ld "
                  "steps, %.1f s (%.0f ns per particle-step); peak %.1f N at %.3f s (raw %.1f N), onset %.3f s, "
                  "force over the last 0.2 s %.1f N, largest speed at the end %.3g m/s, budget imbalance %.3g J of "
                  "%.4g J moved (%.2f %%)",
                  f->label.c_str(), f->material.c_str(), f->dp, f->phi, f->bed_mu, f->side_mu, f->kp_factor, f->plate_height,
                  f->particles, f->over_mass, f->mass, f->steps, f->wall_s, f->cost_ns, f->peak, f->peak_time, f->raw_peak, f->onset, f->late,
                  f->max_speed_end, f->imbalance, f->moved, 100.0 * f->imbalance / f->moved);
    r.notes.push_back(note);
  }
  // The static load at rest, decomposed, beside two estimates: a rigid block of the sand held
  // before the plate, by the plate and bed friction, m g (sin - mu_b cos); and Rankine's active thrust of the
  // deposit's height at the plate, 1/2 K_a rho0 g cos(45) H^2 B (gravity's bed-normal part as
  // the "vertical"; it leaves out the along-slope weight the plate also holds).
  std::vector<const FlumeRun*> at_rest = {&g, &b};
  for (const FlumeRun& f : tall) at_rest.push_back(&f);
  for (const FlumeRun* f : at_rest) {
    const double weight_x = f->held_mass * 9.81 * std::sin(slope);
    const double block = f->held_mass * 9.81 * (std::sin(slope) - f->bed_mu * std::cos(slope));
    const double phi = f->phi * M_PI / 180.0, ka = (1.0 - std::sin(phi)) / (1.0 + std::sin(phi));
    const double rankine = 0.5 * ka * granular_scene.material->reference_density * 9.81 * std::cos(slope) *
                           f->height_at_plate * f->height_at_plate * 0.3;
    std::snprintf(note, sizeof note,
                  "static load of %s over the last 0.2 s, along the slope: plate %.1f N, bed %.1f N, side walls %.1f N "
                  "+ %.1f N, back wall %.1f N; sum %.1f N of the along-slope weight %.1f N of the sand before the plate at "
                  "the end (%.1f kg). "
                  "Estimates for the plate: a rigid block with the bed's friction %.1f N; Rankine's active thrust of "
                  "the deposit's mean depth within 0.1 m of the plate, %.3f m, %.1f N",
                  f->label.c_str(), f->late_x[0], f->late_x[1], f->late_x[2], f->late_x[3], f->late_x[4],
                  f->late_x[0] + f->late_x[1] + f->late_x[2] + f->late_x[3] + f->late_x[4], weight_x, f->held_mass, block,
                  f->height_at_plate, rankine);
    r.notes.push_back(note);
  }
  // The two rows run to different end times (the soil to rest): steps per simulated second.
  const double g_rate = static_cast<double>(g.steps) / g.time.back(), b_rate = static_cast<double>(b.steps) / b.time.back();
  std::snprintf(note, sizeof note,
                "cost of the granular law on this scene: %.0f ns per particle-step against the Bingham run's %.0f ns "
                "(%.2f x; the same job, one after the other; the soil's step is also %.2f x shorter: %.0f against %.0f "
                "steps per simulated second)",
                g.cost_ns, b.cost_ns, b.cost_ns > 0.0 ? g.cost_ns / b.cost_ns : 0.0, b_rate > 0.0 ? g_rate / b_rate : 0.0,
                g_rate, b_rate);
  r.notes.push_back(note);
  if (!ctx.extended)
    r.notes.push_back("the extended part (sphfdem verify moriguchi_flume --extended) adds the granular row's sensitivity "
                      "to phi (+-3 deg) and to the bed's and side walls' friction (+-0.1), the granular run at dp = 0.02 m, "
                      "the Bingham runs at dp = 0.02 and 0.0167 m, the Bingham run's penalty-stiffness sensitivity, and both rows with "
                      "a plate 1.5 m high, which no sand overtops");
  // Regression: every run's measured numbers at 1e-9, so that a change of the flow shows even
  // while the gates fail (or pass) either way; the extended runs' in a series of their own.
  std::vector<std::vector<double>> keys, extended_keys;
  for (const auto* v : {&granular, &sensitivity, &bingham, &kp, &tall})
    for (const FlumeRun& f : *v) {
      const bool extended = v == &sensitivity || v == &tall || f.dp != dp0 || f.kp_factor != 1.0;
      (extended ? extended_keys : keys)
          .push_back({f.material == "drucker_prager" ? 1.0 : 0.0, f.dp, f.kp_factor, f.phi, f.bed_mu, f.side_mu,
                      static_cast<double>(f.steps), f.peak, f.peak_time, f.raw_peak, f.onset, f.late, f.imbalance,
                      f.moved});
    }
  const std::vector<std::string> key_columns = {"drucker_prager [1]", "dp [m]", "kp_factor [1]", "phi [deg]",
                                                "bed_friction [1]", "side_friction [1]", "steps [1]", "peak [N]",
                                                "peak_time [s]", "raw_peak [N]", "onset [s]", "late_force [N]",
                                                "max_imbalance [J]", "energy_scale [J]"};
  write_csv(ctx.report_dir / "regression" / "flume_runs.csv", key_columns, keys);
  r.regression.push_back({"flume_runs", 1e-9, 1e-12});
  if (!extended_keys.empty()) {
    write_csv(ctx.report_dir / "regression" / "flume_runs_extended.csv", key_columns, extended_keys);
    r.regression.push_back({"flume_runs_extended", 1e-9, 1e-12});
  }
  r.state_hash = g.hash;
  r.steps = g.steps;
  r.threads = g.threads;
  r.particles = g.particles;
  return r;
}

}  // namespace sphfdem::verification
