// hydrostatic_wall: water at rest against a wall of tetrahedra, the coupled check with an exact
// answer (issue 5). The flow touches the FDEM blocks through the penalty contact of their faces
// (Bao et al. 2023, Eq. 8-9) and through boundary particles carried by their tetrahedra (Adami
// et al. 2012 walls moving with the blocks); the force on the wall is the sum of both sets of
// reactions gathered on its nodes. The scene runs at two resolutions, and once more with the
// paper's contact alone for comparison. Gates, at the finest resolution: the mean force after the
// column has settled against the exact hydrostatic force, the vertical force on the solids
// against the water's weight; at every resolution: the energy budget of the coupled run. See README.md.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "io/csv_series.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

constexpr double resolutions[] = {0.02, 0.01};  // dp [m]: 15 and 30 particles over the depth

// The exact column: depth H at rest under gravity g with the scene's EOS, p(H) = 0,
// dp/dz = -rho(p) g, integrated downwards by RK4 on 4000 steps. Returns the force per unit
// width int p dz [N/m] and the mass per unit area int rho dz [kg/m^2].
// The EOS is inverted here from its formula, not through the solver's own FluidEos:
// Tait, p = B ((rho/rho0)^gamma - 1) + p_b with B = rho0 c0^2 / gamma (Monaghan 1994), gives
// rho(p) = rho0 (1 + (p - p_b) / B)^(1/gamma).
std::pair<double, double> exact_column(const MaterialParams& m, double H, double g) {
  const int n = 4000;
  const double dz = H / n;
  const double gamma = m.tait_gamma, B = m.reference_density * m.sound_speed * m.sound_speed / gamma;
  auto density = [&](double q) { return m.reference_density * std::pow(1.0 + (q - m.background_pressure) / B, 1.0 / gamma); };
  double p = 0.0, force = 0.0, mass = 0.0;
  auto rate = [&](double q) { return density(q) * g; };  // -dp/dz going down
  for (int k = 0; k < n; ++k) {
    const double k1 = rate(p), k2 = rate(p + 0.5 * dz * k1), k3 = rate(p + 0.5 * dz * k2), k4 = rate(p + dz * k3);
    const double next = p + dz / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    // Trapezoidal rule for both integrals: relative error of order (dz/H)^2, about 1e-7.
    force += 0.5 * dz * (p + next);
    mass += 0.5 * dz * (k1 + rate(next)) / g;
    p = next;
  }
  return {force, mass};
}

struct WallRun {
  double dp = 0.0, force = 0.0, spread = 0.0, vertical = 0.0, imbalance = 0.0, moved = 0.0, wall_s = 0.0, dt = 0.0;
  long steps = 0, particles = 0;
  std::string hash, boundary;
  int threads = 0;
  CsvTable series;
};

WallRun run_wall(const CaseContext& ctx, double dp, const std::string& boundary) {
  // Floor and back wall 3 dp thick, more than a kernel support at h = 1.3 dp.
  const double t = 3.0 * dp;
  const auto vec = toml_vec3;
  const SceneOverrides o = {"sph.dp=" + toml_number(dp), "wall_box.0.min=" + vec(0.0, 0.0, -t),
                            "wall_box.1.min=" + vec(-t, 0.0, -t), "structure.fluid_boundary=\"" + boundary + "\""};
  const Scene scene = read_scene(ctx.case_dir / "wall.toml", SceneUse::run, o);
  char tag[64];
  std::snprintf(tag, sizeof tag, "wall_%s_dp%g", boundary.c_str(), dp);
  const RunOptions opt = case_run_options(ctx, ctx.report_dir / "runs" / tag);
  const RunSummary run = run_scene(scene, opt);
  WallRun w;
  w.dp = dp, w.boundary = boundary, w.wall_s = run.wall_s, w.steps = run.steps, w.dt = run.dt;
  w.hash = run.state_hash, w.threads = run.threads;
  w.particles = run.record["fluid_particles"].get<long>();
  w.series = read_csv(opt.out_dir / "series.csv");
  const auto time = w.series.values("time [s]"), fx = w.series.values("force_structure_x [N]");
  // The water's weight rests on every solid: the floor, and the foundations of both walls.
  const auto fz_floor = w.series.values("force_floor_z [N]"), fz_back = w.series.values("force_back_z [N]"),
             fz_wall = w.series.values("force_structure_z [N]");
  std::vector<double> fz(fz_floor.size());
  for (std::size_t i = 0; i < fz.size(); ++i) fz[i] = fz_floor[i] + fz_back[i] + fz_wall[i];
  const auto imbalance = w.series.values("energy_imbalance [J]"), scale = w.series.values("energy_scale [J]");
  // The mean over the second half of the run, after the start's transient.
  const double from = 0.5 * time.back();
  double sf = 0.0, sf2 = 0.0, sw = 0.0, n = 0.0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    w.imbalance = std::max(w.imbalance, std::fabs(imbalance[i]));
    if (time[i] < from) continue;
    sf += fx[i], sf2 += fx[i] * fx[i], sw += -fz[i], n += 1.0;
  }
  w.force = sf / n, w.vertical = sw / n;
  w.spread = std::sqrt(std::max(0.0, sf2 / n - w.force * w.force));
  w.moved = scale.back();
  return w;
}

}  // namespace

CaseResult run_hydrostatic_wall(const CaseContext& ctx) {
  CaseResult r;
  r.description = "water at rest against a wall of tetrahedra: hydrostatic force and the energy budget, two resolutions";
  const Scene base = read_scene(ctx.case_dir / "wall.toml");
  const BoxParams& box = base.fluid_boxes.at(0);
  const double g = 9.81, rho0 = base.material->reference_density;
  const double H = box.max[2] - box.min[2], W = box.max[1] - box.min[1], L = box.max[0] - box.min[0];
  SPHFDEM_REQUIRE(input, base.material->eos == EosModel::tait,
                  base.where("material.eos") << "hydrostatic_wall's exact column is written for the Tait EOS");
  const auto [force_per_width, mass_per_area] = exact_column(*base.material, H, g);
  const double force_ref = force_per_width * W, weight = mass_per_area * g * W * L;
  const double force_incompressible = 0.5 * rho0 * g * H * H * W;

  std::vector<WallRun> runs;
  for (double dp : resolutions) runs.push_back(run_wall(ctx, dp, "particles"));
  const WallRun contact_only = run_wall(ctx, resolutions[0], "contact");
  const WallRun& fine = runs.back();
  const std::vector<const WallRun*> all = {&runs[0], &runs[1], &contact_only};

  r.metrics.push_back({"wall_force", fine.force, force_ref, 0.0, 0.02, "rel", "N", "analytic",
                       "dp = 0.01 m: mean x force of the water on the wall of tetrahedra (boundary particles and "
                       "contact) over the second half of the run, against the hydrostatic column's W int p dz"});
  r.metrics.push_back({"vertical_force", fine.vertical, weight, 0.0, 0.02, "rel", "N", "analytic",
                       "dp = 0.01 m: mean downward force of the water on the floor and both walls' foundations over "
                       "the same window, against the column's weight"});
  double worst = 0.0;
  for (const WallRun& w : runs) worst = std::max(worst, w.imbalance / w.moved);
  r.metrics.push_back({"energy_budget_imbalance", worst, 0.0, 0.0, 0.01, "max", "1", "exact",
                       "worst over both resolutions of: max over the run of |change of (kinetic + potential + EOS "
                       "internal + contact springs + blocks' kinetic, strain and potential) + fracture + "
                       "dissipations (discrete viscous, artificial viscosity, friction, dashpots) - works (density "
                       "diffusion, walls, inflow)|, over the sum of every term's change"});

  // Tables and plots: the force histories against the exact value; error against cost.
  std::vector<std::vector<double>> rows, cost;
  const auto& s0 = runs.front().series;
  const auto t0 = s0.values("time [s]");
  std::vector<std::vector<double>> fxs, imbs;
  for (const WallRun* w : all) {
    fxs.push_back(w->series.values("force_structure_x [N]"));
    imbs.push_back(w->series.values("energy_imbalance [J]"));
  }
  const auto fz = fine.series.values("force_floor_z [N]"), fzb = fine.series.values("force_back_z [N]"),
             fzw = fine.series.values("force_structure_z [N]");
  const std::size_t n = std::min({t0.size(), fxs[1].size(), fxs[2].size(), fz.size()});
  for (std::size_t i = 0; i < n; ++i)
    rows.push_back({t0[i], fxs[0][i], fxs[1][i], fxs[2][i], force_ref, -(fz[i] + fzb[i] + fzw[i]), weight, imbs[0][i],
                    imbs[1][i]});
  write_csv(ctx.report_dir / "wall.csv",
            {"time_s", "wall_force_dp002_N", "wall_force_dp001_N", "wall_force_contact_only_N", "exact_N",
             "vertical_force_dp001_N", "weight_N", "imbalance_dp002_J", "imbalance_dp001_J"},
            rows);
  for (const WallRun& w : runs)
    cost.push_back({w.dp, w.wall_s, std::fabs(w.force / force_ref - 1.0), w.force, w.imbalance / w.moved});
  write_csv(ctx.report_dir / "cost.csv", {"dp_m", "wall_s", "force_error", "force_N", "budget_imbalance"}, cost);
  Plot force;
  force.file = "wall_force.png";
  force.title = "force of the water on the wall of tetrahedra";
  force.xlabel = "time [s]";
  force.ylabel = "force [N]";
  force.series = {{"wall.csv", "time_s", "wall_force_dp002_N", "dp = 0.02 m", "lines"},
                  {"wall.csv", "time_s", "wall_force_dp001_N", "dp = 0.01 m", "lines"},
                  {"wall.csv", "time_s", "wall_force_contact_only_N", "dp = 0.02 m, contact alone (paper)", "lines"},
                  {"wall.csv", "time_s", "exact_N", "hydrostatic column", "lines"}};
  r.plots.push_back(force);
  Plot work;
  work.file = "work_precision.png";
  work.title = "wall force error against run time";
  work.xlabel = "wall time [s]";
  work.ylabel = "|relative error of the mean wall force|";
  work.logx = work.logy = true;
  work.series = {{"cost.csv", "wall_s", "force_error", "dp = 0.02, 0.01 m", "linespoints"}};
  r.plots.push_back(work);
  Plot budget;
  budget.file = "energy_budget.png";
  budget.title = "energy budget imbalance of the coupled runs";
  budget.xlabel = "time [s]";
  budget.ylabel = "imbalance [J]";
  budget.series = {{"wall.csv", "time_s", "imbalance_dp002_J", "dp = 0.02 m", "lines"},
                   {"wall.csv", "time_s", "imbalance_dp001_J", "dp = 0.01 m", "lines"}};
  r.plots.push_back(budget);

  char note[640];
  std::snprintf(note, sizeof note,
                "H = %.3g m, W = %.3g m: exact force %.5g N (incompressible rho0 g H^2 W / 2 = %.5g N), weight %.5g N",
                H, W, force_ref, force_incompressible, weight);
  r.notes.push_back(note);
  for (const WallRun* w : all) {
    std::snprintf(note, sizeof note,
                  "%s, dp = %g m: %ld fluid particles, %ld steps, %.1f s; wall force %.5g N (%+.2f %%, standard "
                  "deviation %.3g N), vertical %.5g N (%+.2f %%), budget imbalance %.3g J of %.4g J moved (%.3f %%)",
                  w->boundary == "particles" ? "boundary particles" : "contact alone", w->dp, w->particles, w->steps,
                  w->wall_s, w->force, 100.0 * (w->force / force_ref - 1.0), w->spread, w->vertical,
                  100.0 * (w->vertical / weight - 1.0), w->imbalance, w->moved, 100.0 * w->imbalance / w->moved);
    r.notes.push_back(note);
  }
  r.notes.push_back(
      "the column rings about its rest state, so a mean over a window is uncertain by about 0.7 %: at dp = 0.02 m the "
      "means of successive 0.25 s windows of one 1.5 s run spread from -2.75 % to -4.09 % in an earlier set-up of this "
      "scene (floor under the wall); read differences between the resolutions below that as noise");
  // Regression: each run's measured numbers at 1e-9, so a change shows even inside the 2 % gates.
  std::vector<std::vector<double>> keys;
  for (const WallRun* w : all)
    keys.push_back({w->dp, w->boundary == "particles" ? 1.0 : 0.0, static_cast<double>(w->steps), w->force, w->spread,
                    w->vertical, w->imbalance, w->moved});
  write_csv(ctx.report_dir / "regression" / "wall_runs.csv",
            {"dp [m]", "boundary_particles [1]", "steps [1]", "wall_force [N]", "wall_force_sd [N]",
             "vertical_force [N]", "max_imbalance [J]", "energy_scale [J]"},
            keys);
  r.regression.push_back({"wall_runs", 1e-9, 1e-12});
  r.state_hash = fine.hash;
  r.steps = fine.steps;
  r.threads = fine.threads;
  r.particles = fine.particles;
  return r;
}

}  // namespace sphfdem::verification
