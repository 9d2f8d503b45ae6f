// granular_closed_forms: the Drucker-Prager soil of issue 17 (Bui et al. 2008,
// sph/granular_flow.hpp) against closed forms, before any experiment. This first part is the
// oedometer: a layer 1 m deep under its own weight on a rigid floor, periodic across, so that
// every particle is in uniaxial strain. Brought to rest by dynamic relaxation ([sph]
// velocity_damping), the elastic soil must carry
//  - the lateral stress ratio K0 = sigma_xx / sigma_zz = nu / (1 - nu) (gate 2 %, issue 17);
//  - its weight: sigma_zz(z) = -rho g (H - z) through the depth (gate 2 % in L2 over the
//    interior), and the floor's force rho g H A (gate 1 %),
// at two resolutions (10 and 20 rows), the gates on the finer. Then Rankine's active pressure
// on a smooth wall moving away (gate 5 % at 20 rows) and an infinite tilted layer at rest below
// the limit of its at-rest state and flowing above it; a layer sliding over a rough bed, braked
// at the soil's strength in simple shear on a no-slip bed and at mu g or that strength, whichever
// is smaller, on a Coulomb bed. The extended part (verify --extended)
// measures the column collapse against Lube et al. 2005, not yet a gate. See README.md.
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

constexpr double depth = 1.0;  // m, the layer
constexpr double g = 9.81;     // m/s^2

// alpha_phi of the plane-strain cone matched to Mohr-Coulomb (Bui 2008 Eq. 24), phi in radians.
double plane_strain_alpha(double phi) {
  const double t = std::tan(phi);
  return t / std::sqrt(9.0 + 12.0 * t * t);
}

struct OedometerRun {
  double dp = 0.0, k0 = 0.0, k0_y = 0.0, sigma_l2 = 0.0, floor_force = 0.0, weight = 0.0, max_speed = 0.0;
  double wall_s = 0.0;
  long steps = 0, particles = 0;
  int threads = 0;
  std::string hash;
  std::vector<std::vector<double>> profile;  // z, sigma_xx, sigma_zz, closed-form sigma_zz, K0 sigma_zz
};

OedometerRun run_oedometer(const CaseContext& ctx, double dp, double nu) {
  // The layer is 8 dp wide (at least 3 kernel supports, the periodic grid's minimum).
  const double width = 8.0 * dp;
  const SceneOverrides o = {"sph.dp=" + toml_number(dp),
                            "domain.min=" + toml_vec3(0.0, 0.0, -4.0 * dp),
                            "domain.max=" + toml_vec3(width, width, depth + 0.3),
                            "fluid_box.0.max=" + toml_vec3(width, width, depth),
                            "wall_box.0.max=" + toml_vec3(width, width, 0.0),
                            "wall_box.0.min=" + toml_vec3(0.0, 0.0, -3.0 * dp)};
  const Scene scene = read_scene(ctx.case_dir / "oedometer.toml", SceneUse::run, o);
  char label[32];
  std::snprintf(label, sizeof label, "oedometer_dp%.3g", dp);
  const RunSummary run = run_scene(scene, case_run_options(ctx, ctx.report_dir / "runs" / label));
  OedometerRun r;
  r.dp = dp, r.wall_s = run.wall_s, r.steps = run.steps, r.threads = run.threads, r.hash = run.state_hash;
  const double rho0 = scene.material->reference_density;
  const auto last = snapshot_at(snapshots_by_time(run.out_dir), scene.run.end_time);
  const auto x = read_hdf5_dataset(last, "/nodes/position").values;
  const auto sxx = read_hdf5_dataset(last, "/nodes/stress_xx").values;
  const auto syy = read_hdf5_dataset(last, "/nodes/stress_yy").values;
  const auto szz = read_hdf5_dataset(last, "/nodes/stress_zz").values;
  const auto v = read_hdf5_dataset(last, "/nodes/velocity").values;
  // The interior: 0.2 H to 0.8 H, away from the floor's and the free surface's kernel truncation.
  double k0 = 0.0, k0y = 0.0, err2 = 0.0, ref2 = 0.0;
  long n = 0;
  const double k0_exact = nu / (1.0 - nu);
  for (std::size_t i = 0; i < sxx.size(); ++i) {
    const double z = x[3 * i + 2];
    if (z > 0.0) ++r.particles;  // the snapshot holds the floor's particles too
    r.max_speed = std::max(r.max_speed, std::sqrt(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]));
    // The weight above a particle's centre, as the lattice put it: the column above z.
    const double exact = -rho0 * g * (depth - z);
    if (z > 0.0 && x[3 * i] < 0.5 * dp + 1e-9 && x[3 * i + 1] < 0.5 * dp + 1e-9)
      r.profile.push_back({z, sxx[i], szz[i], exact, k0_exact * exact});
    if (z < 0.2 * depth || z > 0.8 * depth) continue;
    k0 += sxx[i] / szz[i], k0y += syy[i] / szz[i], ++n;
    err2 += (szz[i] - exact) * (szz[i] - exact), ref2 += exact * exact;
  }
  SPHFDEM_VERIFY(n > 0, "oedometer: no particle in the interior");
  std::sort(r.profile.begin(), r.profile.end());
  r.k0 = k0 / n, r.k0_y = k0y / n, r.sigma_l2 = std::sqrt(err2 / ref2);
  // The floor's mean force over the last 0.2 s (the series' force_floor_z is the soil's on it).
  const CsvTable s = read_csv(run.out_dir / "series.csv");
  const auto t = s.values("time [s]"), f = s.values("force_floor_z [N]");
  double sum = 0.0;
  long m = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= scene.run.end_time - 0.2) sum += f[k], ++m;
  r.floor_force = -sum / std::max(m, 1L);
  r.weight = rho0 * g * depth * width * width;
  return r;
}

// Rankine's active earth pressure (rankine_active.toml, README): the front wall's force per unit
// width against 1/2 K_a gamma H^2, K_a = (1 - sin phi) / (1 + sin phi), at `rows` particles over H.
constexpr double rankine_h = 0.2;  // m: the soil's depth (and length)
struct RankineRun {
  int rows = 0;
  double dp = 0.0, force = 0.0, at_rest = 0.0, expected = 0.0, width = 0.0, wall_s = 0.0;
  long steps = 0, particles = 0;
  int threads = 0;
  std::string hash;
  std::vector<std::vector<double>> series;  // t, the wall's displacement, force / (1/2 gamma H^2 B)
};

RankineRun run_rankine(const CaseContext& ctx, int rows) {
  const double dp = rankine_h / rows, width = 8.0 * dp, h = rankine_h;
  const SceneOverrides o = {"sph.dp=" + toml_number(dp),
                            "domain.max=" + toml_vec3(0.4, width, 0.3),
                            "fluid_box.0.max=" + toml_vec3(h, width, h),
                            "wall_box.0.min=" + toml_vec3(-3.0 * dp, 0.0, -3.0 * dp),
                            "wall_box.0.max=" + toml_vec3(0.32, width, 0.0),
                            "wall_box.1.min=" + toml_vec3(-3.0 * dp, 0.0, 0.0),
                            "wall_box.1.max=" + toml_vec3(0.0, width, h + 0.06),
                            "wall_box.2.min=" + toml_vec3(h, 0.0, 0.0),
                            "wall_box.2.max=" + toml_vec3(h + 3.0 * dp, width, h + 0.06)};
  const Scene scene = read_scene(ctx.case_dir / "rankine_active.toml", SceneUse::run, o);
  const RunSummary run = run_scene(scene, case_run_options(ctx, ctx.report_dir / "runs" / ("rankine_rows" + std::to_string(rows))));
  RankineRun r;
  r.rows = rows, r.dp = dp, r.width = width, r.wall_s = run.wall_s, r.steps = run.steps, r.threads = run.threads;
  r.hash = run.state_hash, r.particles = static_cast<long>(run.record["fluid_particles"].get<double>());
  const double phi = scene.material->friction_angle * M_PI / 180.0, gamma = scene.material->reference_density * g;
  const double ka = (1.0 - std::sin(phi)) / (1.0 + std::sin(phi)), thrust = 0.5 * gamma * h * h * width;
  r.expected = ka * thrust;
  const BoxParams& front = scene.wall_boxes[2];
  const CsvTable s = read_csv(run.out_dir / "series.csv");
  const auto t = s.values("time [s]"), f = s.values("force_front_x [N]");
  double end_sum = 0.0, rest_sum = 0.0;
  long end_n = 0, rest_n = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    // The wall's force on the soil is minus the soil's on it: force_front_x is the soil's push.
    if (t[k] >= scene.run.end_time - 0.1) end_sum += f[k], ++end_n;
    if (t[k] >= front.start_time - 0.1 && t[k] < front.start_time) rest_sum += f[k], ++rest_n;
    r.series.push_back({t[k], std::max(0.0, t[k] - front.start_time) * front.velocity[0] * 1e3, f[k] / thrust});
  }
  r.force = end_sum / std::max(end_n, 1L), r.at_rest = rest_sum / std::max(rest_n, 1L) / thrust;
  return r;
}

// The infinite tilted layer (tilted_layer.toml, README): gravity tilted by theta; the layer's
// displacement down the slope over [0.5, 1] s from the series' mean velocity.
struct TiltedRun {
  double theta = 0.0, dp = 0.0, displacement = 0.0, end_speed = 0.0, wall_s = 0.0;
  int rows = 0;
  long steps = 0;
  std::string hash;
};

TiltedRun run_tilted(const CaseContext& ctx, double theta_deg, int rows) {
  const double layer = 0.5, dp = layer / rows, width = 8.0 * dp, th = theta_deg * M_PI / 180.0;
  const SceneOverrides o = {"sph.dp=" + toml_number(dp),
                            "sph.body_acceleration=" + toml_vec3(g * std::sin(th), 0.0, -g * std::cos(th)),
                            "domain.min=" + toml_vec3(0.0, 0.0, -4.0 * dp),
                            "domain.max=" + toml_vec3(width, width, layer + 0.3),
                            "fluid_box.0.max=" + toml_vec3(width, width, layer),
                            "wall_box.0.min=" + toml_vec3(0.0, 0.0, -3.0 * dp),
                            "wall_box.0.max=" + toml_vec3(width, width, 0.0)};
  const Scene scene = read_scene(ctx.case_dir / "tilted_layer.toml", SceneUse::run, o);
  char label[48];
  std::snprintf(label, sizeof label, "tilted_%gdeg_rows%d", theta_deg, rows);
  const RunSummary run = run_scene(scene, case_run_options(ctx, ctx.report_dir / "runs" / label));
  TiltedRun r;
  r.theta = theta_deg, r.dp = dp, r.rows = rows, r.wall_s = run.wall_s, r.steps = run.steps, r.hash = run.state_hash;
  const CsvTable s = read_csv(run.out_dir / "series.csv");
  const auto t = s.values("time [s]"), v = s.values("mean_vx [m/s]");
  for (std::size_t k = 1; k < t.size(); ++k)
    if (t[k - 1] >= 0.5 - 1e-9) r.displacement += 0.5 * (v[k] + v[k - 1]) * (t[k] - t[k - 1]);
  r.end_speed = v.back();
  return r;
}

// The sliding layer (sliding_layer.toml, README): H = 0.05 m released at U0 along x over its bed,
// at `rows` particles over H, artificial viscosity alpha, and a Coulomb bed of friction mu (mu < 0:
// the scene's no-slip bed). Its deceleration: the least-squares slope of the series' mean_vx over
// the rows with 0.2 U0 <= U <= 0.8 U0 (steady sliding: after the release, before the stop), and
// its mean over the first 0.02 s (the release).
constexpr double sliding_h = 0.05, sliding_u0 = 1.0;  // m, m/s: the scene's

struct SlidingRun {
  int rows = 0;
  double alpha = 0.0, mu = -1.0, deceleration = 0.0, release = 0.0, wall_s = 0.0;
  long steps = 0;
  std::string hash, tag;
  std::vector<double> t, u;  // the series' time [s] and mean_vx [m/s]
  // "no-slip" or "Coulomb mu = ..." for the notes and the plot.
  std::string bed() const {
    char b[48] = "no-slip";
    if (mu >= 0.0) std::snprintf(b, sizeof b, "Coulomb mu = %g", mu);
    return b;
  }
};

SlidingRun run_sliding(const CaseContext& ctx, int rows, double alpha, double mu = -1.0) {
  const double dp = sliding_h / rows, width = 8.0 * dp;
  SceneOverrides o = {"sph.dp=" + toml_number(dp),
                      "sph.artificial_viscosity=" + toml_number(alpha),
                      "domain.min=" + toml_vec3(0.0, 0.0, -4.0 * dp),
                      "domain.max=" + toml_vec3(width, width, 2.0 * sliding_h),
                      "fluid_box.0.max=" + toml_vec3(width, width, sliding_h),
                      "wall_box.0.min=" + toml_vec3(0.0, 0.0, -3.0 * dp),
                      "wall_box.0.max=" + toml_vec3(width, width, 0.0)};
  if (mu >= 0.0) o.insert(o.end(), {"wall_box.0.slip=\"coulomb\"", "wall_box.0.friction=" + toml_number(mu)});
  const Scene scene = read_scene(ctx.case_dir / "sliding_layer.toml", SceneUse::run, o);
  char label[64];
  if (mu >= 0.0)
    std::snprintf(label, sizeof label, "sliding_coulomb%g_alpha%g_rows%d", mu, alpha, rows);
  else
    std::snprintf(label, sizeof label, "sliding_noslip_alpha%g_rows%d", alpha, rows);
  const RunSummary run = run_scene(scene, case_run_options(ctx, ctx.report_dir / "runs" / label));
  SlidingRun r;
  r.rows = rows, r.alpha = alpha, r.mu = mu, r.wall_s = run.wall_s, r.steps = run.steps, r.hash = run.state_hash;
  r.tag = label;
  const CsvTable s = read_csv(run.out_dir / "series.csv");
  const auto t = s.values("time [s]"), v = s.values("mean_vx [m/s]");
  r.t = t, r.u = v;
  double n = 0, st = 0, sv = 0, stt = 0, stv = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (v[k] > 0.8 * sliding_u0 || v[k] < 0.2 * sliding_u0) continue;
    n += 1, st += t[k], sv += v[k], stt += t[k] * t[k], stv += t[k] * v[k];
  }
  SPHFDEM_VERIFY(n >= 3, "granular_closed_forms: the sliding layer " << label << " has fewer than 3 rows between 0.2 and 0.8 U0");
  r.deceleration = -(n * stv - st * sv) / (n * stt - st * st);
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= 0.02 - 1e-9) {
      r.release = (v.front() - v[k]) / (t[k] - t.front());
      break;
    }
  return r;
}

// The column collapse of the extended part (README, "the column collapse"): a = 1, L0 = 0.1 m,
// at `rows` particles over H, on the scene's bed (wall particles or a Coulomb surface).
constexpr double collapse_l0 = 0.1, collapse_h = 0.1;  // m: the scenes' column (2 L0 wide)

struct CollapseRun {
  std::string bed, tag;  // the bed for labels; tag names its files: wall_bed_10, coulomb_bed_20, ...
  int rows = 0;
  double dp = 0.0, runout = 0.0, summit = 0.0, last_move = 0.0, wall_s = 0.0;
  long steps = 0, particles = 0;
  std::vector<std::pair<double, double>> front;  // time, (L - L0) / L0 from each snapshot
  std::vector<std::vector<double>> surface;       // x, top of the deposit (final), both in L0
};

CollapseRun run_collapse(const CaseContext& ctx, const std::string& file, const std::string& bed, int rows) {
  const double dp = collapse_h / rows, width = 8.0 * dp;  // the periodic grid's minimum depth
  SceneOverrides o = {"sph.dp=" + toml_number(dp), "domain.min=" + toml_vec3(-0.4, 0.0, -4.0 * dp),
                      "domain.max=" + toml_vec3(0.4, width, 0.2),
                      "fluid_box.0.max=" + toml_vec3(collapse_l0, width, collapse_h)};
  const bool walls = bed != "Coulomb bed";  // a bed of wall particles, no-slip or Coulomb
  if (walls) {
    o.push_back("wall_box.0.min=" + toml_vec3(-0.4, 0.0, -3.0 * dp));
    o.push_back("wall_box.0.max=" + toml_vec3(0.4, width, 0.0));
  }
  const Scene scene = read_scene(ctx.case_dir / file, SceneUse::run, o);
  const std::string bed_tag = bed == "wall particles" ? "wall_bed" : (walls ? "coulomb_walls" : "coulomb_bed");
  const RunSummary run = run_scene(
      scene, case_run_options(ctx, ctx.report_dir / "runs" / ("collapse_" + bed_tag + "_rows" + std::to_string(rows))));
  CollapseRun c;
  c.bed = bed, c.tag = bed_tag + "_" + std::to_string(rows);
  c.rows = rows, c.dp = dp, c.wall_s = run.wall_s, c.steps = run.steps;
  // The deposit's edge and its top in bins one dp wide (harness/case_tools.hpp), out to 0.4 m;
  // the summit is the top of the bin at the wall.
  const auto runout = [&](const SymmetricDeposit& d) { return (d.half_extent - collapse_l0) / collapse_l0; };
  const auto snaps = snapshots_by_time(run.out_dir);
  for (const auto& [t, path] : snaps) c.front.push_back({t, runout(measure_symmetric_deposit(path, dp, 0))});
  const SymmetricDeposit final_deposit =
      measure_symmetric_deposit(snapshot_at(snaps, scene.run.end_time), dp, static_cast<std::size_t>(std::lround(0.4 / dp)));
  c.particles = final_deposit.particles;
  c.runout = runout(final_deposit);
  c.summit = final_deposit.top[0] / collapse_h;
  for (std::size_t b = 0; b < final_deposit.top.size(); ++b)
    if (final_deposit.top[b] > 0.0)
      c.surface.push_back({(b + 0.5) * dp / collapse_l0, final_deposit.top[b] / collapse_l0});
  // How far the front moved over the last snapshot interval (at rest: nothing).
  if (c.front.size() >= 2) c.last_move = (c.front.back().second - c.front[c.front.size() - 2].second) * collapse_l0;
  return c;
}

}  // namespace

CaseResult run_granular_closed_forms(const CaseContext& ctx) {
  CaseResult r;
  r.description = "the Drucker-Prager soil (Bui et al. 2008) against closed forms: K0 in an oedometer, Rankine's "
                  "active pressure, an infinite tilted layer at rest and flowing, a layer sliding over rough beds";
  const Scene base = read_scene(ctx.case_dir / "oedometer.toml");
  const double nu = base.material->poisson_ratio, k0_exact = nu / (1.0 - nu);
  std::vector<OedometerRun> runs;
  for (double dp : {0.1, 0.05}) runs.push_back(run_oedometer(ctx, dp, nu));
  const OedometerRun& fine = runs.back();
  const std::string res = " (dp = " + toml_number(fine.dp) + " m, " + std::to_string(fine.particles) + " particles)";
  r.metrics.push_back({"oedometer_K0", fine.k0, k0_exact, 0.0, 0.02, "rel", "1", "analytic",
                       "mean sigma_xx / sigma_zz between 0.2 H and 0.8 H at rest, against nu / (1 - nu)" + res});
  r.metrics.push_back({"oedometer_K0_y", fine.k0_y, k0_exact, 0.0, 0.02, "rel", "1", "analytic",
                       "the same for sigma_yy" + res});
  r.metrics.push_back({"oedometer_vertical_stress_L2", fine.sigma_l2, 0.0, 0.0, 0.02, "max", "1", "analytic",
                       "relative L2 error of sigma_zz against -rho g (H - z) between 0.2 H and 0.8 H" + res});
  r.metrics.push_back({"oedometer_floor_force", fine.floor_force, fine.weight, 0.0, 0.01, "rel", "N", "analytic",
                       "the floor's mean force over the last 0.2 s against the layer's weight" + res});
  for (const OedometerRun& run : runs) {
    char note[512];
    std::snprintf(note, sizeof note,
                  "oedometer dp = %.3g m: %ld particles, %ld steps, %.1f s on %d threads; K0 %.5f (x), %.5f (y) "
                  "against %.5f (%+.3f %%); sigma_zz L2 error %.4f; floor %.2f N of %.2f N (%+.3f %%); largest speed "
                  "at the end %.2e m/s",
                  run.dp, run.particles, run.steps, run.wall_s, run.threads, run.k0, run.k0_y, k0_exact,
                  100.0 * (run.k0 - k0_exact) / k0_exact, run.sigma_l2, run.floor_force, run.weight,
                  100.0 * (run.floor_force - run.weight) / run.weight, run.max_speed);
    r.notes.push_back(note);
  }
  write_csv(ctx.report_dir / "oedometer_profile.csv",
            {"z_m", "sigma_xx_Pa", "sigma_zz_Pa", "closed_form_sigma_zz_Pa", "closed_form_sigma_xx_Pa"}, fine.profile);
  Plot p;
  p.file = "oedometer.png";
  p.title = "oedometer at rest: stresses through the depth (one column of particles)" + res;
  p.xlabel = "z [m]";
  p.ylabel = "stress [Pa]";
  p.series = {{"oedometer_profile.csv", "z_m", "sigma_zz_Pa", "sigma_zz (SPH)", "points"},
              {"oedometer_profile.csv", "z_m", "closed_form_sigma_zz_Pa", "-rho g (H - z)", "lines"},
              {"oedometer_profile.csv", "z_m", "sigma_xx_Pa", "sigma_xx (SPH)", "points"},
              {"oedometer_profile.csv", "z_m", "closed_form_sigma_xx_Pa", "K0 (-rho g (H - z))", "lines"}};
  r.plots.push_back(p);
  std::vector<std::vector<double>> keys;
  for (const OedometerRun& run : runs)
    keys.push_back({run.dp, static_cast<double>(run.steps), run.k0, run.k0_y, run.sigma_l2, run.floor_force});
  write_csv(ctx.report_dir / "regression" / "oedometer_runs.csv",
            {"dp [m]", "steps [1]", "K0 [1]", "K0_y [1]", "sigma_zz_L2 [1]", "floor_force [N]"}, keys);
  r.regression.push_back({"oedometer_runs", 1e-9, 1e-12});

  // Rankine's active pressure: 10 and 20 rows, the gate on the finer (issue 17: 5 %).
  std::vector<RankineRun> rankine;
  for (int rows : {10, 20}) rankine.push_back(run_rankine(ctx, rows));
  const Scene rk = read_scene(ctx.case_dir / "rankine_active.toml");
  const double phi_rk = rk.material->friction_angle * M_PI / 180.0;
  const double ka = (1.0 - std::sin(phi_rk)) / (1.0 + std::sin(phi_rk));
  const RankineRun& rk_fine = rankine.back();
  r.metrics.push_back({"rankine_active_force", rk_fine.force, rk_fine.expected, 0.0, 0.05, "rel", "N", "analytic",
                       "the smooth front wall's mean force over the last 0.1 s against 1/2 K_a gamma H^2 B, K_a = (1 - sin "
                       "phi) / (1 + sin phi) = " + toml_number(ka) + " (" + std::to_string(rk_fine.rows) + " rows, B = " +
                           toml_number(rk_fine.width) + " m)"});
  std::vector<std::vector<double>> rk_keys;
  Plot prk;
  prk.file = "rankine_active.png";
  prk.title = "Rankine: the front wall's force as it moves away, against K_a (smooth box, phi = 30 deg)";
  prk.xlabel = "wall displacement [mm]";
  prk.ylabel = "F / (1/2 gamma H^2 B)";
  for (const RankineRun& run : rankine) {
    char note[512];
    std::snprintf(note, sizeof note,
                  "rankine %d rows (dp = %.3g m): wall force %.4f N against 1/2 K_a gamma H^2 B = %.4f N (%+.2f %%); at "
                  "rest before the wall moved K = %.4f (K0 = nu / (1 - nu) = %.4f before its return to the cone); %ld "
                  "particles, %ld steps, %.1f s on %d threads",
                  run.rows, run.dp, run.force, run.expected, 100.0 * (run.force - run.expected) / run.expected,
                  run.at_rest, rk.material->poisson_ratio / (1.0 - rk.material->poisson_ratio), run.particles, run.steps,
                  run.wall_s, run.threads);
    r.notes.push_back(note);
    const std::string csv = "rankine_rows" + std::to_string(run.rows) + ".csv";
    write_csv(ctx.report_dir / csv, {"time_s", "wall_displacement_mm", "force_over_thrust"}, run.series);
    prk.series.push_back({csv, "wall_displacement_mm", "force_over_thrust", std::to_string(run.rows) + " rows", "lines"});
    rk_keys.push_back({static_cast<double>(run.rows), static_cast<double>(run.steps), run.force, run.at_rest});
  }
  prk.extra.push_back("set arrow from graph 0, first " + toml_number(ka) + " to graph 1, first " + toml_number(ka) +
                      " nohead dashtype 2 lc rgb 'black'");
  prk.extra.push_back("set label 'K_a' at graph 0.02, first " + toml_number(ka * 0.985));
  r.plots.push_back(prk);
  write_csv(ctx.report_dir / "regression" / "rankine_runs.csv", {"rows [1]", "steps [1]", "force [N]", "at_rest_K [1]"},
            rk_keys);
  r.regression.push_back({"rankine_runs", 1e-9, 1e-12});

  // The infinite tilted layer: at rest below the cone's limit for its at-rest state, flowing above.
  const Scene tl = read_scene(ctx.case_dir / "tilted_layer.toml");
  const double phi_tl = tl.material->friction_angle * M_PI / 180.0, nu_tl = tl.material->poisson_ratio;
  const double alpha = plane_strain_alpha(phi_tl);
  const double k0_tl = nu_tl / (1.0 - nu_tl);
  const double theta_c =
      std::atan(std::sqrt(alpha * alpha * (2.0 * k0_tl + 1.0) * (2.0 * k0_tl + 1.0) - (k0_tl - 1.0) * (k0_tl - 1.0) / 3.0)) *
      180.0 / M_PI;
  std::vector<TiltedRun> tilted = {run_tilted(ctx, 20.0, 10), run_tilted(ctx, 20.0, 20), run_tilted(ctx, 25.0, 10),
                                   run_tilted(ctx, 35.0, 10)};
  const std::string limit = "the at-rest state's limit is " + toml_number(std::round(theta_c * 100.0) / 100.0) +
                            " deg (K0 = " + toml_number(k0_tl) + ", plane-strain cone of phi = " +
                            toml_number(tl.material->friction_angle) + " deg)";
  r.metrics.push_back({"tilted_layer_rest_displacement", std::fabs(tilted[1].displacement) / tilted[1].dp, 0.0, 0.0, 1e-3,
                       "max", "1", "analytic",
                       "|displacement down the slope| over [0.5, 1] s in dp at 20 deg, 20 rows (issue 17: under 1e-3 of "
                       "dp); " + limit});
  r.metrics.push_back({"tilted_layer_flows_25deg", tilted[2].displacement / tilted[2].dp, 0.0, 0.0, 1e-2, "min", "1",
                       "analytic", "displacement over [0.5, 1] s in dp at 25 deg, above the limit: at least ten times the "
                       "rest gate's bound; " + limit});
  r.metrics.push_back({"tilted_layer_flows_35deg", tilted[3].displacement / tilted[3].dp, 0.0, 0.0, 1e-2, "min", "1",
                       "analytic", "the same at 35 deg, above phi"});
  std::vector<std::vector<double>> tl_keys;
  for (const TiltedRun& run : tilted) {
    char note[400];
    std::snprintf(note, sizeof note,
                  "tilted layer %g deg, %d rows (dp = %.3g m): displacement over [0.5, 1] s %.3e m = %.2e dp, mean "
                  "speed at the end %.3e m/s; %ld steps, %.1f s",
                  run.theta, run.rows, run.dp, run.displacement, run.displacement / run.dp, run.end_speed, run.steps,
                  run.wall_s);
    r.notes.push_back(note);
    tl_keys.push_back({run.theta, static_cast<double>(run.rows), static_cast<double>(run.steps), run.displacement});
  }
  write_csv(ctx.report_dir / "regression" / "tilted_runs.csv", {"theta [deg]", "rows [1]", "steps [1]", "displacement [m]"},
            tl_keys);
  r.regression.push_back({"tilted_runs", 1e-9, 1e-15});
  // The sliding layer: the bed holds what the soil can, on a no-slip bed and on a Coulomb one.
  {
    const Scene sl = read_scene(ctx.case_dir / "sliding_layer.toml");
    const double strength = 3.0 * plane_strain_alpha(sl.material->friction_angle * M_PI / 180.0);  // tau / p in simple shear
    const double gate_alpha = sl.sph->artificial_viscosity, below_mu = 0.2, above_mu = 1.0;
    std::vector<SlidingRun> sliding = {run_sliding(ctx, 10, gate_alpha), run_sliding(ctx, 20, gate_alpha),
                                       run_sliding(ctx, 10, gate_alpha, below_mu), run_sliding(ctx, 10, gate_alpha, above_mu),
                                       run_sliding(ctx, 10, 1.0), run_sliding(ctx, 20, 1.0)};
    if (ctx.extended) sliding.push_back(run_sliding(ctx, 40, 1.0));
    const std::string strength_text = toml_number(std::round(strength * 1e4) / 1e4);
    r.metrics.push_back({"sliding_no_slip_deceleration", sliding[1].deceleration, strength * g, 0.0, 0.05, "rel", "m/s^2",
                         "analytic",
                         "the layer's steady deceleration on the no-slip bed, 20 rows, alpha = " + toml_number(gate_alpha) +
                             ": the soil's strength in simple shear, 3 alpha_phi g = " + strength_text + " g"});
    r.metrics.push_back({"sliding_coulomb_below_deceleration", sliding[2].deceleration, below_mu * g, 0.0, 0.03, "rel",
                         "m/s^2", "analytic",
                         "on a Coulomb bed of mu = 0.2 < 3 alpha_phi, 10 rows: the wall slips, mu g"});
    r.metrics.push_back({"sliding_coulomb_above_deceleration", sliding[3].deceleration, strength * g, 0.0, 0.05, "rel",
                         "m/s^2", "analytic",
                         "on a Coulomb bed of mu = 1 > 3 alpha_phi, 10 rows: the soil fails above the wall, so the wall holds no more than the "
                             "soil, 3 alpha_phi g"});
    std::vector<std::vector<double>> sl_keys;
    for (const SlidingRun& run : sliding) {
      // The closed form of this bed: the soil's strength, or the wall's mu where that is smaller.
      const double expected = run.mu >= 0.0 ? std::min(run.mu, strength) : strength;
      char note[480];
      std::snprintf(note, sizeof note,
                    "sliding layer, %s bed, alpha = %g, %d rows: steady deceleration %.4f m/s^2 = %.4f g (%+.1f %% of "
                    "the closed form's %.4f g); over the first 0.02 s %.3f g; %ld steps, %.1f s; state hash %s",
                    run.bed().c_str(), run.alpha, run.rows, run.deceleration, run.deceleration / g,
                    100.0 * (run.deceleration / (expected * g) - 1.0), expected, run.release / g, run.steps, run.wall_s,
                    run.hash.c_str());
      r.notes.push_back(note);
      if (run.rows <= 20)  // the main job's runs
        sl_keys.push_back({static_cast<double>(run.rows), run.alpha, run.mu, static_cast<double>(run.steps), run.deceleration});
    }
    // The plot: each run's mean velocity against the closed forms' straight lines.
    std::vector<std::string> cols = {"time_s", "closed_strength", "closed_mu_below"};
    for (const SlidingRun& run : sliding) cols.push_back(run.tag);
    std::vector<std::vector<double>> rows;
    for (std::size_t k = 0; k < sliding[0].t.size(); ++k) {
      const double t = sliding[0].t[k];
      std::vector<double> row = {t, std::max(0.0, sliding_u0 - strength * g * t), std::max(0.0, sliding_u0 - below_mu * g * t)};
      for (const SlidingRun& run : sliding) row.push_back(k < run.u.size() ? run.u[k] : NAN);
      rows.push_back(row);
    }
    write_csv(ctx.report_dir / "sliding_velocity.csv", cols, rows);
    Plot psl;
    psl.file = "sliding_layer.png";
    psl.title = "a layer sliding over rough beds: its mean velocity against the closed forms";
    psl.xlabel = "t [s]";
    psl.ylabel = "mean velocity [m/s]";
    psl.series.push_back({"sliding_velocity.csv", "time_s", "closed_strength", "closed form, 3 alpha_phi g", "lines"});
    psl.series.push_back({"sliding_velocity.csv", "time_s", "closed_mu_below", "closed form, mu g (mu = 0.2)", "lines"});
    for (const SlidingRun& run : sliding) {
      char label[80];
      std::snprintf(label, sizeof label, "%s, alpha = %g, %d rows", run.bed().c_str(), run.alpha, run.rows);
      psl.series.push_back({"sliding_velocity.csv", "time_s", run.tag, label, "points"});
    }
    psl.extra.push_back("set key inside top right");
    psl.extra.push_back("set yrange [0:1.05]");
    r.plots.push_back(psl);
    write_csv(ctx.report_dir / "regression" / "sliding_runs.csv",
              {"rows [1]", "artificial_viscosity [1]", "bed_friction [1]", "steps [1]", "deceleration [m/s^2]"}, sl_keys);
    r.regression.push_back({"sliding_runs", 1e-9, 1e-12});
  }
  // The extended part: the column collapse against Lube et al. 2005, measured, not a gate
  // (README): 10 and 20 rows on the wall-particle bed and on a Coulomb bed.
  if (ctx.extended) {
    const double lube = 1.2 * collapse_h / collapse_l0;  // (L - L0) / L0 = 1.2 a for a < 2.3
    std::vector<CollapseRun> collapses;
    for (int rows : {10, 20}) {
      collapses.push_back(run_collapse(ctx, "column_collapse.toml", "wall particles", rows));
      collapses.push_back(run_collapse(ctx, "column_collapse_coulomb_bed.toml", "Coulomb bed", rows));
      collapses.push_back(run_collapse(ctx, "column_collapse_coulomb_walls.toml", "Coulomb wall particles", rows));
    }
    std::vector<std::vector<double>> fronts, rows_csv;
    std::vector<std::string> front_cols = {"time_s"};
    for (const CollapseRun& c : collapses) {
      char note[512];
      std::snprintf(note, sizeof note,
                    "extended, column collapse (a = 1, %s, %d rows, dp = %.4g m): (L - L0) / L0 = %.3f against "
                    "Lube et al. 2005's 1.2 a = %.2f (%+.1f %%), summit %.3f H, front moved %.2f mm over the last "
                    "snapshot interval; %ld particles, %ld steps, %.1f s. Not a gate (README)",
                    c.bed.c_str(), c.rows, c.dp, c.runout, lube, 100.0 * (c.runout - lube) / lube, c.summit,
                    1e3 * c.last_move, c.particles, c.steps, c.wall_s);
      r.notes.push_back(note);
      rows_csv.push_back({c.bed == "wall particles" ? 0.0 : (c.bed == "Coulomb bed" ? 1.0 : 2.0), static_cast<double>(c.rows), c.runout, c.summit,
                          static_cast<double>(c.steps)});
    }
    // The fronts share the snapshot times: one table; each deposit's surface a table of its own.
    for (const CollapseRun& c : collapses) front_cols.push_back(c.tag);
    for (std::size_t k = 0; k < collapses[0].front.size(); ++k) {
      std::vector<double> row = {collapses[0].front[k].first};
      for (const CollapseRun& c : collapses) row.push_back(k < c.front.size() ? c.front[k].second : NAN);
      fronts.push_back(row);
    }
    write_csv(ctx.report_dir / "collapse_fronts.csv", front_cols, fronts);
    for (const CollapseRun& c : collapses)
      write_csv(ctx.report_dir / ("collapse_surface_" + c.tag + ".csv"), {"x_over_L0", "top_over_L0"}, c.surface);
    write_csv(ctx.report_dir / "collapse_runs.csv",
              {"bed (0 wall particles, 1 Coulomb surface, 2 Coulomb wall particles) [1]", "rows [1]", "runout_over_L0 [1]", "summit_over_H [1]", "steps [1]"}, rows_csv);
    Plot pf;
    pf.file = "collapse_fronts.png";
    pf.title = "column collapse, a = 1: the front against Lube et al. 2005's final (L - L0) / L0 = 1.2 a";
    pf.xlabel = "t [s]";
    pf.ylabel = "(L - L0) / L0";
    for (const CollapseRun& c : collapses)
      pf.series.push_back({"collapse_fronts.csv", "time_s", c.tag, c.bed + ", " + std::to_string(c.rows) + " rows",
                           "linespoints"});
    r.plots.push_back(pf);
    Plot ps;
    ps.file = "collapse_surface.png";
    ps.title = "column collapse, a = 1: the deposit's top at the end (half the symmetric column)";
    ps.xlabel = "x / L0";
    ps.ylabel = "z / L0";
    for (const CollapseRun& c : collapses)
      ps.series.push_back({"collapse_surface_" + c.tag + ".csv", "x_over_L0", "top_over_L0",
                           c.bed + ", " + std::to_string(c.rows) + " rows", "lines"});
    r.plots.push_back(ps);
  } else {
    r.notes.push_back("the extended part (sphfdem verify granular_closed_forms --extended) adds the column collapse "
                      "against Lube et al. 2005 at 10 and 20 rows on two beds, measured, not a gate (README)");
  }
  r.state_hash = fine.hash;
  r.steps = fine.steps;
  r.particles = fine.particles;
  r.threads = fine.threads;
  return r;
}

}  // namespace sphfdem::verification
