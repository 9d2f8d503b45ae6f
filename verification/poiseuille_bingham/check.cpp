// poiseuille_bingham: plane channel flow between no-slip walls at y = +-H, periodic along x and
// z, driven by a body force. References (closed forms, see README.md):
//  - Newtonian: the steady parabola u = G (H^2 - y^2) / (2 mu), and the start-up series of
//    Morris, Fox & Zhu 1997 (J. Comput. Phys. 136:214, Eq. 22) at four times;
//  - Bingham, Bao et al. 2023 Eq. 21 with n = 1: the two-zone profile of DESIGN.md §6.
// Each flow runs at three resolutions; gates are the relative L2 error at the finest one and
// the convergence order fitted over all three.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "io/json_file.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

constexpr int rows_per_resolution[] = {10, 20, 40};

// Overrides that set the resolution: N rows of fluid across 2H, periodic lengths of 8 dp (just
// above 3 kernel supports at h = 1.3 dp), walls 3 dp thick (more than one support).
SceneOverrides resolution(double half_width, int rows) {
  const double dp = 2.0 * half_width / rows, lx = 8.0 * dp, wall = 3.0 * dp, H = half_width;
  const auto num = toml_number;
  const auto vec = toml_vec3;
  return {"sph.dp=" + num(dp),
          "domain.min=" + vec(0.0, -H - wall, 0.0),
          "domain.max=" + vec(lx, H + wall, lx),
          "fluid_box.0.min=" + vec(0.0, -H, 0.0),
          "fluid_box.0.max=" + vec(lx, H, lx),
          "wall_box.0.min=" + vec(0.0, -H - wall, 0.0),
          "wall_box.0.max=" + vec(lx, -H, lx),
          "wall_box.1.min=" + vec(0.0, H, 0.0),
          "wall_box.1.max=" + vec(lx, H + wall, lx)};
}

struct Profile {
  std::vector<double> y, u;  // row centre [m], mean x-velocity of the row's fluid particles [m/s]
  double time = 0.0;
};

// The fluid's velocity profile in a snapshot: particles binned by their lattice row.
Profile read_profile(const std::filesystem::path& snapshot, double half_width, int rows) {
  const Hdf5Array pos = read_hdf5_dataset(snapshot, "/nodes/position");
  const Hdf5Array vel = read_hdf5_dataset(snapshot, "/nodes/velocity");
  const Hdf5Array wall = read_hdf5_dataset(snapshot, "/nodes/wall");
  const double dp = 2.0 * half_width / rows;
  std::vector<double> sum(rows, 0.0);
  std::vector<long> count(rows, 0);
  for (std::size_t i = 0; i < wall.values.size(); ++i) {
    if (wall.values[i] != 0.0) continue;
    const long r = std::clamp(static_cast<long>(std::floor((pos.values[3 * i + 1] + half_width) / dp)), 0L,
                              static_cast<long>(rows) - 1);
    sum[r] += vel.values[3 * i];
    ++count[r];
  }
  Profile p;
  p.time = read_hdf5_dataset(snapshot, "/time").values.at(0);
  for (int r = 0; r < rows; ++r) {
    p.y.push_back(-half_width + (r + 0.5) * dp);
    p.u.push_back(count[r] ? sum[r] / count[r] : NAN);
  }
  return p;
}

double l2_relative(const Profile& p, double (*exact)(double, const void*), const void* ctx) {
  double num2 = 0.0, den2 = 0.0;
  for (std::size_t k = 0; k < p.y.size(); ++k) {
    const double e = exact(p.y[k], ctx);
    num2 += (p.u[k] - e) * (p.u[k] - e);
    den2 += e * e;
  }
  return std::sqrt(num2 / den2);
}

// Least-squares slope of log(error) against log(dp).
double fitted_order(const std::vector<double>& dp, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(dp.size());
  for (std::size_t i = 0; i < dp.size(); ++i) {
    const double x = std::log(dp[i]), y = std::log(err[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

struct Newtonian {
  double H, G_over_mu, nu, accel;
};
double newtonian_steady(double y, const void* c) {
  const auto* n = static_cast<const Newtonian*>(c);
  return 0.5 * n->G_over_mu * (n->H * n->H - y * y);
}
// Morris et al. 1997, Eq. 22, with y measured from the lower wall and L = 2H.
double morris_series(double y, double t, const Newtonian& n) {
  const double L = 2.0 * n.H, s = y + n.H, pi = std::numbers::pi;
  double u = n.accel / (2.0 * n.nu) * s * (L - s);
  for (int k = 0; k < 200; ++k) {
    const double m = 2.0 * k + 1.0;
    u -= 4.0 * n.accel * L * L / (n.nu * pi * pi * pi * m * m * m) * std::sin(pi * s * m / L) *
         std::exp(-m * m * pi * pi * n.nu * t / (L * L));
  }
  return u;
}

struct Bingham {
  double H, G, tau0, eta0, k;
};
// The closed form's parameters of a channel scene of half-width H.
Bingham bingham_of(const Scene& scene, double H) {
  const MaterialParams& m = *scene.material;
  return {H, scene.sph->body_acceleration[0] * m.reference_density, m.yield_stress, m.eta0, m.consistency};
}
double bingham_steady(double y, const void* c) {
  const auto* b = static_cast<const Bingham*>(c);
  const double a = std::fabs(y), y0 = b->tau0 / b->G, gc = b->tau0 / b->eta0;
  auto outer = [&](double s) {
    return gc * (b->H - s) + b->G * (b->H * b->H - s * s) / (2.0 * b->k) - b->tau0 * (b->H - s) / b->k;
  };
  if (a >= y0) return outer(a);
  return outer(y0) + b->G * (y0 * y0 - a * a) / (2.0 * b->eta0);
}

struct Study {
  std::vector<double> dp, error, wall_s;
  std::vector<long> particles, steps;
  std::vector<Profile> finals;
  std::string hash;
  int threads = 0;
};

Study run_study(const std::string& label, const std::filesystem::path& scene_file, double half_width,
                double (*exact)(double, const void*), const void* ctx, const CaseContext& cctx) {
  Study s;
  for (int rows : rows_per_resolution) {
    const Scene scene = read_scene(scene_file, SceneUse::run, resolution(half_width, rows));
    const RunOptions o = case_run_options(cctx, cctx.report_dir / "runs" / (label + "_" + std::to_string(rows)));
    const RunSummary run = run_scene(scene, o);
    const auto snaps = snapshots_by_time(o.out_dir);
    Profile p = read_profile(snaps.rbegin()->second, half_width, rows);
    s.dp.push_back(2.0 * half_width / rows);
    s.error.push_back(l2_relative(p, exact, ctx));
    s.wall_s.push_back(run.wall_s);
    s.particles.push_back(run.record.value("fluid_particles", 0L));
    s.steps.push_back(run.steps);
    s.finals.push_back(std::move(p));
    s.hash = run.state_hash;
    s.threads = run.threads;
  }
  return s;
}

void profile_csv(const std::filesystem::path& path, const Profile& p, double (*exact)(double, const void*),
                 const void* ctx) {
  std::vector<std::vector<double>> rows;
  for (std::size_t k = 0; k < p.y.size(); ++k) rows.push_back({p.y[k], p.u[k], exact(p.y[k], ctx)});
  write_csv(path, {"y [m]", "u_sph [m/s]", "u_exact [m/s]"}, rows);
}

void exact_csv(const std::filesystem::path& path, double H, double (*exact)(double, const void*), const void* ctx) {
  std::vector<std::vector<double>> rows;
  for (int k = 0; k <= 200; ++k) {
    const double y = -H + 2.0 * H * k / 200.0;
    rows.push_back({y, exact(y, ctx)});
  }
  write_csv(path, {"y [m]", "u_exact [m/s]"}, rows);
}

void add_study_metrics(const std::string& label, const Study& s, CaseResult& r) {
  r.metrics.push_back({label + "_L2_rel_error_finest", s.error.back(), 0.0, 0.0, 0.01, "max", "1", "analytic",
                       "relative L2 error of the steady profile at " + std::to_string(rows_per_resolution[2]) +
                           " rows across the channel"});
  r.metrics.push_back({label + "_convergence_order", fitted_order(s.dp, s.error), 0.0, 0.0, 1.5, "min", "1",
                       "analytic", "least-squares slope of log(L2 error) against log(dp) over 10, 20, 40 rows"});
  for (std::size_t i = 0; i < s.dp.size(); ++i) {
    char b[200];
    std::snprintf(b, sizeof b, "%s: %d rows (dp = %.3g m), %ld fluid particles, %ld steps, L2 error %.3e, %.2f s",
                  label.c_str(), rows_per_resolution[i], s.dp[i], s.particles[i], s.steps[i], s.error[i], s.wall_s[i]);
    r.notes.push_back(b);
  }
}

}  // namespace

CaseResult run_poiseuille_bingham(const CaseContext& ctx) {
  CaseResult r;
  r.description = "plane Poiseuille flow, Newtonian and Bingham (Eq. 21), against closed forms";

  // 1. Newtonian: steady parabola at three resolutions, start-up at the finest.
  const Scene newt_scene = read_scene(ctx.case_dir / "newtonian.toml");
  const MaterialParams& nm = *newt_scene.material;
  const double H_n = 0.5e-3;
  const Newtonian newt{H_n, newt_scene.sph->body_acceleration[0] * nm.reference_density / nm.dynamic_viscosity,
                       nm.dynamic_viscosity / nm.reference_density, newt_scene.sph->body_acceleration[0]};
  const Study ns = run_study("newtonian", ctx.case_dir / "newtonian.toml", H_n, newtonian_steady, &newt, ctx);
  add_study_metrics("newtonian", ns, r);

  const int fine = rows_per_resolution[2];
  const auto snaps = snapshots_by_time(ctx.report_dir / "runs" / ("newtonian_" + std::to_string(fine)));
  double worst_startup = 0.0;
  std::vector<std::vector<double>> startup_rows;
  const std::vector<double> times = {0.05, 0.1, 0.2, 0.5};
  for (double t : times) {
    const Profile p = read_profile(snapshot_at(snaps, t), H_n, fine);
    double num2 = 0.0, den2 = 0.0;
    for (std::size_t k = 0; k < p.y.size(); ++k) {
      const double e = morris_series(p.y[k], p.time, newt);
      num2 += (p.u[k] - e) * (p.u[k] - e), den2 += e * e;
      startup_rows.push_back({t, p.y[k], p.u[k], e});
    }
    worst_startup = std::max(worst_startup, std::sqrt(num2 / den2));
  }
  write_csv(ctx.report_dir / "newtonian_startup.csv", {"t [s]", "y [m]", "u_sph [m/s]", "u_series [m/s]"},
            startup_rows);
  r.metrics.push_back({"newtonian_startup_L2_rel_error_max", worst_startup, 0.0, 0.0, 0.02, "max", "1", "analytic",
                       "worst relative L2 error against the series of Morris et al. 1997 at t = 0.05, 0.1, 0.2, 0.5 s (40 rows)"});

  // 2. Bingham with the paper's parameter shape (eta0 < k).
  const double H_b = 1.0e-3;
  const Bingham bing = bingham_of(read_scene(ctx.case_dir / "bingham_paper.toml"), H_b);
  const Study bs = run_study("bingham_paper", ctx.case_dir / "bingham_paper.toml", H_b, bingham_steady, &bing, ctx);
  add_study_metrics("bingham_paper", bs, r);

  // 3. Near-ideal Bingham plug (eta0 = 1000 k), viscous term implicit.
  const Bingham plug = bingham_of(read_scene(ctx.case_dir / "bingham_plug.toml"), H_b);
  const Study gs = run_study("bingham_plug", ctx.case_dir / "bingham_plug.toml", H_b, bingham_steady, &plug, ctx);
  add_study_metrics("bingham_plug", gs, r);

  // 4. Curves for the report.
  for (std::size_t i = 0; i < ns.finals.size(); ++i) {
    profile_csv(ctx.report_dir / ("newtonian_profile_" + std::to_string(rows_per_resolution[i]) + ".csv"), ns.finals[i],
                newtonian_steady, &newt);
    profile_csv(ctx.report_dir / ("bingham_profile_" + std::to_string(rows_per_resolution[i]) + ".csv"), bs.finals[i],
                bingham_steady, &bing);
    profile_csv(ctx.report_dir / ("plug_profile_" + std::to_string(rows_per_resolution[i]) + ".csv"), gs.finals[i],
                bingham_steady, &plug);
  }
  exact_csv(ctx.report_dir / "newtonian_exact.csv", H_n, newtonian_steady, &newt);
  exact_csv(ctx.report_dir / "bingham_exact.csv", H_b, bingham_steady, &bing);
  exact_csv(ctx.report_dir / "plug_exact.csv", H_b, bingham_steady, &plug);
  std::vector<std::vector<double>> wp;
  for (std::size_t i = 0; i < ns.dp.size(); ++i)
    wp.push_back({ns.wall_s[i], ns.error[i], bs.wall_s[i], bs.error[i], gs.wall_s[i], gs.error[i]});
  write_csv(ctx.report_dir / "work_precision.csv",
            {"newtonian_wall [s]", "newtonian_error", "bingham_wall [s]", "bingham_error", "plug_wall [s]", "plug_error"},
            wp);
  // Fine steady profiles as the regression series.
  auto regression_csv = [&](const std::string& name, const Profile& p) {
    std::vector<std::vector<double>> reg;
    for (std::size_t k = 0; k < p.y.size(); ++k) reg.push_back({p.y[k], p.u[k]});
    write_csv(ctx.report_dir / "regression" / (name + ".csv"), {"y [m]", "u [m/s]"}, reg);
  };
  regression_csv("newtonian_profile", ns.finals.back());
  regression_csv("bingham_profile", bs.finals.back());
  regression_csv("plug_profile", gs.finals.back());
  r.regression.push_back({"newtonian_profile", 1e-9, 1e-15});
  r.regression.push_back({"bingham_profile", 1e-9, 1e-12});
  r.regression.push_back({"plug_profile", 1e-9, 1e-12});

  auto profile_plot = [&](const std::string& flow, const std::string& title) {
    Plot p;
    p.file = flow + "_profiles.png";
    p.title = title;
    p.xlabel = "y [m]";
    p.ylabel = "u [m/s]";
    p.series = {{flow + "_exact.csv", "y [m]", "u_exact [m/s]", "analytic", "lines"}};
    for (int rows : rows_per_resolution)
      p.series.push_back({flow + "_profile_" + std::to_string(rows) + ".csv", "y [m]", "u_sph [m/s]",
                          "SPH, " + std::to_string(rows) + " rows", "points"});
    return p;
  };
  r.plots.push_back(profile_plot("newtonian", "Newtonian Poiseuille flow: steady profiles against u = G (H^2 - y^2) / (2 mu)"));
  Plot pb = profile_plot("bingham", "Bingham (Eq. 21: tau0 120 Pa, eta0 1.5 Pa s, k 4 Pa s) against the two-zone profile");
  pb.extra = {"set arrow from first -5e-4, graph 0 to first -5e-4, graph 1 nohead dt 2",
              "set arrow from first 5e-4, graph 0 to first 5e-4, graph 1 nohead dt 2",
              "set label 'yield surface' at first 5.2e-4, graph 0.1"};
  r.plots.push_back(pb);
  Plot pg = profile_plot("plug", "near-ideal plug (Eq. 21: tau0 120 Pa, eta0 = 1000 k = 4000 Pa s), implicit viscosity");
  pg.extra = pb.extra;
  r.plots.push_back(pg);
  Plot ps;
  ps.file = "newtonian_startup.png";
  ps.title = "start-up against the series of Morris et al. 1997 (40 rows), t = 0.05, 0.1, 0.2, 0.5 s";
  ps.xlabel = "y [m]";
  ps.ylabel = "u [m/s]";
  ps.series = {{"newtonian_startup.csv", "y [m]", "u_series [m/s]", "series solution", "points pt 6 ps 1.5"},
               {"newtonian_startup.csv", "y [m]", "u_sph [m/s]", "SPH", "points pt 2"}};
  r.plots.push_back(ps);
  Plot pw;
  pw.file = "work_precision.png";
  pw.title = "work-precision: L2 error of the steady profile against wall time (10, 20, 40 rows)";
  pw.xlabel = "wall time [s]";
  pw.ylabel = "relative L2 error";
  pw.logx = pw.logy = true;
  pw.series = {{"work_precision.csv", "newtonian_wall [s]", "newtonian_error", "Newtonian", "linespoints pt 6"},
               {"work_precision.csv", "bingham_wall [s]", "bingham_error", "Bingham (paper)", "linespoints pt 2"},
               {"work_precision.csv", "plug_wall [s]", "plug_error", "Bingham plug, implicit", "linespoints pt 4"}};
  r.plots.push_back(pw);

  r.state_hash = bs.hash;
  r.particles = bs.particles.back();
  r.steps = bs.steps.back();
  r.threads = bs.threads;
  return r;
}

}  // namespace sphfdem::verification
