// hugoniot_eos, dynamic part: a piston at Up drives a column of Us-Up material at rest; the
// shock it launches must move at Us = c0 + s Up and leave rho1 = rho0 Us/(Us - Up) and
// p1 = rho0 Us Up behind it (the Rankine-Hugoniot jump conditions).
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "core/error.hpp"
#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "hugoniot_eos/piston_shock.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

struct Column {
  std::vector<double> x, rho, p;  // per bin of width dp along x: mean density and pressure
};

Column bin_fluid(const std::filesystem::path& snap, double x0, double dp, int bins) {
  const auto pos = read_hdf5_dataset(snap, "/nodes/position").values;
  const auto rho = read_hdf5_dataset(snap, "/nodes/density").values;
  const auto p = read_hdf5_dataset(snap, "/nodes/pressure").values;
  const auto wall = read_hdf5_dataset(snap, "/nodes/wall").values;
  std::vector<double> sr(bins, 0.0), sp(bins, 0.0);
  std::vector<long> n(bins, 0);
  for (std::size_t i = 0; i < wall.size(); ++i) {
    if (wall[i] != 0.0) continue;
    const long b = static_cast<long>(std::floor((pos[3 * i] - x0) / dp));
    if (b < 0 || b >= bins) continue;
    sr[b] += rho[i], sp[b] += p[i], ++n[b];
  }
  Column c;
  for (int b = 0; b < bins; ++b) {
    if (n[b] == 0) continue;
    c.x.push_back(x0 + (b + 0.5) * dp);
    c.rho.push_back(sr[b] / n[b]);
    c.p.push_back(sp[b] / n[b]);
  }
  return c;
}

// The foremost position where the density falls through `level` (the shock front).
double front(const Column& c, double level) {
  for (std::size_t k = c.x.size() - 1; k > 0; --k) {
    if (c.rho[k - 1] >= level && c.rho[k] < level) {
      const double f = (c.rho[k - 1] - level) / (c.rho[k - 1] - c.rho[k]);
      return c.x[k - 1] + f * (c.x[k] - c.x[k - 1]);
    }
  }
  return NAN;
}

}  // namespace

Metric post_shock_density_jump_metric(double rho_measured, double rho0, double rho1) {
  // 2 %, as the shock speed: both come from the same jump conditions, and the pressure (3 %) is
  // the jump times c^2 to first order. Measured: 0.27 % at dp = 1 mm (README.md).
  Metric m{"post_shock_density_jump", rho_measured - rho0, rho1 - rho0, 0.0, 0.02, "rel", "kg/m^3", "analytic",
           "mean density over the plateau at 0.4 ms minus rho0, against rho1 - rho0 = rho0 Up / (Us - Up)"};
  return gate(m);
}

void add_piston_shock(const CaseContext& ctx, CaseResult& r) {
  const Scene scene = read_scene(ctx.case_dir / "piston.toml");
  const MaterialParams& m = *scene.material;
  const double up = scene.wall_boxes.at(0).velocity[0];
  const double rho0 = m.reference_density, us = m.sound_speed + m.us_up_slope * up;
  const double rho1 = rho0 * us / (us - up), p1 = rho0 * us * up;

  const RunOptions o = case_run_options(ctx, ctx.report_dir / "runs" / "piston");
  const RunSummary run = run_scene(scene, o);

  const auto snaps = snapshots_by_time(o.out_dir);
  const double t1 = 2.0e-4, t2 = 4.0e-4, dp = scene.sph->dp, h = scene.sph->h_over_dp * dp;
  auto at = [&](double t) { return snapshot_at(snaps, t); };
  const int bins = static_cast<int>(std::lround(1.0 / dp)) + 2;
  const Column c1 = bin_fluid(at(t1), 0.0, dp, bins), c2 = bin_fluid(at(t2), 0.0, dp, bins);
  const double level = 0.5 * (rho0 + rho1);
  const double x1 = front(c1, level), x2 = front(c2, level);
  const double us_measured = (x2 - x1) / (t2 - t1);

  // The plateau: from 6h ahead of the piston to 6h behind the front, clear of both transitions.
  const double piston = up * t2;
  double sr = 0.0, sp = 0.0;
  long n = 0;
  for (std::size_t k = 0; k < c2.x.size(); ++k) {
    if (c2.x[k] > piston + 6.0 * h && c2.x[k] < x2 - 6.0 * h) sr += c2.rho[k], sp += c2.p[k], ++n;
  }
  const double rho_measured = n ? sr / n : NAN, p_measured = n ? sp / n : NAN;

  r.metrics.push_back({"shock_speed", us_measured, us, 0.0, 0.02, "rel", "m/s", "analytic",
                       "front (density at (rho0 + rho1)/2) between 0.2 and 0.4 ms; Us = c0 + s Up"});
  r.metrics.push_back(post_shock_density_jump_metric(rho_measured, rho0, rho1));
  r.metrics.push_back({"post_shock_pressure", p_measured, p1, 0.0, 0.03, "rel", "Pa", "analytic",
                       "mean over the plateau at 0.4 ms; p1 = rho0 Us Up"});

  std::vector<std::vector<double>> rows, exact;
  for (std::size_t k = 0; k < c2.x.size(); ++k) rows.push_back({c2.x[k], c2.p[k], c2.rho[k]});
  write_csv(ctx.report_dir / "piston_profile.csv", {"x [m]", "p [Pa]", "rho [kg/m^3]"}, rows);
  // The key numbers for regression: a change of the shock's speed or jump shows here even
  // where it stays inside the analytic gates.
  write_csv(ctx.report_dir / "regression" / "piston_shock.csv",
            {"front_0.2ms [m]", "front_0.4ms [m]", "shock_speed [m/s]", "plateau_density [kg/m^3]",
             "plateau_pressure [Pa]"},
            {{x1, x2, us_measured, rho_measured, p_measured}});
  r.regression.push_back({"piston_shock", 1e-9, 0.0});
  const double xs = us * t2;
  exact = {{0.0, p1}, {piston, p1}, {xs, p1}, {xs, 0.0}, {1.0, 0.0}};
  write_csv(ctx.report_dir / "piston_exact.csv", {"x [m]", "p [Pa]"}, exact);
  Plot plot;
  plot.file = "piston_pressure.png";
  plot.title = "piston-driven shock at 0.4 ms: SPH pressure against the Rankine-Hugoniot step";
  plot.xlabel = "x [m]";
  plot.ylabel = "pressure [Pa]";
  plot.series = {{"piston_exact.csv", "x [m]", "p [Pa]", "exact (Us = " + std::to_string(us).substr(0, 6) + " m/s)", "lines"},
                 {"piston_profile.csv", "x [m]", "p [Pa]", "SPH (bin means)", "points pt 7 ps 0.6"}};
  r.plots.push_back(plot);
  char note[300];
  std::snprintf(note, sizeof note,
                "piston: front at %.5f m (0.2 ms) and %.5f m (0.4 ms); plateau of %ld bins; %ld fluid particles, "
                "%ld steps, %.2f s",
                x1, x2, n, run.record.value("fluid_particles", 0L), run.steps, run.wall_s);
  r.notes.push_back(note);
  std::string fronts = "piston: front positions";
  for (double t : {1e-4, 2e-4, 3e-4, 4e-4}) {
    char b[64];
    std::snprintf(b, sizeof b, " %.5f m at %.1f ms (exact %.5f);", front(bin_fluid(at(t), 0.0, dp, bins), level), t * 1e3, us * t);
    fronts += b;
  }
  r.notes.push_back(fronts);
  r.steps = run.steps;
  r.threads = run.threads;
}

}  // namespace sphfdem::verification
