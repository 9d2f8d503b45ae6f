// fdem_dam: the paper's check dam (Bao et al. 2023, Section 4.2.2) built as sphfdem builds it,
// 150 m x 20 m x 4 m of Voronoi rock blocks (CGAL) bonded by the weak dam's interfaces, its
// base fixed, under its own weight switched on at t = 0. What it gates is what must hold for
// any such run: the blocks fill the dam's box exactly (the tetrahedra's volumes sum to it), the
// undamped structure conserves its energy (kinetic + elastic = - gravity potential), the
// self-weight (base compression ~0.5 MPa, doubled by the sudden load) leaves every interface
// intact, and the snapshots carry the blocks, SDEG and MMIXDME for ParaView. The mesh sizes
// and quality are reported. See README.md.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "core/error.hpp"
#include "core/types.hpp"
#include "harness/case.hpp"
#include "harness/case_tools.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

// The dominant frequency of a sampled signal: the f that best fits u(t) ~ a + b cos(2 pi f t) +
// c sin(2 pi f t) in least squares (the peak of the mean-removed periodogram, the same as an FFT
// peak but not tied to the 1/T grid), scanned over [f_lo, f_hi] in steps of 1e-4 f_lo.
double dominant_frequency(const std::vector<double>& t, const std::vector<double>& u, double f_lo, double f_hi) {
  const std::size_t n = t.size();
  double mean = 0.0;
  for (double x : u) mean += x;
  mean /= static_cast<double>(n);
  double best_f = f_lo, best = -1.0;
  for (double f = f_lo; f <= f_hi; f += 1e-4 * f_lo) {
    // Normal equations of [1, cos, sin] on the mean-removed signal; explained sum of squares.
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const double w = 2.0 * M_PI * f * t[i];
      const Eigen::Vector3d row(1.0, std::cos(w), std::sin(w));
      a += row * row.transpose();
      b += row * (u[i] - mean);
    }
    const double explained = b.dot(a.ldlt().solve(b));
    if (explained > best) best = explained, best_f = f;
  }
  return best_f;
}

}  // namespace

CaseResult run_fdem_dam(const CaseContext& ctx) {
  CaseResult r;
  r.description = "the paper's 150 x 20 x 4 m check dam of Voronoi blocks under its own weight";
  const Scene scene = read_scene(ctx.case_dir / "dam_gravity.toml");
  // 16 MB of snapshots: not kept in git (.gitignore)
  const RunOptions o = case_run_options(ctx, ctx.report_dir / "runs" / "dam");
  const RunSummary run = run_scene(scene, o);
  const auto& st = run.record["structure"];
  // The box from the scene; the mesh's volume summed here from the first snapshot's nodes and
  // tetrahedra (t = 0, undeformed), not the solver's own record of either.
  const StructureParams& sp = *scene.structure;
  const double box = (sp.max[0] - sp.min[0]) * (sp.max[1] - sp.min[1]) * (sp.max[2] - sp.min[2]);
  double volume = 0.0;
  {
    const auto snaps = snapshots_by_time(o.out_dir);
    SPHFDEM_VERIFY(!snaps.empty() && snaps.begin()->first == 0.0, "fdem_dam: the run wrote no snapshot at t = 0");
    const auto first = snaps.begin()->second;
    const auto x = read_hdf5_dataset(first, "/nodes/position").values;
    const auto cells = read_hdf5_int_dataset(first, "/cells/connectivity");
    SPHFDEM_VERIFY(cells.size() % 4 == 0, "fdem_dam: the block snapshot's cells are not tetrahedra");
    for (std::size_t e = 0; e < cells.size(); e += 4) {
      const Vec3 a(x[3 * cells[e]], x[3 * cells[e] + 1], x[3 * cells[e] + 2]);
      Vec3 d[3];
      for (int k = 0; k < 3; ++k) {
        const long n = cells[e + 1 + k];
        d[k] = Vec3(x[3 * n], x[3 * n + 1], x[3 * n + 2]) - a;
      }
      volume += std::fabs(d[0].dot(d[1].cross(d[2]))) / 6.0;
    }
  }
  r.metrics.push_back({"mesh_volume_rel_error", std::fabs(volume - box) / box, 0.0, 0.0, 1e-9, "max", "1", "exact",
                       "sum of the tetrahedra's volumes (from the t = 0 snapshot) against the scene's box, 150 x 4 x 20 m"});

  // Energy: kinetic + elastic + gravity potential stays at 0 (released from rest, undamped).
  const CsvTable series = read_csv(o.out_dir / "series.csv");
  const auto total = series.values("total_energy [J]"), gravity = series.values("gravity_potential [J]");
  const auto max_damage = series.values("max_damage [1]");
  const auto time = series.values("time [s]"), probe = series.values("probe_displacement [m]");
  double worst = 0.0, scale = 0.0, damage = 0.0;
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < total.size(); ++i) {
    scale = std::max(scale, std::fabs(gravity[i]));
    damage = std::max(damage, max_damage[i]);
  }
  for (std::size_t i = 0; i < total.size(); ++i) {
    worst = std::max(worst, std::fabs(total[i] + gravity[i]) / scale);
    rows.push_back({time[i], probe[i] * 1e3, (total[i] + gravity[i]) / scale});
  }
  // The intact dam's stiffness: the frequency of the crest's vertical ringing under the sudden
  // self-weight (its first vertical mode, ~50 Hz: 2.5 periods in 0.05 s). Neither the mesh nor
  // the interface stiffness may soften the dam: gated at 2 % of the value of the paper's set-up as
  // first built (fan mesh, corners merged within 0.1 block sizes, K = 1e12 Pa/m; revision
  // 3350dfa, same scene, series every 0.2 ms, same fit), 50.248 Hz.
  const double f_vertical = dominant_frequency(time, probe, 20.0, 120.0);
  r.metrics.push_back({"crest_vertical_frequency", f_vertical, 50.248, 0.0, 0.02, "rel", "Hz", "blessed",
                       "dominant frequency of the top node's vertical displacement (least-squares sinusoid fit "
                       "over the 0.05 s record) against the fan mesh with K = 1e12 Pa/m (revision 3350dfa)"});
  write_csv(ctx.report_dir / "dam.csv", {"time_s", "top_settlement_mm", "energy_balance"}, rows);
  r.metrics.push_back({"energy_balance", worst, 0.0, 0.0, 1e-3, "max", "1", "analytic",
                       "|kinetic + elastic + gravity potential| / max |gravity potential| over the run (energy at "
                       "integer steps: its O(dt^2) fluctuation is part of it)"});
  r.metrics.push_back({"max_SDEG_under_self_weight", damage, 0.0, 0.0, 0.0, "abs", "1", "analytic",
                       "largest interface damage: 20 m of rock loads the base to ~0.5 MPa in compression, twice "
                       "that dynamically, below the weak dam's strengths"});
  // The snapshots hold what a user opens in ParaView: blocks with stresses, interfaces with SDEG/MMIXDME.
  double arrays_ok = 1.0;
  std::string missing;
  const auto blocks_h5 = snapshots_by_time(o.out_dir);
  try {
    const auto last = std::prev(blocks_h5.end())->second;
    for (const char* a : {"/cells/von_mises_stress", "/cells/max_principal_stress", "/cells/block"}) {
      if (read_hdf5_dataset(last, a).values.size() != st["tetrahedra"].get<std::size_t>()) arrays_ok = 0.0, missing += a;
    }
    std::map<double, std::filesystem::path> faces;
    for (const auto& e : std::filesystem::directory_iterator(o.out_dir / "interfaces"))
      if (e.path().extension() == ".h5") faces[read_hdf5_dataset(e.path(), "/time").values.at(0)] = e.path();
    const auto last_faces = std::prev(faces.end())->second;
    for (const char* a : {"/cells/SDEG", "/cells/MMIXDME"}) {
      if (read_hdf5_dataset(last_faces, a).values.size() != st["cohesive_elements"].get<std::size_t>())
        arrays_ok = 0.0, missing += a;
    }
    if (!std::filesystem::exists(o.out_dir / "snapshots" / "snapshots.xdmf") ||
        !std::filesystem::exists(o.out_dir / "interfaces" / "snapshots.xdmf"))
      arrays_ok = 0.0, missing += " xdmf";
  } catch (const Error& e) {
    arrays_ok = 0.0;
    missing += e.what();
  }
  r.metrics.push_back({"snapshot_fields_present", arrays_ok, 1.0, 0.0, 0.0, "abs", "1", "exact",
                       "von Mises, max principal stress and block per tetrahedron; SDEG and MMIXDME per interface; "
                       "both XDMF indexes" + (missing.empty() ? std::string() : "; missing: " + missing)});
  char note[400];
  std::snprintf(note, sizeof note,
                "mesh: %ld blocks, %ld tetrahedra, %ld interface elements, %ld nodes (%ld fixed); worst aspect ratio "
                "%.3g; steps: tetrahedra %.3g s, interfaces %.3g s, Eq. 32 %.3g s; dt %.3g s",
                st["blocks"].get<long>(), st["tetrahedra"].get<long>(), st["cohesive_elements"].get<long>(),
                st["nodes"].get<long>(), st["fixed_nodes"].get<long>(), st["worst_aspect_ratio"].get<double>(),
                st["tetrahedra_step"].get<double>(), st["cohesive_step"].get<double>(), st["eq32_step"].get<double>(),
                run.dt);
  r.notes.push_back(note);
  r.notes.push_back("element-steps per second: " + std::to_string(run.record["element_steps_per_s"].get<double>()) +
                    " on " + std::to_string(run.threads) + " threads (benchmark: `sphfdem bench fdem_dam`)");
  r.notes.push_back("open reports/fdem_dam/runs/dam/snapshots/snapshots.xdmf (blocks) and "
                    "reports/fdem_dam/runs/dam/interfaces/snapshots.xdmf (SDEG, MMIXDME) in ParaView");
  r.metrics.push_back({"worst_aspect_ratio", st["worst_aspect_ratio"].get<double>(), 0.0, 0.0, 50.0, "max", "1",
                       "analytic", "longest edge / (2 sqrt(6) inradius) of the worst tetrahedron; 1 is regular"});
  Plot plot;
  plot.file = "dam_settlement.png";
  plot.title = "dam under its own weight: settlement of the top and energy balance";
  plot.xlabel = "time [s]";
  plot.ylabel = "settlement [mm] / energy balance";
  plot.series = {{"dam.csv", "time_s", "top_settlement_mm", "top node, vertical [mm]", "lines"},
                 {"dam.csv", "time_s", "energy_balance", "(kinetic + elastic + gravity) / max|gravity|", "lines"}};
  r.plots.push_back(plot);
  r.state_hash = run.state_hash;
  r.steps = run.steps;
  r.threads = run.threads;
  r.particles = st["nodes"].get<long>();
  r.regression.push_back({"dam_series", 1e-9, 1e-12});
  std::filesystem::create_directories(ctx.report_dir / "regression");
  std::filesystem::copy_file(o.out_dir / "series.csv", ctx.report_dir / "regression" / "dam_series.csv",
                             std::filesystem::copy_options::overwrite_existing);
  return r;
}

}  // namespace sphfdem::verification
