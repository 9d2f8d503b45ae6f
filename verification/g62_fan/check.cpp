// g62_fan: the paper's field case without a dam (Bao et al. 2023, Section 4.1, Fig. 10-11). A
// Bingham debris flow (tau0 = 120 Pa, eta0 = 1.5 Pa s, k = 4, rho = 1600 kg/m^3) released by a
// triangular hydrograph of 4e4 m^3 over 120 s runs down the G62 stand-in terrain (g62_terrain.hpp:
// built from the paper's figures, the real DEM is not public) with basal Coulomb friction 0.3
// (Eq. 9) and forms a fan on the valley floor. Gates, at the finer of two resolutions: the fan's
// length, width and mean thickness against the field's (358 m, 136 m, 4 m) within 25 %, the mass
// to one particle, the energy budget within 1 % of the work gravity did. The definitions of the
// fan were written in README.md before the first flow was run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "g62_fan/g62_terrain.hpp"
#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "io/csv_series.hpp"
#include "io/dem_raster.hpp"
#include "io/hdf5_snapshot.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

// The field's newest fan (Section 2.2).
constexpr double field_length = 358.0, field_width = 136.0, field_thickness = 4.0;  // m
constexpr double deposit_threshold = 0.5;  // m: a cell belongs to the deposit from this thickness
constexpr double paper_peak_speed = 32.0;  // m/s (Section 4.1)
// The two resolutions: the inflow section (10 m x 7.2 m) holds 3 x 2 and 4 x 3 sites.
constexpr double resolutions[] = {10.0 / 3.0, 2.4};  // dp [m]

// The exit frame: a ahead of the mountain front along the gully's exit heading, b to its left
// (along the valley).
struct ExitFrame {
  double mx, my, ex, ey;
  double a(double x, double y) const { return (x - mx) * ex + (y - my) * ey; }
  double b(double x, double y) const { return -(x - mx) * ey + (y - my) * ex; }
};

struct Fan {
  double length = 0, width = 0, thickness = 0, volume = 0, area = 0;
  long cells = 0;
  std::vector<std::vector<double>> map;  // x, y, thickness of the deposit's cells
};

// The deposit: the largest 4-connected set of cells ahead of the mountain front with a final
// thickness of at least deposit_threshold; its extents along the valley (length) and across it
// (width, from the front towards the river), each plus one cell, and its mean thickness.
Fan measure_fan(const DemRaster& t, const ExitFrame& f) {
  const long nx = t.nx, ny = t.ny;
  std::vector<char> in(t.z.size(), 0);
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(j * nx + i);
      const double x = t.x0 + i * t.dx, y = t.y0 + j * t.dy;
      in[c] = std::isfinite(t.z[c]) && t.z[c] >= deposit_threshold && f.a(x, y) >= 0.0;
    }
  std::vector<long> label(t.z.size(), -1);
  std::vector<std::size_t> best, current, stack;
  for (std::size_t seed = 0; seed < in.size(); ++seed) {
    if (!in[seed] || label[seed] >= 0) continue;
    current.clear();
    stack = {seed};
    label[seed] = static_cast<long>(seed);
    while (!stack.empty()) {
      const std::size_t c = stack.back();
      stack.pop_back();
      current.push_back(c);
      const long i = static_cast<long>(c) % nx, j = static_cast<long>(c) / nx;
      const long ni[4] = {i - 1, i + 1, i, i}, nj[4] = {j, j, j - 1, j + 1};
      for (int k = 0; k < 4; ++k) {
        if (ni[k] < 0 || nj[k] < 0 || ni[k] >= nx || nj[k] >= ny) continue;
        const std::size_t q = static_cast<std::size_t>(nj[k] * nx + ni[k]);
        if (in[q] && label[q] < 0) label[q] = static_cast<long>(seed), stack.push_back(q);
      }
    }
    if (current.size() > best.size()) best = current;  // ties: the first found (row order)
  }
  Fan fan;
  if (best.empty()) return fan;
  double a_lo = INFINITY, a_hi = -INFINITY, b_lo = INFINITY, b_hi = -INFINITY, sum = 0.0;
  for (const std::size_t c : best) {
    const double x = t.x0 + static_cast<double>(static_cast<long>(c) % nx) * t.dx;
    const double y = t.y0 + static_cast<double>(static_cast<long>(c) / nx) * t.dy;
    a_lo = std::min(a_lo, f.a(x, y)), a_hi = std::max(a_hi, f.a(x, y));
    b_lo = std::min(b_lo, f.b(x, y)), b_hi = std::max(b_hi, f.b(x, y));
    sum += t.z[c];
    fan.map.push_back({x, y, t.z[c]});
  }
  fan.cells = static_cast<long>(best.size());
  fan.length = b_hi - b_lo + t.dx;
  fan.width = a_hi - a_lo + t.dx;
  fan.thickness = sum / static_cast<double>(best.size());
  fan.area = static_cast<double>(best.size()) * t.dx * t.dy;
  fan.volume = sum * t.dx * t.dy;
  return fan;
}

struct FanRun {
  double dp = 0, wall_s = 0, peak_speed = 0, arrival = NAN, mass_error = 0, energy_error = 0, gravity_work = 0;
  double density_error = 0, deposit_volume_total = 0, isolated_max = 0, isolated_end = 0;
  long steps = 0, particles = 0, removed = 0;
  int threads = 0;
  std::string hash;
  Fan fan;
  std::vector<std::vector<double>> front;  // t, front s along the thalweg, mean speed, max speed
  CsvTable series;
};

// The front's distance along the thalweg (beyond the mouth: the gully's length plus the distance
// ahead of the mountain front), the mean and the largest speed, from one snapshot.
std::vector<double> front_of(const std::filesystem::path& snap, const Thalweg& th, const ExitFrame& f, double length) {
  const auto pos = read_hdf5_dataset(snap, "/nodes/position").values;
  const auto vel = read_hdf5_dataset(snap, "/nodes/velocity").values;
  const double t = read_hdf5_dataset(snap, "/time").values.at(0);
  const std::size_t n = pos.size() / 3;
  double front = -INFINITY, speed_sum = 0.0, speed_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = pos[3 * i], y = pos[3 * i + 1];
    double s;
    const double a = f.a(x, y);
    if (a >= 0.0) {
      s = length + a;
    } else {
      double best = INFINITY;
      std::size_t kb = 0;
      for (std::size_t k = 0; k < th.x.size(); k += 2) {
        const double d2 = (x - th.x[k]) * (x - th.x[k]) + (y - th.y[k]) * (y - th.y[k]);
        if (d2 < best) best = d2, kb = k;
      }
      s = th.s[kb];
    }
    front = std::max(front, s);
    const double v = std::sqrt(vel[3 * i] * vel[3 * i] + vel[3 * i + 1] * vel[3 * i + 1] + vel[3 * i + 2] * vel[3 * i + 2]);
    speed_sum += v, speed_max = std::max(speed_max, v);
  }
  return {t, n ? front : 0.0, n ? speed_sum / static_cast<double>(n) : 0.0, speed_max};
}

// One run at particle size dp on the terrain of gp: the committed grid for the chosen
// parameters, a generated one (in the runs folder) for a sensitivity variant.
FanRun run_fan(const CaseContext& ctx, double dp, const G62TerrainParams& gp, const std::string& variant) {
  const Thalweg thalweg = g62_thalweg(gp);
  const ExitFrame frame{thalweg.x.back(), thalweg.y.back(), thalweg.exit_dx, thalweg.exit_dy};
  const Scene base = read_scene(ctx.case_dir / "g62.toml");
  const MaterialParams& m = *base.material;
  // The terrain's penalty scales with the particle (README: k_p = 10 rho0 c0^2 dp).
  const double stiffness = 10.0 * m.reference_density * m.sound_speed * m.sound_speed * dp;
  SceneOverrides o = {"sph.dp=" + toml_number(dp), "terrain.stiffness=" + toml_number(stiffness),
                      "output.snapshot_interval=5.0"};
  char tag[64];
  std::snprintf(tag, sizeof tag, "g62_dp%.3g%s%s", dp, variant.empty() ? "" : "_", variant.c_str());
  if (!variant.empty()) {
    const std::filesystem::path file = ctx.report_dir / "runs" / (std::string(tag) + "_terrain.asc");
    write_raster(file, g62_terrain(gp), "AAIGrid");
    o.push_back("terrain.file=\"" + file.string() + "\"");
  }
  const Scene scene = read_scene(ctx.case_dir / "g62.toml", SceneUse::run, o);
  const RunOptions opt = case_run_options(ctx, ctx.report_dir / "runs" / tag);
  const RunSummary run = run_scene(scene, opt);
  FanRun r;
  r.dp = dp, r.wall_s = run.wall_s, r.steps = run.steps, r.threads = run.threads, r.hash = run.state_hash;
  r.particles = run.record["fluid_particles"].get<long>();
  r.removed = run.record["removed_particles"].get<long>();
  r.series = read_csv(opt.out_dir / "series.csv");
  const auto& S = r.series;
  const double vp = dp * dp * dp, mass = m.reference_density * vp;
  const double v0 = scene.inflows.at(0).speed;
  const auto released = S.values("released_volume [m^3]"), fluid = S.values("fluid_particles"),
             removed = S.values("removed_particles"), speed = S.values("max_speed [m/s]"),
             potential = S.values("fluid_potential [J]"), inflow = S.values("inflow_work [J]"),
             outflow = S.values("outflow_energy [J]"), imbalance = S.values("energy_imbalance [J]"),
             isolated = S.values("isolated_particles");
  for (double n : isolated) r.isolated_max = std::max(r.isolated_max, n);
  r.isolated_end = isolated.back();
  for (std::size_t k = 0; k < released.size(); ++k) {
    r.mass_error = std::max(r.mass_error, std::fabs(released[k] - (fluid[k] + removed[k]) * vp) / vp);
    r.peak_speed = std::max(r.peak_speed, speed[k]);
    // Work of gravity so far: the potential energy the inflow brought in (its inflow_work less
    // the kinetic energy of the release), less what is left and what left the domain.
    const double released_particles = fluid[k] + removed[k];
    const double brought = inflow[k] - released_particles * 0.5 * mass * v0 * v0;
    const double work = brought - potential[k] - outflow[k];
    if (work > 0.0 && k + 1 == released.size()) r.gravity_work = work;
    if (work > 0.0 && S.rows[k][0] >= 10.0) r.energy_error = std::max(r.energy_error, std::fabs(imbalance[k]) / work);
  }
  // The fan from the deposit map, read back through GDAL as a user's GIS would.
  const DemRaster deposit = read_dem_raster(opt.out_dir / "maps" / "deposit_thickness.tif");
  r.fan = measure_fan(deposit, frame);
  for (double v : deposit.z)
    if (std::isfinite(v)) r.deposit_volume_total += v * deposit.dx * deposit.dy;
  // The front, speeds and density error from the snapshots (every 5 s).
  for (const auto& [t, path] : snapshots_by_time(opt.out_dir)) {
    r.front.push_back(front_of(path, thalweg, frame, gp.gully_length));
    const auto rho = read_hdf5_dataset(path, "/nodes/density").values;
    for (double d : rho) r.density_error = std::max(r.density_error, std::fabs(d / m.reference_density - 1.0));
  }
  for (std::size_t k = 1; k < r.front.size() && std::isnan(r.arrival); ++k)
    if (r.front[k][1] >= gp.gully_length) {  // between two snapshots: linear in the front's distance
      const double s0 = r.front[k - 1][1], s1 = r.front[k][1], t0 = r.front[k - 1][0], t1 = r.front[k][0];
      r.arrival = s1 > s0 ? t0 + (gp.gully_length - s0) / (s1 - s0) * (t1 - t0) : t1;
    }
  return r;
}

// The front and speeds of the run at dp, written by the case and plotted twice.
std::string front_csv(double dp) {
  char name[48];
  std::snprintf(name, sizeof name, "front_dp%.3g.csv", dp);
  return name;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

CaseResult run_g62_fan(const CaseContext& ctx) {
  CaseResult r;
  r.description = "the G62 debris flow without a dam on the stand-in terrain: the fan against the field's";
  // 1. The terrain: the committed grid must be what the generator writes from its parameters.
  //    GDAL reads an ESRI ASCII grid as 32-bit floats (its default for decimal grids), so the
  //    generator's heights are compared rounded the same way: exactly.
  const G62TerrainParams gp;
  const DemRaster generated = g62_terrain(gp);
  const DemRaster committed = read_dem_raster(ctx.case_dir / "g62_terrain.asc");
  double terrain_diff = committed.nx == generated.nx && committed.ny == generated.ny ? 0.0 : INFINITY;
  for (std::size_t c = 0; std::isfinite(terrain_diff) && c < generated.z.size(); ++c)
    terrain_diff = std::max(terrain_diff, std::fabs(static_cast<double>(static_cast<float>(generated.z[c])) - committed.z[c]));
  r.metrics.push_back({"terrain_against_generator", terrain_diff, 0.0, 0.0, 0.0, "max", "m", "exact",
                       "largest height difference between g62_terrain.asc as GDAL reads it (32-bit floats) and "
                       "`sphfdem g62-terrain` with the parameters of README.md, rounded alike"});
  const Thalweg thalweg = g62_thalweg(gp);
  const ExitFrame frame{thalweg.x.back(), thalweg.y.back(), thalweg.exit_dx, thalweg.exit_dy};

  // 2. The flow at two resolutions.
  std::vector<FanRun> runs;
  for (double dp : resolutions) runs.push_back(run_fan(ctx, dp, gp, ""));
  const FanRun& fine = runs.back();
  const FanRun& coarse = runs.front();

  // 3. Gates at the finer resolution.
  const std::string res = " (dp = " + fmt("%.3g", fine.dp) + " m)";
  r.metrics.push_back({"fan_length", fine.fan.length, field_length, 0.0, 0.25, "rel", "m", "field",
                       "extent along the valley of the deposit (cells ahead of the mountain front with a final "
                       "thickness >= 0.5 m, largest connected set), plus one cell" + res});
  r.metrics.push_back({"fan_width", fine.fan.width, field_width, 0.0, 0.25, "rel", "m", "field",
                       "extent of the deposit from the mountain front towards the river, plus one cell" + res});
  r.metrics.push_back({"fan_mean_thickness", fine.fan.thickness, field_thickness, 0.0, 0.25, "rel", "m", "field",
                       "mean final thickness over the deposit's cells" + res});
  r.metrics.push_back({"mass_error_particles", fine.mass_error, 0.0, 0.0, 1.0, "max", "particles", "exact",
                       "largest |released - (in the domain + removed) dp^3| / dp^3 over the series rows" + res});
  r.metrics.push_back({"energy_imbalance_over_gravity_work", fine.energy_error, 0.0, 0.0, 0.01, "max", "1", "exact",
                       "largest |energy imbalance| / work done by gravity so far, rows from 10 s" + res});
  for (const FanRun& run : runs) {
    r.notes.push_back(
        "dp " + fmt("%.4g", run.dp) + " m: fan " + fmt("%.0f", run.fan.length) + " m long, " +
        fmt("%.0f", run.fan.width) + " m wide, " + fmt("%.2f", run.fan.thickness) + " m thick on average over " +
        std::to_string(run.fan.cells) + " cells (" + fmt("%.0f", run.fan.volume) + " m^3 of the " +
        fmt("%.0f", run.deposit_volume_total) + " m^3 on the map); peak speed " + fmt("%.1f", run.peak_speed) +
        " m/s (paper: " + fmt("%.0f", paper_peak_speed) + " m/s); front at the mouth at " + fmt("%.0f", run.arrival) +
        " s; largest |rho/rho0 - 1| " + fmt("%.4f", run.density_error) + " (snapshots every 5 s); mass error " +
        fmt("%.3g", run.mass_error) + " particles; energy imbalance " + fmt("%.2e", run.energy_error) +
        " of the gravity work (" + fmt("%.3e", run.gravity_work) + " J at the end); " + std::to_string(run.particles) +
        " particles, " + std::to_string(run.removed) + " removed, isolated (spray) at most " + fmt("%.0f", run.isolated_max) +
        " at a row, " + fmt("%.0f", run.isolated_end) + " at the end; " + std::to_string(run.steps) + " steps in " +
        fmt("%.0f", run.wall_s) + " s on " + std::to_string(run.threads) + " threads (" +
        fmt("%.1f", run.wall_s / run.series.rows.back()[0]) + " s of wall time per simulated second)");
  }
  auto change = [](double a, double b) { return fmt("%+.1f %%", 100.0 * (b - a) / a); };
  // The two choices the paper does not constrain, each at its second value, at the coarse
  // resolution (README: a sensitivity, not a fit). Two more flow runs: the extended part, so
  // that the main job keeps to its budget.
  if (!ctx.extended) {
    r.notes.push_back("the terrain sensitivities (valley floor slope 0.10, bend radius 200 m, at dp " +
                      fmt("%.3g", coarse.dp) + " m) are the extended part of this case: sphfdem verify g62_fan --extended");
  } else {
    G62TerrainParams steep = gp, wide = gp;
    steep.valley_slope = 0.10;
    wide.bend_radius = 200.0;
    const FanRun s1 = run_fan(ctx, coarse.dp, steep, "valley0.10"), s2 = run_fan(ctx, coarse.dp, wide, "bend200");
    auto fan_change = [&](const char* what, const FanRun& s) {
      return std::string(what) + ": length " + fmt("%.0f", s.fan.length) + " m (" +
             fmt("%+.1f %%", 100.0 * (s.fan.length - coarse.fan.length) / coarse.fan.length) + "), width " +
             fmt("%.0f", s.fan.width) + " m (" + fmt("%+.1f %%", 100.0 * (s.fan.width - coarse.fan.width) / coarse.fan.width) +
             "), mean thickness " + fmt("%.2f", s.fan.thickness) + " m (" +
             fmt("%+.1f %%", 100.0 * (s.fan.thickness - coarse.fan.thickness) / coarse.fan.thickness) + "), peak speed " +
             fmt("%.1f", s.peak_speed) + " m/s, mouth at " + fmt("%.0f", s.arrival) + " s, " + fmt("%.0f", s.wall_s) + " s wall";
    };
    r.notes.push_back("sensitivity at dp " + fmt("%.3g", coarse.dp) + " m against its chosen terrain; " +
                      fan_change("valley floor slope 0.10 (chosen 0.05)", s1));
    r.notes.push_back("sensitivity at dp " + fmt("%.3g", coarse.dp) + " m; " + fan_change("bend radius 200 m (chosen 100 m)", s2));
  }
  r.notes.push_back("from dp " + fmt("%.4g", coarse.dp) + " to " + fmt("%.4g", fine.dp) + " m: length " +
                    change(coarse.fan.length, fine.fan.length) + ", width " + change(coarse.fan.width, fine.fan.width) +
                    ", mean thickness " + change(coarse.fan.thickness, fine.fan.thickness) + ", peak speed " +
                    change(coarse.peak_speed, fine.peak_speed));

  // 4. Outputs: the deposit map, the front and speeds, the energies.
  for (const FanRun& run : runs)
    write_csv(ctx.report_dir / front_csv(run.dp), {"time_s", "front_s_m", "mean_speed_m_s", "max_speed_m_s"}, run.front);
  write_csv(ctx.report_dir / "deposit.csv", {"x_m", "y_m", "thickness_m"}, fine.fan.map);
  {
    // Contour points of the terrain every 10 m around the fan (where a cell edge crosses a level).
    std::vector<std::vector<double>> contour;
    const DemRaster& t = committed;
    for (long j = 0; j + 1 < t.ny; ++j)
      for (long i = 0; i + 1 < t.nx; ++i) {
        const double x = t.x0 + i * t.dx, y = t.y0 + j * t.dy;
        if (frame.a(x, y) < -250.0) continue;
        const double z0 = t.z[static_cast<std::size_t>(j * t.nx + i)];
        const double zx = t.z[static_cast<std::size_t>(j * t.nx + i + 1)], zy = t.z[static_cast<std::size_t>((j + 1) * t.nx + i)];
        for (double level = std::ceil(std::min({z0, zx, zy}) / 10.0) * 10.0; level <= std::max({z0, zx, zy}); level += 10.0) {
          if ((z0 - level) * (zx - level) < 0.0) contour.push_back({x + (level - z0) / (zx - z0) * t.dx, y, level});
          if ((z0 - level) * (zy - level) < 0.0) contour.push_back({x, y + (level - z0) / (zy - z0) * t.dy, level});
        }
      }
    write_csv(ctx.report_dir / "contours.csv", {"x_m", "y_m", "elevation_m"}, contour);
  }
  std::vector<std::vector<double>> energies;
  {
    const auto& S = fine.series;
    const auto time = S.values("time [s]"), kinetic = S.values("fluid_kinetic [J]"),
               viscous = S.values("viscous_dissipation [J]"), friction = S.values("frictional_work [J]"),
               released = S.values("released_volume [m^3]"), fluid = S.values("fluid_particles"),
               speed = S.values("max_speed [m/s]");
    const double vp = fine.dp * fine.dp * fine.dp;
    for (std::size_t k = 0; k < time.size(); ++k)
      energies.push_back({time[k], kinetic[k], viscous[k], friction[k], released[k], fluid[k] * vp, speed[k]});
    write_csv(ctx.report_dir / "energies.csv",
              {"time_s", "kinetic_J", "viscous_dissipation_J", "frictional_work_J", "released_m3", "in_domain_m3",
               "max_speed_m_s"},
              energies);
    // Regression: every 10th row (10 s) of the finer run.
    std::vector<std::vector<double>> reg;
    for (std::size_t k = 0; k < energies.size(); k += 10) reg.push_back(energies[k]);
    write_csv(ctx.report_dir / "regression" / "energies.csv",
              {"time_s", "kinetic_J", "viscous_dissipation_J", "frictional_work_J", "released_m3", "in_domain_m3",
               "max_speed_m_s"},
              reg);
    r.regression.push_back({"energies", 1e-6, 1e-6});
  }
  Plot map;
  map.file = "deposit.png";
  map.title = "G62 stand-in: final deposit thickness (cells >= 0.5 m) over 10 m contours" + res;
  map.xlabel = "x [m]";
  map.ylabel = "y [m]";
  map.extra = {"set size ratio -1", "set cblabel 'thickness [m]'", "set palette rgb 33,13,10"};
  map.series = {{"contours.csv", "x_m", "y_m", "", "dots lc 'gray50'", ""},
                {"deposit.csv", "x_m", "y_m", "", "points pt 5 ps 0.6 palette", "thickness_m"}};
  r.plots.push_back(map);
  Plot speeds;
  speeds.file = "speed.png";
  speeds.title = "G62 stand-in: largest and mean speed, and the paper's peak of 32 m/s";
  speeds.xlabel = "time [s]";
  speeds.ylabel = "speed [m/s]";
  speeds.extra = {"set arrow from graph 0, first 32 to graph 1, first 32 nohead dt 2 lc 'black'"};
  Plot front;
  front.file = "front.png";
  front.title = "G62 stand-in: front along the thalweg (the mouth at 1510 m)";
  front.xlabel = "time [s]";
  front.ylabel = "distance from the inflow [m]";
  front.extra = {"set arrow from graph 0, first 1510 to graph 1, first 1510 nohead dt 2 lc 'black'"};
  for (const FanRun& run : runs) {
    const std::string name = front_csv(run.dp), size = "dp " + fmt("%.3g", run.dp) + " m";
    speeds.series.push_back({name, "time_s", "max_speed_m_s", "largest, " + size, "linespoints"});
    speeds.series.push_back({name, "time_s", "mean_speed_m_s", "mean, " + size, "linespoints"});
    front.series.push_back({name, "time_s", "front_s_m", size, "linespoints"});
  }
  r.plots.push_back(speeds);
  r.plots.push_back(front);
  Plot energy;
  energy.file = "energy.png";
  energy.title = "G62 stand-in: kinetic energy, viscous dissipation E_V and frictional work E_f" + res;
  energy.xlabel = "time [s]";
  energy.ylabel = "energy [J]";
  energy.series = {{"energies.csv", "time_s", "kinetic_J", "kinetic", "lines"},
                   {"energies.csv", "time_s", "viscous_dissipation_J", "E_V", "lines"},
                   {"energies.csv", "time_s", "frictional_work_J", "E_f", "lines"}};
  r.plots.push_back(energy);
  r.state_hash = fine.hash;
  r.steps = fine.steps;
  r.particles = fine.particles;
  r.threads = fine.threads;
  return r;
}

}  // namespace sphfdem::verification
