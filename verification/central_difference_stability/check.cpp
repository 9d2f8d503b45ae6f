// central_difference_stability: the critical step of the solver's own explicit integrator
// (Bao et al. 2023, Eq. 28-31) and its own stable-step estimate (Eq. 32), for a spring-mass
// and a 1D bar of lumped-mass elements. The central-difference scheme is stable for
// dt <= 2 / omega_max (e.g. Belytschko, Liu & Moran, "Nonlinear Finite Elements", Sec. 6.3);
// omega_max comes from a closed form (spring) or an eigen-solve of M^-1 K assembled here,
// independently of the solver (bar). The critical step is measured by bisection on runs of
// 10^4 steps; see README.md for the criteria and tolerances.
#include <Eigen/Dense>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "fdem/lumped_bar.hpp"
#include "harness/case.hpp"
#include "io/csv_series.hpp"
#include "io/json_file.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"
#include "time/central_difference.hpp"

namespace sphfdem::verification {

namespace {

constexpr long steps_per_run = 10000;
constexpr long window = 1000;              // envelopes over the first and the last 10% of the run
constexpr double bounded_tolerance = 0.01;  // "stays within 1%"
constexpr double blow_up = 1e8;             // a run whose envelope grows this much is stopped
constexpr double bisection_resolution = 1e-10;

struct GrowthRun {
  double envelope_first = 0.0;  // max |u| over the first window
  double envelope_last = 0.0;   // max |u| over the last window
  double max_growth = 0.0;      // max |u| over the run / envelope_first
  long steps = 0;
  bool diverged = false;
  std::vector<std::vector<double>> trace;  // (step, max|u| / envelope_first) every 10 steps
};

double max_abs(const std::vector<double>& u) {
  double m = 0.0;
  for (double x : u) m = std::max(m, std::fabs(x));
  return m;
}

GrowthRun growth_run(const MechanicalSystem& system, const std::vector<double>& u0, const std::vector<double>& v0,
                     double dt, bool keep_trace) {
  GrowthRun g;
  CentralDifference cd(system, u0, v0, dt);
  std::vector<double> envelope;
  envelope.reserve(steps_per_run + 1);
  envelope.push_back(max_abs(u0));
  double first = envelope[0];
  for (long n = 1; n <= steps_per_run; ++n) {
    cd.step();
    const double env = max_abs(cd.displacement());
    envelope.push_back(std::isfinite(env) ? env : INFINITY);
    if (n < window) first = std::max(first, env);
    g.steps = n;
    if (!std::isfinite(env) || (n >= window && env > blow_up * first)) {
      g.diverged = true;
      break;
    }
  }
  g.envelope_first = first;
  double last = 0.0, peak = 0.0;
  const long begin_last = std::max<long>(0, g.steps - window + 1);
  for (long n = 0; n <= g.steps; ++n) {
    peak = std::max(peak, envelope[n]);
    if (n >= begin_last) last = std::max(last, envelope[n]);
  }
  g.envelope_last = last;
  g.max_growth = peak / first;
  if (keep_trace) {
    for (long n = 0; n <= g.steps; n += (n < 100 ? 1 : 10)) g.trace.push_back({double(n), envelope[n] / first});
  }
  return g;
}

bool is_stable(const GrowthRun& g) {
  return !g.diverged && g.envelope_last <= (1.0 + bounded_tolerance) * g.envelope_first;
}

// Largest step whose 10^4-step run stays bounded, by bisection from the solver's estimate.
double measure_critical_step(const Model& model, std::string& note) {
  double lo = model.stable_step, hi = 2.0 * model.stable_step;
  if (!is_stable(growth_run(*model.system, model.u0, model.v0, lo, false))) {
    note = "the stable-step estimate itself is unstable; bisecting from below it";
    while (!is_stable(growth_run(*model.system, model.u0, model.v0, lo, false)) && lo > 1e-6 * model.stable_step)
      lo *= 0.5;
  }
  for (int i = 0; i < 20 && is_stable(growth_run(*model.system, model.u0, model.v0, hi, false)); ++i) hi *= 2.0;
  while (hi - lo > bisection_resolution * lo) {
    const double mid = 0.5 * (lo + hi);
    (is_stable(growth_run(*model.system, model.u0, model.v0, mid, false)) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::string seconds(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9e s", v);
  return b;
}

struct BarModes {
  double critical_step = 0.0;       // 2 / omega_max
  std::vector<double> highest_mode;  // nodal displacements of the highest mode, max |u| = 1
};

// 2 / omega_max of the bar and its highest mode, from M^-1 K assembled here (not by the
// solver), free nodes only.
BarModes bar_modes(const BarParams& p) {
  const long ne = p.elements;
  const double le = p.length / static_cast<double>(ne);
  const double k = p.youngs_modulus * p.area / le, m = p.density * p.area * le;
  const long nn = ne + 1;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nn, nn);
  Eigen::VectorXd M = Eigen::VectorXd::Zero(nn);
  for (long e = 0; e < ne; ++e) {
    K(e, e) += k, K(e + 1, e + 1) += k, K(e, e + 1) -= k, K(e + 1, e) -= k;
    M(e) += 0.5 * m, M(e + 1) += 0.5 * m;
  }
  std::vector<long> free;
  for (long i = 0; i < nn; ++i) {
    const bool fixed = (i == 0 && (p.fixed_end == "left" || p.fixed_end == "both")) ||
                       (i == nn - 1 && (p.fixed_end == "right" || p.fixed_end == "both"));
    if (!fixed) free.push_back(i);
  }
  const long nf = static_cast<long>(free.size());
  Eigen::MatrixXd A(nf, nf);
  for (long a = 0; a < nf; ++a)
    for (long b = 0; b < nf; ++b) A(a, b) = K(free[a], free[b]) / std::sqrt(M(free[a]) * M(free[b]));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(A);
  BarModes modes;
  modes.critical_step = 2.0 / std::sqrt(solver.eigenvalues()(nf - 1));  // ascending order
  modes.highest_mode.assign(static_cast<std::size_t>(nn), 0.0);
  double peak = 0.0;
  for (long a = 0; a < nf; ++a) {
    const double u = solver.eigenvectors()(a, nf - 1) / std::sqrt(M(free[a]));  // u = M^-1/2 phi
    modes.highest_mode[static_cast<std::size_t>(free[a])] = u;
    peak = std::max(peak, std::fabs(u));
  }
  for (double& u : modes.highest_mode) u /= peak;
  return modes;
}

struct SystemStudy {
  std::string label;
  std::size_t dofs = 0;
  double exact = 0.0, measured = 0.0, estimate = 0.0, used = 0.0;
};

// u0: the initial field of the growth runs. A single mode, so that "amplitude" is the mode's
// amplitude: a multi-mode field beats, and its max |u| wanders by several per cent at any step.
SystemStudy study(const std::string& label, Model model, std::vector<double> u0, double exact,
                  const CaseContext& ctx, CaseResult& r) {
  model.u0 = std::move(u0);
  SystemStudy s;
  s.label = label;
  s.exact = exact;
  s.estimate = model.stable_step;
  s.used = model.dt;
  s.dofs = model.system->dof_count();
  std::string note;
  s.measured = measure_critical_step(model, note);
  if (!note.empty()) r.notes.push_back(label + ": " + note);

  const GrowthRun below = growth_run(*model.system, model.u0, model.v0, 0.98 * s.measured, true);
  const GrowthRun above = growth_run(*model.system, model.u0, model.v0, 1.02 * s.measured, true);
  write_csv(ctx.report_dir / ("growth_" + label + "_098.csv"), {"step", "envelope_ratio"}, below.trace);
  write_csv(ctx.report_dir / ("growth_" + label + "_102.csv"), {"step", "envelope_ratio"}, above.trace);

  // Amplification over 10^4 steps across dt / dt_exact, the key curve against the exact limit.
  std::vector<std::vector<double>> sweep;
  for (int i = 0; i <= 40; ++i) {
    const double ratio = 0.95 + 0.0025 * i;
    const GrowthRun g = growth_run(*model.system, model.u0, model.v0, ratio * exact, false);
    sweep.push_back({ratio, std::min(g.max_growth, blow_up), g.envelope_last / g.envelope_first});
  }
  write_csv(ctx.report_dir / ("sweep_" + label + ".csv"), {"dt_over_exact", "max_growth", "end_over_start"}, sweep);

  r.metrics.push_back({label + "_critical_step_rel_error", std::fabs(s.measured - exact) / exact, 0.0, 0.0, 0.01,
                       "max", "1", "analytic",
                       "bisected " + seconds(s.measured) + " against 2/omega_max = " + seconds(exact)});
  r.metrics.push_back({label + "_amplitude_drift_at_0.98", std::fabs(below.envelope_last / below.envelope_first - 1.0),
                       0.0, 0.0, bounded_tolerance, "max", "1", "analytic",
                       "|max|u| over the last 1000 of 10^4 steps / over the first 1000 - 1| at 0.98 dt_crit"});
  r.metrics.push_back({label + "_growth_at_1.02", above.max_growth, 0.0, 0.0, 10.0, "min", "1", "analytic",
                       "largest max|u| / max|u| over the first 1000 steps, at 1.02 dt_crit (run stopped at 1e8)"});
  r.metrics.push_back({label + "_estimate_over_critical", s.estimate / s.measured, 0.0, 0.0,
                       1.0 + 2.0 * bisection_resolution, "max", "1", "analytic",
                       "solver's estimate before the safety factor / measured critical step; margin = 1 - value "
                       "(tolerance is 1 plus the bisection resolution)"});
  r.metrics.push_back({label + "_used_step_over_critical", s.used / s.measured, 0.0, 0.0, 1.0, "max", "1",
                       "analytic", "the step the solver takes by default (dt_safety x estimate) / measured critical step"});
  return s;
}

}  // namespace

CaseResult run_central_difference_stability(const CaseContext& ctx) {
  CaseResult r;
  r.description = "critical step of the central-difference integrator (Eq. 28-31) and its estimate (Eq. 32)";

  // 1. Spring-mass: 2/omega = 2 sqrt(m/k).
  const Scene spring_scene = read_scene(ctx.case_dir / "spring_mass.toml");
  Model spring = build_model(spring_scene);
  const double spring_exact = 2.0 * std::sqrt(spring_scene.spring_mass->mass / spring_scene.spring_mass->stiffness);
  const std::vector<double> spring_u0 = spring.u0;
  const SystemStudy s1 = study("spring", std::move(spring), spring_u0, spring_exact, ctx, r);

  // 2. Lumped-mass bar: 2/omega_max from an independent eigen-solve.
  const Scene bar_scene = read_scene(ctx.case_dir / "bar.toml");
  const BarModes modes = bar_modes(*bar_scene.bar);
  std::vector<double> bar_u0 = modes.highest_mode;
  for (double& u : bar_u0) u *= bar_scene.bar->amplitude;
  const SystemStudy s2 = study("bar", build_model(bar_scene), bar_u0, modes.critical_step, ctx, r);
  const std::size_t bar_dofs = s2.dofs;

  // 3. The bar through the whole run pipeline (HDF5/XDMF snapshots, series, run.json) at 0.98
  // of its measured critical step; its series is the regression reference.
  RunOptions opts;
  opts.quiet = ctx.quiet;
  opts.threads = ctx.threads;
  opts.out_dir = ctx.report_dir / "bar_run_0.98";
  opts.dt_override = 0.98 * s2.measured;
  const RunSummary run = run_scene(bar_scene, opts);
  std::filesystem::copy_file(opts.out_dir / "series.csv", ctx.report_dir / "regression" / "bar_series.csv",
                             std::filesystem::copy_options::overwrite_existing);
  r.regression.push_back({"bar_series", 1e-9, 1e-12});
  r.state_hash = run.state_hash;
  r.threads = run.threads;
  r.steps = run.steps;
  r.particles = static_cast<long>(bar_dofs);

  // 4. And at 1.02: the run must stop as unstable (exit code 3) and leave its last good state.
  RunOptions bad = opts;
  bad.out_dir = ctx.report_dir / "bar_run_1.02";
  bad.dt_override = 1.02 * s2.measured;
  double contract = 0.0;
  try {
    (void)run_scene(bar_scene, bad);
    r.notes.push_back("the run at 1.02 dt_crit completed: its instability was not detected");
  } catch (const Error& e) {
    const nlohmann::json rec = read_json(bad.out_dir / "run.json");
    const bool snapshot_written = std::filesystem::exists(bad.out_dir / "snapshots" / "snapshots.xdmf");
    if (e.exit_code() == 3 && rec.value("status", "") == "unstable" && snapshot_written) contract = 1.0;
    r.notes.push_back(std::string("bar at 1.02 dt_crit through `sphfdem run`: ") + e.what());
  }
  r.metrics.push_back({"bar_unstable_run_stops_with_last_good_state", contract, 1.0, 0.0, 0.0, "abs", "1", "exact",
                       "the 1.02 dt_crit run stops with exit code 3, run.json status unstable, last good snapshot"});

  for (const SystemStudy* s : {&s1, &s2}) {
    char margin[64];
    std::snprintf(margin, sizeof margin, "%.4g%%", 100.0 * (1.0 - s->estimate / s->measured));
    r.notes.push_back(s->label + ": exact 2/omega_max " + seconds(s->exact) + ", measured " + seconds(s->measured) +
                      ", solver estimate " + seconds(s->estimate) + " (margin " + margin + "), default step " +
                      seconds(s->used));
  }
  r.notes.push_back("growth runs start from a single mode (the spring's only mode; the bar's highest, from the "
                    "independent eigen-solve); the full-pipeline bar runs start from the scene's random field");

  // 5. Plots: amplification against dt / dt_exact, and the envelopes at 0.98 and 1.02.
  Plot sweep;
  sweep.file = "amplification_vs_dt.png";
  sweep.title = "growth of max|u| over 10^4 steps against the exact critical step 2/omega_max";
  sweep.xlabel = "dt / (2 / omega_max)";
  sweep.ylabel = "max |u| / max |u| over the first 1000 steps";
  sweep.logy = true;
  sweep.extra = {"set arrow from first 1, graph 0 to first 1, graph 1 nohead dt 2 lw 2",
                 "set label 'exact critical step' at first 1.005, graph 0.9",
                 "set arrow from graph 0, first 10 to graph 1, first 10 nohead dt 3",
                 "set arrow from first " + std::to_string(s2.estimate / s2.exact) + ", graph 0 to first " +
                     std::to_string(s2.estimate / s2.exact) + ", graph 0.5 nohead lc rgb 'dark-green' lw 2",
                 "set label 'bar estimate (Eq. 32)' right at first " + std::to_string(s2.estimate / s2.exact - 0.002) + ", graph 0.45"};
  sweep.series = {{"sweep_spring.csv", "dt_over_exact", "max_growth", "spring-mass", "linespoints pt 6 ps 2"},
                  {"sweep_bar.csv", "dt_over_exact", "max_growth", "lumped bar, 40 elements", "linespoints pt 2 ps 1"}};
  r.plots.push_back(sweep);
  Plot env;
  env.file = "envelope_growth.png";
  env.title = "max|u| at 0.98 and 1.02 of the measured critical step";
  env.xlabel = "step";
  env.ylabel = "max |u| / max |u| over the first 1000 steps";
  env.logy = true;
  env.series = {{"growth_spring_098.csv", "step", "envelope_ratio", "spring, 0.98", "lines"},
                {"growth_spring_102.csv", "step", "envelope_ratio", "spring, 1.02", "lines"},
                {"growth_bar_098.csv", "step", "envelope_ratio", "bar, 0.98", "lines"},
                {"growth_bar_102.csv", "step", "envelope_ratio", "bar, 1.02", "lines"}};
  r.plots.push_back(env);
  return r;
}

}  // namespace sphfdem::verification
