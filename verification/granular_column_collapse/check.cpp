// granular_column_collapse: the Drucker-Prager soil of issue 17 (sph/drucker_prager.hpp, Bui et
// al. 2008) against the one granular column collapse whose measured deposit we hold point by
// point: Bui et al. 2008's aluminium bars (Int. J. Numer. Anal. Meth. Geomech. 32:1537-1570,
// Section 5.1), a column of a = H / L0 = 0.5 released against a back wall in plane strain. The
// experiment's final surface (digitised from their figure; reference_data/granular_column_collapse)
// gives the run-out (L - L0) / L0, gated within 10 % at 20 rows (issue 17), and the shape of the
// deposit, reported. The bed is no-slip, as the re-simulations whose parameters the scene takes
// model it. 10 and 20 rows in the main job, with two sensitivities reported beside them (the
// artificial viscosity at a tenth, a Coulomb bed of wall particles at mu = tan phi); 40 rows in
// the extended part. See README.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

constexpr double l0 = 0.2, height = 0.1;  // m: the column (the scene's is 2 L0 wide, symmetric)

struct Experiment {
  std::vector<double> x, z;  // the final surface [m], x from the back wall
  double toe = 0.0;          // m: the last point of the surface, where the bars lie one or two thick
  // Where the surface falls to thickness h (the first crossing from the wall).
  double reach(double h) const {
    for (std::size_t k = 1; k < x.size(); ++k)
      if (z[k] <= h) return x[k - 1] + (x[k] - x[k - 1]) * (z[k - 1] - h) / (z[k - 1] - z[k]);
    return x.back();
  }
};

Experiment read_experiment(const std::filesystem::path& dir) {
  const CsvTable t = read_csv(dir / "bui2008_final_surface.csv");
  Experiment e;
  e.x = t.values("x [m]"), e.z = t.values("z [m]");
  SPHFDEM_VERIFY(e.x.size() >= 2, "granular_column_collapse: the experiment's surface has fewer than two points");
  e.toe = e.x.back();
  return e;
}

// A sensitivity run's departure from the scene: alpha >= 0 replaces its artificial viscosity;
// bed_friction >= 0 makes the bed's wall particles Coulomb walls (sph/wall_friction.hpp) with that
// mu instead of no-slip (the case uses tan phi, the gated scene's bed until 2026-12-24; README).
struct Variant {
  double alpha = -1.0;
  double bed_friction = -1.0;  // [1]
  bool coulomb_bed() const { return bed_friction >= 0.0; }
};

struct CollapseRun {
  int rows = 0;
  Variant variant;
  double alpha = 0.0;  // Monaghan's artificial viscosity of the run [1]
  double dp = 0.0, end_time = 0.0, runout = 0.0, wall_height = 0.0, surface_rms = 0.0, last_move = 0.0;
  double wall_s = 0.0, toe = 0.0;
  long steps = 0, particles = 0;
  int threads = 0;
  std::string hash;
  std::vector<std::pair<double, double>> front;  // time, (L - L0) / L0 from each snapshot
  std::vector<std::vector<double>> surface;       // x, top of the deposit at the end [m]
};

// Names a run's files and columns: rows10, alpha0.1_rows10, coulomb_rows20.
std::string tag_of(int rows, const Variant& v) {
  char alpha_tag[32] = "";
  if (v.alpha >= 0.0) std::snprintf(alpha_tag, sizeof alpha_tag, "alpha%g_", v.alpha);
  return alpha_tag + std::string(v.coulomb_bed() ? "coulomb_" : "") + "rows" + std::to_string(rows);
}

// Labels it in notes and plots: "20 rows", "20 rows, alpha = 0.1", "20 rows, Coulomb bed".
std::string label_of(int rows, const Variant& v) {
  char alpha_label[48] = "";
  if (v.alpha >= 0.0) std::snprintf(alpha_label, sizeof alpha_label, ", alpha = %g", v.alpha);
  return std::to_string(rows) + " rows" + alpha_label + (v.coulomb_bed() ? ", Coulomb bed" : "");
}

CollapseRun run_collapse(const CaseContext& ctx, const Experiment& exp, int rows, double end_time, const Variant& v = {}) {
  const double dp = height / rows, width = 8.0 * dp;  // the periodic grid's minimum depth
  SceneOverrides o = {"sph.dp=" + toml_number(dp),
                            "run.end_time=" + toml_number(end_time),
                            "domain.min=" + toml_vec3(-0.6, 0.0, -4.0 * dp),
                            "domain.max=" + toml_vec3(0.6, width, 0.2),
                            "fluid_box.0.max=" + toml_vec3(l0, width, height),
                            "wall_box.0.min=" + toml_vec3(-0.6, 0.0, -3.0 * dp),
                            "wall_box.0.max=" + toml_vec3(0.6, width, 0.0)};
  if (v.alpha >= 0.0) o.push_back("sph.artificial_viscosity=" + toml_number(v.alpha));
  if (v.coulomb_bed())
    o.insert(o.end(), {"wall_box.0.slip=\"coulomb\"", "wall_box.0.friction=" + toml_number(v.bed_friction)});
  const Scene scene = read_scene(ctx.case_dir / "aluminium_bars.toml", SceneUse::run, o);
  const RunSummary run = run_scene(scene, case_run_options(ctx, ctx.report_dir / "runs" / tag_of(rows, v)));
  CollapseRun c;
  c.variant = v;
  c.alpha = scene.sph->artificial_viscosity;
  c.rows = rows, c.dp = dp, c.end_time = end_time, c.wall_s = run.wall_s, c.steps = run.steps;
  c.threads = run.threads, c.hash = run.state_hash;
  // The deposit's edge and its top in bins one dp wide (harness/case_tools.hpp), out to 0.6 m.
  const std::size_t nbins = static_cast<std::size_t>(std::lround(0.6 / dp));
  const auto runout = [&](const SymmetricDeposit& d) { return (d.half_extent - l0) / l0; };
  const auto snaps = snapshots_by_time(run.out_dir);
  for (const auto& [t, path] : snaps) c.front.push_back({t, runout(measure_symmetric_deposit(path, dp, 0))});
  const SymmetricDeposit final_deposit = measure_symmetric_deposit(snapshot_at(snaps, end_time), dp, nbins);
  const std::vector<double>& bins = final_deposit.top;
  c.particles = final_deposit.particles;
  c.toe = final_deposit.half_extent;
  c.runout = runout(final_deposit);
  for (std::size_t b = 0; b < bins.size(); ++b)
    if (bins[b] > 0.0) c.surface.push_back({(b + 0.5) * dp, bins[b]});
  c.wall_height = bins[0];
  // The surface against the experiment's points: the SPH top of the bin each point falls in
  // (zero beyond the deposit), RMS in units of H.
  double sum = 0.0;
  for (std::size_t k = 0; k < exp.x.size(); ++k) {
    const auto b = static_cast<std::size_t>(exp.x[k] / dp);
    const double top = b < bins.size() ? bins[b] : 0.0;
    sum += (top - exp.z[k]) * (top - exp.z[k]);
  }
  c.surface_rms = std::sqrt(sum / exp.x.size()) / height;
  if (c.front.size() >= 2) c.last_move = (c.front.back().second - c.front[c.front.size() - 2].second) * l0;
  return c;
}

}  // namespace

CaseResult run_granular_column_collapse(const CaseContext& ctx) {
  CaseResult r;
  r.description = "a column of aluminium bars (Bui et al. 2008, a = 0.5) collapsing in plane strain: the deposit "
                  "against the experiment's";
  const Experiment exp = read_experiment(ctx.reference_dir);
  const double measured = (exp.toe - l0) / l0;
  const Scene base = read_scene(ctx.case_dir / "aluminium_bars.toml");
  const double end_time = base.run.end_time;
  std::vector<CollapseRun> runs = {run_collapse(ctx, exp, 10, end_time), run_collapse(ctx, exp, 20, end_time)};
  // The extended part: 40 rows (51 200 particles), to 0.6 s (the front is still from 0.4 s at 20 rows).
  if (ctx.extended) runs.push_back(run_collapse(ctx, exp, 40, 0.6));
  const CollapseRun gated = runs[1];
  const std::size_t scene_runs = runs.size();  // those at the scene's artificial viscosity
  // Sensitivities (reported, never gated; README). The artificial viscosity: the same columns at
  // a tenth of the scene's alpha (the viscosity it adds, about alpha h c / 10, is the largest in
  // the scene and falls with dp). The bed: Coulomb wall particles with the bars' own friction,
  // mu = tan phi, instead of no-slip ones (README: why the gated bed is no-slip).
  const double soft_alpha = 0.1 * base.sph->artificial_viscosity;
  for (int rows : {10, 20}) runs.push_back(run_collapse(ctx, exp, rows, end_time, {soft_alpha}));
  const CollapseRun soft = runs.back();
  const double tan_phi = std::tan(base.material->friction_angle * std::acos(-1.0) / 180.0);
  runs.push_back(run_collapse(ctx, exp, 20, end_time, {-1.0, tan_phi}));
  const CollapseRun coulomb = runs.back();
  r.metrics.push_back({"collapse_runout", gated.runout, measured, 0.0, 0.10, "rel", "1", "experiment",
                       "(L - L0) / L0 at 20 rows (dp = 5 mm): L the deposit's edge (outermost particle's centre + dp "
                       "/ 2) against the experiment's last surface point, x = " + toml_number(exp.toe) +
                           " m (issue 17: within 10 %)"});
  std::vector<std::vector<double>> keys, fronts;
  Plot ps;
  ps.file = "collapse_surface.png";
  ps.title = "aluminium-bar column (a = 0.5): the final surface against Bui et al. 2008's experiment";
  ps.xlabel = "x from the back wall [m]";
  ps.ylabel = "z [m]";
  ps.series.push_back({"experiment_surface.csv", "x_m", "z_m", "experiment (Bui et al. 2008)", "points"});
  Plot pf;
  pf.file = "collapse_fronts.png";
  pf.title = "aluminium-bar column (a = 0.5): the front, against the experiment's final (L - L0) / L0";
  pf.xlabel = "t [s]";
  pf.ylabel = "(L - L0) / L0";
  std::vector<std::vector<double>> exp_rows;
  for (std::size_t k = 0; k < exp.x.size(); ++k) exp_rows.push_back({exp.x[k], exp.z[k]});
  write_csv(ctx.report_dir / "experiment_surface.csv", {"x_m", "z_m"}, exp_rows);
  for (const CollapseRun& c : runs) {
    const std::string label = label_of(c.rows, c.variant), tag = tag_of(c.rows, c.variant);
    // Where the experiment's deposit is one particle thick: the edge a continuum of particles dp
    // high can represent (a diagnostic, devised after the first runs; README).
    const double reach_dp = exp.reach(c.dp);
    char note[768];
    std::snprintf(note, sizeof note,
                  "%s (dp = %.4g m, to %.2g s): (L - L0) / L0 = %.3f against the experiment's %.3f (%+.1f %%), "
                  "edge at %.4f m; height at the back wall %.4f m (experiment %.4f m); surface RMS against the "
                  "experiment's points %.3f H; the front moved %.2f mm over the last 0.1 s; where the experiment's "
                  "deposit is one dp thick: x = %.4f m (the SPH edge %+.1f %% of it); %ld particles, %ld steps, %.1f s "
                  "on %d threads; state hash %s",
                  label.c_str(), c.dp, c.end_time, c.runout, measured, 100.0 * (c.runout - measured) / measured, c.toe,
                  c.wall_height, exp.z.front(), c.surface_rms, 1e3 * c.last_move, reach_dp,
                  100.0 * (c.toe - reach_dp) / reach_dp, c.particles, c.steps, c.wall_s, c.threads, c.hash.c_str());
    r.notes.push_back(note);
    write_csv(ctx.report_dir / ("surface_" + tag + ".csv"), {"x_m", "z_m"}, c.surface);
    ps.series.push_back({"surface_" + tag + ".csv", "x_m", "z_m", "SPH, " + label, "lines"});
    pf.series.push_back({"fronts.csv", "time_s", tag, label, "linespoints"});
    if (c.rows <= 20)  // the main job's runs; the extended one is reported, never regressed
      keys.push_back({static_cast<double>(c.rows), c.alpha, c.variant.coulomb_bed() ? 1.0 : 0.0, static_cast<double>(c.steps),
                      c.runout, c.wall_height, c.surface_rms});
  }
  {
    // The sensitivities at 20 rows side by side.
    char note[640];
    std::snprintf(note, sizeof note,
                  "sensitivities at 20 rows: (L - L0) / L0 = %.3f as gated (alpha = %g, no-slip bed), %.3f at "
                  "alpha = %g, %.3f on a Coulomb bed of wall particles at mu = tan phi = %.3f; the experiment's %.3f. "
                  "The run-out depends on the artificial viscosity, which falls with dp, and on the bed; reported, "
                  "not gated (README)",
                  gated.runout, gated.alpha, soft.runout, soft.alpha, coulomb.runout, coulomb.variant.bed_friction, measured);
    r.notes.push_back(note);
  }
  // With three resolutions (the extended part), the run-out's observed order and its Richardson
  // extrapolation to dp -> 0 (reported, never gated: the gate stays on the main job's 20 rows).
  if (scene_runs == 3) {
    const double d1 = runs[1].runout - runs[0].runout, d2 = runs[2].runout - runs[1].runout;
    if (d1 != 0.0 && d2 != 0.0 && d2 / d1 > 0.0 && d2 / d1 < 1.0) {
      const double order = std::log(d1 / d2) / std::log(2.0);
      const double limit = runs[2].runout + d2 / (std::pow(2.0, order) - 1.0);
      char note[640];
      std::snprintf(note, sizeof note,
                    "extended: the run-out over 10, 20 and 40 rows converges with observed order %.2f; its "
                    "Richardson extrapolation to dp -> 0 is %.3f against the experiment's %.3f (%+.1f %%); reported, "
                    "not gated. Not the law's own limit: the artificial viscosity alpha h c falls with dp as well, "
                    "and at a tenth of alpha the run-out grows past the experiment's (README)",
                    order, limit, measured, 100.0 * (limit - measured) / measured);
      r.notes.push_back(note);
    } else {
      r.notes.push_back("extended: the run-out over 10, 20 and 40 rows does not converge monotonically; no "
                        "extrapolation");
    }
  }
  // The fronts at the snapshot times of the longest run (every run snapshots every 0.1 s).
  std::vector<std::string> cols = {"time_s"};
  for (const CollapseRun& c : runs) cols.push_back(tag_of(c.rows, c.variant));
  for (std::size_t k = 0; k < runs[0].front.size(); ++k) {
    std::vector<double> row = {runs[0].front[k].first};
    for (const CollapseRun& c : runs) row.push_back(k < c.front.size() ? c.front[k].second : NAN);
    fronts.push_back(row);
  }
  write_csv(ctx.report_dir / "fronts.csv", cols, fronts);
  pf.extra.push_back("set arrow from graph 0, first " + toml_number(measured) + " to graph 1, first " +
                     toml_number(measured) + " nohead dashtype 2 lc rgb 'black'");
  pf.extra.push_back("set label 'experiment' at graph 0.02, first " + toml_number(measured * 1.02));
  r.plots.push_back(ps);
  r.plots.push_back(pf);
  write_csv(ctx.report_dir / "regression" / "collapse_runs.csv",
            {"rows [1]", "artificial_viscosity [1]", "coulomb_bed [1]", "steps [1]", "runout_over_L0 [1]", "wall_height [m]", "surface_rms_over_H [1]"}, keys);
  r.regression.push_back({"collapse_runs", 1e-9, 1e-12});
  if (!ctx.extended)
    r.notes.push_back("the extended part (sphfdem verify granular_column_collapse --extended) adds 40 rows (51 200 "
                      "particles, about 35 min on 2 threads), reported, not gated");
  r.state_hash = gated.hash;
  r.steps = gated.steps;
  r.particles = gated.particles;
  r.threads = gated.threads;
  return r;
}

}  // namespace sphfdem::verification
