// cohesive_single_element: one interface between two blocks, displacement driven, against the
// closed forms of the bilinear mixed-mode law (Bao et al. 2023 Eq. 22-27; Camanho & Davila
// 2002, NASA/TM-2002-211737, for the mixed-mode separations; Benzeggagh & Kenane 1996).
// Two unit cubes of tetrahedra, the lower fixed, the upper moved rigidly along a proportional
// path delta_s = beta delta_n; the interface (two 6-node elements sharing the cubes' nodes)
// is assembled by the solver's FdemSystem, and the traction is measured as the reaction on the
// upper block divided by the area. Independent of the law's own bookkeeping, the check also
// tests the criteria themselves: QUADS (Eq. 26) equals 1 at the measured peak, and the mode
// energies measured as work integrals of the reaction satisfy Eq. 27 (or B-K) at failure.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/state_hash.hpp"
#include "geometry/block_mesh.hpp"
#include "fdem/fdem_system.hpp"
#include "harness/case.hpp"
#include "io/csv_series.hpp"
#include "scene/scene.hpp"

namespace sphfdem::verification {

namespace {

constexpr int increments = 20000;      // to 1.15 delta_mf
constexpr double tolerance = 0.005;    // 0.5% (issue 4)

struct Exact {
  double dm0 = 0.0, dmf = 0.0, peak = 0.0, energy = 0.0;
};

// Closed forms, written here from the literature, not taken from the solver.
Exact exact_law(const CohesiveParams& c, const std::string& criterion, double exponent, double beta, bool mode_two) {
  const double K = c.stiffness, dn0 = c.normal_strength / K, ds0 = c.shear_strength / K;
  Exact e;
  if (mode_two) {
    e.dm0 = ds0;
    e.dmf = 2.0 * c.mode_II_energy / c.shear_strength;
  } else {
    const double b2 = beta * beta;
    e.dm0 = dn0 * ds0 * std::sqrt((1 + b2) / (ds0 * ds0 + b2 * dn0 * dn0));
    if (criterion == "power_law") {
      e.dmf = 2 * (1 + b2) / (K * e.dm0) *
              std::pow(std::pow(1 / c.mode_I_energy, exponent) + std::pow(b2 / c.mode_II_energy, exponent), -1 / exponent);
    } else {
      e.dmf = 2 / (K * e.dm0) *
              (c.mode_I_energy + (c.mode_II_energy - c.mode_I_energy) * std::pow(b2 / (1 + b2), exponent));
    }
  }
  e.peak = K * e.dm0;
  e.energy = 0.5 * K * e.dm0 * e.dmf;
  return e;
}

double exact_traction(const Exact& e, double K, double dm) {
  if (dm <= e.dm0) return K * dm;
  if (dm >= e.dmf) return 0.0;
  return e.peak * (e.dmf - dm) / (e.dmf - e.dm0);
}

struct Measured {
  double peak = 0.0, peak_tn = 0.0, peak_ts = 0.0;
  double initiation = -1.0, failure = -1.0;
  double work_normal = 0.0, work_shear = 0.0;
  double unload_slope = 0.0, unload_damage = 0.0, unload_from = 0.0;
  double dissipated = 0.0, mode_mix = -2.0;
  long evaluations = 0;                    // force evaluations along the path
  std::vector<std::vector<double>> curve;  // dm, t_m, exact
};

struct Run {
  std::string label;
  double beta = 0.0;  // delta_s / delta_n
  bool mode_two = false;
};

FdemParams params_for(const BlockMesh& m, const CohesiveParams& c, const std::string& criterion, double exponent) {
  FdemParams p;
  p.rock = {2500.0, 38e9, 0.25};
  p.cohesive = {c.stiffness,     c.normal_strength, c.shear_strength, c.mode_I_energy, c.mode_II_energy,
                criterion == "power_law" ? MixedModeCriterion::power_law : MixedModeCriterion::benzeggagh_kenane,
                exponent};
  p.fixed_nodes.assign(m.nodes.size(), 0);
  return p;
}

// Drives the upper block along the path and measures the interface's response.
Measured drive(FdemSystem& sys, const Run& run, const Exact& ex, double K, StateHash& hash) {
  const BlockMesh& m = sys.mesh();
  const double area = 1.0;
  const Vec3 dir = run.mode_two ? Vec3(1, 0, 0) : Vec3(run.beta, 0, 1).normalized();
  std::vector<double> u(sys.dof_count(), 0.0), f(sys.dof_count(), 0.0);
  Measured out;
  // The path in the mixed separation s = |delta|: to mid-softening, back to half of it
  // (unloading), up again and on to 1.15 delta_mf.
  const double s_end = 1.15 * ex.dmf, s_mid = 0.5 * (ex.dm0 + ex.dmf);
  std::vector<double> path;
  const double ds = s_end / increments;
  // Fine increments up to just past initiation, so that the check's own sampling resolves the
  // peak and the onset of damage to 1e-4 of delta_m0 whatever the ratio delta_m0 / delta_mf.
  const double fine = ex.dm0 / 10000.0;
  for (double s = fine; s < 1.2 * ex.dm0; s += fine) path.push_back(s);
  for (double s = path.back() + ds; s < s_mid; s += ds) path.push_back(s);
  path.push_back(s_mid);
  const std::size_t unload_start = path.size() - 1;
  for (int k = 1; k <= 200; ++k) path.push_back(s_mid * (1.0 - 0.5 * k / 200.0));
  for (int k = 1; k <= 200; ++k) path.push_back(s_mid * (0.5 + 0.5 * k / 200.0));
  for (double s = s_mid + ds; s <= s_end; s += ds) path.push_back(s);

  double prev_n = 0.0, prev_s = 0.0, prev_tn = 0.0, prev_ts = 0.0;
  double unload_t0 = 0.0;
  out.evaluations = static_cast<long>(path.size());
  out.unload_from = s_mid;
  for (std::size_t step = 0; step < path.size(); ++step) {
    const double s = path[step];
    const Vec3 d = s * dir;
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      if (m.node_block[i] == 1)
        for (int k = 0; k < 3; ++k) u[3 * i + k] = d[k];
    sys.forces(u, f);
    sys.commit_history();  // each point of the path is a step of the loading
    Vec3 reaction = Vec3::Zero();
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      if (m.node_block[i] == 1) reaction += Vec3(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
    const Vec3 t = -reaction / area;  // traction the interface carries
    const double tn = t.z(), ts = t.x();
    const double tm = std::sqrt(std::max(tn, 0.0) * std::max(tn, 0.0) + ts * ts);
    out.work_normal += 0.5 * (tn + prev_tn) * (d.z() - prev_n);
    out.work_shear += 0.5 * (ts + prev_ts) * (d.x() - prev_s);
    prev_n = d.z(), prev_s = d.x(), prev_tn = tn, prev_ts = ts;
    if (tm > out.peak) out.peak = tm, out.peak_tn = tn, out.peak_ts = ts;
    double dmax = 0.0;
    bool all_removed = true;
    for (std::size_t e = 0; e < m.interfaces.size(); ++e) {
      dmax = std::max(dmax, sys.element_damage(e));
      all_removed = all_removed && sys.element_removed(e);
    }
    if (dmax > 0.0 && out.initiation < 0.0) out.initiation = s;
    // An element is removed from the step after its points reach D = 1: this step is failure.
    if (dmax >= 1.0 && out.failure < 0.0) out.failure = s;
    (void)all_removed;
    if (step == unload_start) {
      unload_t0 = tm;
      out.unload_damage = dmax;
    }
    if (step == unload_start + 200) out.unload_slope = (unload_t0 - tm) / (s_mid - s);  // down to s_mid / 2
    if (step % 40 == 0 || step == path.size() - 1) out.curve.push_back({s * 1e6, tm / 1e6, exact_traction(ex, K, s) / 1e6});
  }
  const DamageStatistics st = sys.damage_statistics();
  out.dissipated = st.fracture_energy / area;
  double mix_sum = 0.0;
  for (std::size_t e = 0; e < m.interfaces.size(); ++e) mix_sum += sys.element_mode_mix(e);
  out.mode_mix = mix_sum / static_cast<double>(m.interfaces.size());
  hash.add(u);
  hash.add(f);
  return out;
}

void add(CaseResult& r, const std::string& name, double value, double tol, const std::string& kind,
         const std::string& note, double reference = 0.0, const std::string& source = "analytic") {
  r.metrics.push_back({name, value, reference, 0.0, tol, kind, "1", source, note});
}

}  // namespace

CaseResult run_cohesive_single_element(const CaseContext& ctx) {
  CaseResult r;
  r.description = "one cohesive interface between two blocks, modes I, II and mixed, power law and B-K (Eq. 22-27, 33)";
  const BlockMesh mesh = box_blocks(Vec3(0, 0, 0), Vec3(1, 1, 2), {1, 1, 2});
  SPHFDEM_VERIFY(mesh.interfaces.size() == 2, "two cubes should share two interface triangles");
  StateHash hash;
  long evaluations = 0, steps = 0;
  // Regression: every path's key numbers, so that a change of the law shows at 1e-9 even where
  // the closed-form gates (0.5 %) would let it through.
  std::vector<std::vector<double>> key_numbers;
  const std::vector<Run> runs = {{"mode_I", 0.0, false},   {"beta_0.5", 0.5, false}, {"beta_1", 1.0, false},
                                 {"beta_2", 2.0, false},   {"mode_II", 0.0, true}};
  struct Material {
    std::string file;
  };
  for (const std::string file : {"weak_dam.toml", "stiff_mortar.toml"}) {
    const Scene scene = read_scene(ctx.case_dir / file, SceneUse::material_only);
    SPHFDEM_REQUIRE(input, scene.cohesive.has_value(), scene.file.string() << ": needs a [cohesive] section");
    const CohesiveParams& c = *scene.cohesive;
    const std::string stem = std::filesystem::path(file).stem().string();
    for (const std::string criterion : {"power_law", "benzeggagh_kenane"}) {
      // The file's exponent belongs to its own criterion; the other criterion gets its usual one.
      const MixedModeCriterion law =
          criterion == "power_law" ? MixedModeCriterion::power_law : MixedModeCriterion::benzeggagh_kenane;
      const double exponent = law == c.criterion ? c.exponent : (criterion == "power_law" ? 2.0 : 1.45);
      const std::string group = stem + "_" + (criterion == "power_law" ? "power" : "bk");
      double worst_peak = 0.0, worst_init = 0.0, worst_fail = 0.0, worst_energy = 0.0, worst_slope = 0.0,
             worst_account = 0.0, worst_quads = 0.0, worst_criterion = 0.0;
      std::string at_peak, at_init, at_fail, at_energy, at_slope, at_account, at_quads, at_criterion;
      auto track = [](double v, double& worst, std::string& at, const std::string& label) {
        if (!(v <= worst)) worst = v, at = label;
      };
      Plot plot;
      plot.file = "traction_" + group + ".png";
      plot.title = stem + ", " + criterion + ": mixed traction against mixed separation (dashed: exact)";
      plot.xlabel = "mixed separation delta_m [um]";
      plot.ylabel = "mixed traction [MPa]";
      for (const Run& run : runs) {
        FdemSystem sys(mesh, params_for(mesh, c, criterion, exponent));
        const Exact ex = exact_law(c, criterion, exponent, run.beta, run.mode_two);
        const Measured ms = drive(sys, run, ex, c.stiffness, hash);
        evaluations += static_cast<long>(ms.curve.size());
        steps += ms.evaluations;
        key_numbers.push_back({static_cast<double>(key_numbers.size()), ms.peak, ms.initiation, ms.failure,
                               ms.work_normal, ms.work_shear, ms.unload_slope, ms.unload_damage, ms.dissipated,
                               ms.mode_mix});
        const std::string label = group + "/" + run.label;
        track(std::fabs(ms.peak - ex.peak) / ex.peak, worst_peak, at_peak, label);
        track(std::fabs(ms.initiation - ex.dm0) / ex.dm0, worst_init, at_init, label);
        track(std::fabs(ms.failure - ex.dmf) / ex.dmf, worst_fail, at_fail, label);
        const double work = ms.work_normal + ms.work_shear;
        track(std::fabs(work - ex.energy) / ex.energy, worst_energy, at_energy, label);
        track(std::fabs(ms.dissipated - work) / work, worst_account, at_account, label);
        // The bilinear law's damage at the turning point, from the closed form (Camanho & Davila
        // 2002, Eq. 23 of the paper): D = dmf (dm - dm0) / (dm (dmf - dm0)); unloading follows
        // the secant (1 - D) K back to the origin.
        const double dm = ms.unload_from;
        const double damage_exact = ex.dmf * (dm - ex.dm0) / (dm * (ex.dmf - ex.dm0));
        const double slope_exact = (1.0 - damage_exact) * c.stiffness;
        track(std::fabs(ms.unload_slope - slope_exact) / slope_exact, worst_slope, at_slope, label);
        // QUADS (Eq. 26) at the measured peak, from the measured tractions.
        const double quads = std::pow(std::max(ms.peak_tn, 0.0) / c.normal_strength, 2) +
                             std::pow(ms.peak_ts / c.shear_strength, 2);
        track(std::fabs(quads - 1.0), worst_quads, at_quads, label);
        // The failure criterion with the measured mode energies.
        const double gi = ms.work_normal, gii = ms.work_shear, gt = gi + gii;
        double crit = 0.0;
        if (criterion == "power_law") {
          crit = std::pow(gi / c.mode_I_energy, exponent) + std::pow(gii / c.mode_II_energy, exponent);
        } else {
          crit = gt / (c.mode_I_energy + (c.mode_II_energy - c.mode_I_energy) * std::pow(gii / gt, exponent));
        }
        track(std::fabs(crit - 1.0), worst_criterion, at_criterion, label);
        if (stem == "weak_dam" && criterion == "power_law") {
          if (run.label == "mode_I")
            add(r, "weak_dam_mode_I_MMIXDME", ms.mode_mix, 1e-6, "abs", "Eq. 33 in pure opening: 0", 0.0, "exact");
          if (run.label == "mode_II")
            add(r, "weak_dam_mode_II_MMIXDME", ms.mode_mix, 1e-6, "abs", "Eq. 33 in pure sliding: 1", 1.0, "exact");
        }
        const std::string csv = "curve_" + group + "_" + run.label + ".csv";
        write_csv(ctx.report_dir / csv, {"separation_um", "traction_MPa", "exact_MPa"}, ms.curve);
        static const char* colours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e"};
        const std::size_t index = static_cast<std::size_t>(&run - runs.data());
        plot.series.push_back({csv, "separation_um", "traction_MPa", run.label,
                               std::string("lines lc rgb '") + colours[index] + "'"});
        plot.series.push_back({csv, "separation_um", "exact_MPa", "", "lines dt 2 lc rgb 'black'"});  // unlabelled: the exact curves
        char note[320];
        std::snprintf(note, sizeof note,
                      "%s: peak %.6g MPa (exact %.6g), initiation %.6g um (%.6g), failure %.6g um (%.6g), "
                      "work %.6g J/m^2 (%.6g; GI %.4g, GII %.4g), unloading slope/(1-D)K %.6f",
                      label.c_str(), ms.peak / 1e6, ex.peak / 1e6, ms.initiation * 1e6, ex.dm0 * 1e6,
                      ms.failure * 1e6, ex.dmf * 1e6, work, ex.energy, gi, gii, ms.unload_slope / slope_exact);
        r.notes.push_back(note);
      }
      r.plots.push_back(plot);
      add(r, group + "_peak_traction_rel_error", worst_peak, tolerance, "max", "worst over 5 paths: " + at_peak);
      add(r, group + "_initiation_rel_error", worst_init, tolerance, "max", "worst: " + at_init);
      add(r, group + "_failure_rel_error", worst_fail, tolerance, "max", "worst: " + at_fail);
      add(r, group + "_energy_rel_error", worst_energy, tolerance, "max",
          "work of the reaction to failure against K dm0 dmf / 2; worst: " + at_energy);
      add(r, group + "_unloading_slope_rel_error", worst_slope, tolerance, "max",
          "unloading from mid-softening against (1-D) K; worst: " + at_slope);
      add(r, group + "_quads_at_peak", worst_quads, 0.01, "max",
          "|(tn/tn0)^2 + (ts/ts0)^2 - 1| at the measured peak (Eq. 26); worst: " + at_quads);
      add(r, group + "_failure_criterion", worst_criterion, tolerance, "max",
          std::string("|criterion - 1| with the measured mode energies (") +
              (criterion == "power_law" ? "Eq. 27" : "B-K") + "); worst: " + at_criterion);
      add(r, group + "_dissipation_accounting", worst_account, tolerance, "max",
          "solver's dissipated energy against the measured work; worst: " + at_account, 0.0, "exact");
    }
  }

  // Compression of ten times tn0/K: no damage, full penalty stiffness.
  {
    const Scene scene = read_scene(ctx.case_dir / "weak_dam.toml", SceneUse::material_only);
    const CohesiveParams& c = *scene.cohesive;
    FdemSystem sys(mesh, params_for(mesh, c, "power_law", 2.0));
    std::vector<double> u(sys.dof_count(), 0.0), f(sys.dof_count(), 0.0);
    const double closing = -10.0 * c.normal_strength / c.stiffness;
    double dmax = 0.0, tn = 0.0;
    for (int k = 1; k <= 100; ++k) {
      for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
        if (mesh.node_block[i] == 1) u[3 * i + 2] = closing * k / 100.0;
      sys.forces(u, f);
      sys.commit_history();
      ++steps;
      for (std::size_t e = 0; e < mesh.interfaces.size(); ++e) dmax = std::max(dmax, sys.element_damage(e));
    }
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
      if (mesh.node_block[i] == 1) tn -= f[3 * i + 2];
    add(r, "compression_10x_damage", dmax, 0.0, "abs", "largest SDEG after closing to -10 tn0/K", 0.0, "exact");
    add(r, "compression_stiffness_rel_error", std::fabs(tn / (c.stiffness * closing) - 1.0), tolerance, "max",
        "traction / (K delta_n) in compression");
  }
  write_csv(ctx.report_dir / "regression" / "key_numbers.csv",
            {"path", "peak_traction [Pa]", "initiation [m]", "failure [m]", "work_normal [J/m^2]",
             "work_shear [J/m^2]", "unloading_slope [Pa/m]", "damage_at_unloading [1]", "dissipated [J/m^2]",
             "MMIXDME [1]"},
            key_numbers);
  r.regression.push_back({"key_numbers", 1e-9, 1e-15});
  r.notes.push_back("key_numbers.csv rows: for weak_dam then stiff_mortar, power law then B-K, the paths mode_I, "
                    "beta_0.5, beta_1, beta_2, mode_II");
  r.state_hash = hash.hex();
  r.particles = evaluations;
  r.steps = steps;  // force evaluations along all paths, compression included
  return r;
}

}  // namespace sphfdem::verification
