// hydrostatic_wall: water at rest against a wall of tetrahedra, the coupled check with an exact
// answer (issue 5). The flow's particles touch the FDEM blocks' faces through the penalty
// contact of Eq. 8 (Bao et al. 2023, Section 3.1); the force on the wall is the sum of the
// contact reactions gathered on its nodes. Gates: the mean force after the column has rung
// down against rho0 g H^2 W / 2, the floor's force against the water's weight, and the energy
// budget of the coupled run (every term of the flow and the blocks, dissipations and works).
// See README.md.
#include <algorithm>
#include <cmath>
#include <vector>

#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "io/csv_series.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

CaseResult run_hydrostatic_wall(const CaseContext& ctx) {
  CaseResult r;
  r.description = "water at rest against a wall of tetrahedra: force rho g H^2 W / 2 and the energy budget";
  const Scene scene = read_scene(ctx.case_dir / "wall.toml");
  const RunOptions o = case_run_options(ctx, ctx.report_dir / "runs" / "wall");
  const RunSummary run = run_scene(scene, o);

  // The reference from the scene itself: the fluid box's depth H and width W (periodic axis).
  const BoxParams& box = scene.fluid_boxes.at(0);
  const double rho0 = scene.material->reference_density, g = 9.81;
  const double H = box.max[2] - box.min[2], W = box.max[1] - box.min[1], L = box.max[0] - box.min[0];
  const double force_ref = 0.5 * rho0 * g * H * H * W, weight = rho0 * g * H * W * L;

  const CsvTable s = read_csv(o.out_dir / "series.csv");
  const auto time = s.values("time [s]"), fx = s.values("force_structure_x [N]"), fz = s.values("force_floor_z [N]");
  const auto imbalance = s.values("energy_imbalance [J]"), scale = s.values("energy_scale [J]");
  const double end = time.back(), from = 0.5 * end;
  double sum_f = 0.0, sum_f2 = 0.0, sum_w = 0.0, n = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    worst = std::max(worst, std::fabs(imbalance[i]));
    if (time[i] < from) continue;
    sum_f += fx[i], sum_f2 += fx[i] * fx[i], sum_w += -fz[i], n += 1.0;
  }
  const double mean_f = sum_f / n, mean_w = sum_w / n;
  const double spread = std::sqrt(std::max(0.0, sum_f2 / n - mean_f * mean_f));
  r.metrics.push_back({"wall_force", mean_f, force_ref, 0.0, 0.02, "rel", "N", "analytic",
                       "mean x force of the water on the wall of tetrahedra over the second half of the run, against "
                       "rho0 g H^2 W / 2"});
  r.metrics.push_back({"floor_force", mean_w, weight, 0.0, 0.02, "rel", "N", "analytic",
                       "mean force on the rigid floor over the same window, against the water's weight (the walls "
                       "are frictionless)"});
  const double moved = scale.back();
  r.metrics.push_back({"energy_budget_imbalance", worst / moved, 0.0, 0.0, 0.01, "max", "1", "exact",
                       "max over the run of |change of (kinetic + potential + EOS internal + contact springs + blocks' "
                       "kinetic, strain and potential) + fracture + dissipations (discrete viscous, artificial "
                       "viscosity, friction, dashpots) - works (density diffusion, walls, inflow)|, over the sum of "
                       "every term's change"});

  // Plots: the force against the exact value; the budget's terms.
  std::vector<std::vector<double>> rows;
  const auto ke = s.values("fluid_kinetic [J]"), pe = s.values("fluid_potential [J]"), u = s.values("fluid_internal [J]");
  const auto av = s.values("artificial_viscosity_dissipation [J]"), dd = s.values("density_diffusion_work [J]");
  const auto sk = s.values("structure_kinetic [J]"), ss = s.values("structure_strain [J]");
  for (std::size_t i = 0; i < time.size(); ++i)
    rows.push_back({time[i], fx[i], force_ref, -fz[i], weight, ke[i], pe[i] - pe[0], u[i], av[i], dd[i],
                    sk[i] + ss[i], imbalance[i]});
  write_csv(ctx.report_dir / "wall.csv",
            {"time_s", "wall_force_N", "exact_N", "floor_force_N", "weight_N", "kinetic_J", "potential_change_J",
             "internal_J", "artificial_viscosity_J", "density_diffusion_work_J", "blocks_J", "imbalance_J"},
            rows);
  Plot force;
  force.file = "wall_force.png";
  force.title = "force of the water on the wall of tetrahedra, and on the floor";
  force.xlabel = "time [s]";
  force.ylabel = "force [N]";
  force.series = {{"wall.csv", "time_s", "wall_force_N", "wall (contact reactions on its nodes)", "lines"},
                  {"wall.csv", "time_s", "exact_N", "rho0 g H^2 W / 2", "lines"},
                  {"wall.csv", "time_s", "floor_force_N", "floor", "lines"},
                  {"wall.csv", "time_s", "weight_N", "weight of the water", "lines"}};
  r.plots.push_back(force);
  Plot budget;
  budget.file = "energy_budget.png";
  budget.title = "energy budget of the coupled run";
  budget.xlabel = "time [s]";
  budget.ylabel = "energy [J]";
  budget.series = {{"wall.csv", "time_s", "potential_change_J", "potential energy change", "lines"},
                   {"wall.csv", "time_s", "kinetic_J", "kinetic", "lines"},
                   {"wall.csv", "time_s", "internal_J", "EOS internal", "lines"},
                   {"wall.csv", "time_s", "artificial_viscosity_J", "artificial viscosity dissipation", "lines"},
                   {"wall.csv", "time_s", "density_diffusion_work_J", "density diffusion work", "lines"},
                   {"wall.csv", "time_s", "blocks_J", "blocks: kinetic + strain", "lines"},
                   {"wall.csv", "time_s", "imbalance_J", "imbalance", "lines"}};
  r.plots.push_back(budget);

  char note[512];
  std::snprintf(note, sizeof note,
                "H = %.3g m, W = %.3g m: exact force %.5g N, weight %.5g N; wall force over the second half: mean "
                "%.5g N, standard deviation %.3g N; energy moved %.4g J, worst imbalance %.4g J; %ld steps of %.3g s",
                H, W, force_ref, weight, mean_f, spread, moved, worst, run.steps, run.dt);
  r.notes.push_back(note);
  r.state_hash = run.state_hash;
  r.steps = run.steps;
  r.threads = run.threads;
  r.particles = run.record["fluid_particles"].get<long>();
  return r;
}

}  // namespace sphfdem::verification
