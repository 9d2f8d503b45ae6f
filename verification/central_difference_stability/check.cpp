// central_difference_stability: the critical step of the solver's own explicit integrator
// (Bao et al. 2023, Eq. 28-31) and its own stable-step estimate (Eq. 32), for a spring-mass
// and a 1D bar of lumped-mass elements. The central-difference scheme is stable for
// dt <= 2 / omega_max (e.g. Belytschko, Liu & Moran, "Nonlinear Finite Elements", Sec. 6.3);
// omega_max comes from a closed form (spring) or an eigen-solve of M^-1 K assembled here,
// independently of the solver (bar). The critical step is measured by bisection on runs of
// 10^4 steps; see README.md for the criteria and tolerances. Issue 4 adds an irregular
// tetrahedral block (Eq. 32) and a stiff cohesive link between two tetrahedra.
#include <Eigen/Dense>

#include <cmath>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "fdem/fdem_system.hpp"
#include "fdem/lumped_bar.hpp"
#include "geometry/voronoi_blocks.hpp"
#include "harness/case.hpp"
#include "harness/case_tools.hpp"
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

GrowthRun growth_run(MechanicalSystem& system, const std::vector<double>& u0, const std::vector<double>& v0,
                     double dt, bool keep_trace) {
  GrowthRun g;
  system.reset_history();  // a blown-up run must not leave damage behind for the next one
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
    if (!std::isfinite(env) || env > blow_up * envelope[0] || (n >= window && env > blow_up * first)) {
      g.diverged = true;
      break;
    }
  }
  g.envelope_first = first;
  const double start = envelope[0];
  double last = 0.0, peak = 0.0;
  const long begin_last = std::max<long>(0, g.steps - window + 1);
  for (long n = 0; n <= g.steps; ++n) {
    peak = std::max(peak, envelope[n]);
    if (n >= begin_last) last = std::max(last, envelope[n]);
  }
  g.envelope_last = last;
  g.max_growth = peak / start;
  if (keep_trace) {
    for (long n = 0; n <= g.steps; n += (n < 100 ? 1 : 10)) g.trace.push_back({double(n), envelope[n] / first});
  }
  return g;
}

bool is_stable(const GrowthRun& g) {
  return !g.diverged && g.envelope_last <= (1.0 + bounded_tolerance) * g.envelope_first;
}

// Largest step whose 10^4-step run stays bounded, by bisection from the solver's estimate.
double measure_critical_step(Model& model, std::string& note) {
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
    const bool fixed = (i == 0 && (p.fixed_end == BarFixedEnd::left || p.fixed_end == BarFixedEnd::both)) ||
                       (i == nn - 1 && (p.fixed_end == BarFixedEnd::right || p.fixed_end == BarFixedEnd::both));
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

  // The growth runs straddle the exact limit, not the bisected one: at 0.98 and 1.02 of the
  // bisected step they would only repeat the bisection's own criterion (bounded below it,
  // growing above it), while at 0.98 and 1.02 of 2/omega_max they test the theory.
  const GrowthRun below = growth_run(*model.system, model.u0, model.v0, 0.98 * exact, true);
  const GrowthRun above = growth_run(*model.system, model.u0, model.v0, 1.02 * exact, true);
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
                       "|max|u| over the last 1000 of 10^4 steps / over the first 1000 - 1| at 0.98 x 2/omega_max"});
  r.metrics.push_back({label + "_growth_at_1.02", above.max_growth, 0.0, 0.0, 10.0, "min", "1", "analytic",
                       "largest max|u| / initial max|u|, at 1.02 x 2/omega_max (run stopped at 1e8 times the first "
                       "1000 steps' envelope)"});
  r.metrics.push_back({label + "_estimate_over_critical", s.estimate / exact, 0.0, 0.0, 1.0 + 1e-12, "max", "1",
                       "analytic",
                       "solver's estimate before the safety factor / 2/omega_max of the check's eigen-solve; margin = "
                       "1 - value (tolerance: 1 plus round-off, for the lone spring whose estimate is exact)"});
  r.metrics.push_back({label + "_used_step_over_critical", s.used / exact, 0.0, 0.0, 1.0, "max", "1", "analytic",
                       "the step the solver takes by default (dt_safety x estimate) / 2/omega_max"});
  return s;
}


// ---- FDEM structures: a tetrahedral block and a cohesive link (issue 4) --------------------

// 2/omega_max and the highest mode of M^-1 K for linear constant-strain tetrahedra with
// row-sum lumped mass plus node-pair interface springs k_pair (isotropic), assembled here from
// the textbook B^T D B (not by the solver).
BarModes structure_modes(const BlockMesh& m, const ElasticMaterial& rock, double interface_stiffness) {
  const long n = 3 * static_cast<long>(m.nodes.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd M = Eigen::VectorXd::Zero(n);
  const double lam = rock.youngs_modulus * rock.poisson_ratio / ((1 + rock.poisson_ratio) * (1 - 2 * rock.poisson_ratio));
  const double mu = rock.youngs_modulus / (2 * (1 + rock.poisson_ratio));
  Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) D(i, j) = lam;
    D(i, i) += 2 * mu;
    D(i + 3, i + 3) = mu;
  }
  for (const auto& t : m.tetrahedra) {
    Eigen::Matrix3d dm;
    for (int k = 0; k < 3; ++k) dm.col(k) = m.nodes[t[k + 1]] - m.nodes[t[0]];
    const double volume = dm.determinant() / 6.0;
    const Eigen::Matrix3d inv = dm.inverse();
    Eigen::Matrix<double, 3, 4> g;
    for (int k = 0; k < 3; ++k) g.col(k + 1) = inv.row(k).transpose();
    g.col(0) = -(g.col(1) + g.col(2) + g.col(3));
    Eigen::Matrix<double, 6, 12> B = Eigen::Matrix<double, 6, 12>::Zero();
    for (int a = 0; a < 4; ++a) {
      const double x = g(0, a), y = g(1, a), z = g(2, a);
      B(0, 3 * a) = x, B(1, 3 * a + 1) = y, B(2, 3 * a + 2) = z;
      B(3, 3 * a + 1) = z, B(3, 3 * a + 2) = y;
      B(4, 3 * a) = z, B(4, 3 * a + 2) = x;
      B(5, 3 * a) = y, B(5, 3 * a + 1) = x;
    }
    const Eigen::Matrix<double, 12, 12> ke = volume * B.transpose() * D * B;
    for (int a = 0; a < 4; ++a) {
      for (int d = 0; d < 3; ++d) M(3 * t[a] + d) += rock.density * volume / 4.0;
      for (int b = 0; b < 4; ++b)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) K(3 * t[a] + i, 3 * t[b] + j) += ke(3 * a + i, 3 * b + j);
    }
  }
  for (const auto& c : m.interfaces) {
    const double area = 0.5 * (m.nodes[c[1]] - m.nodes[c[0]]).cross(m.nodes[c[2]] - m.nodes[c[0]]).norm();
    const double k = interface_stiffness * area / 3.0;  // one node pair, nodal integration
    for (int q = 0; q < 3; ++q)
      for (int d = 0; d < 3; ++d) {
        const long a = 3 * c[q] + d, b = 3 * c[q + 3] + d;
        K(a, a) += k, K(b, b) += k, K(a, b) -= k, K(b, a) -= k;
      }
  }
  Eigen::MatrixXd A(n, n);
  for (long a = 0; a < n; ++a)
    for (long b = 0; b < n; ++b) A(a, b) = K(a, b) / std::sqrt(M(a) * M(b));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(A);
  BarModes modes;
  modes.critical_step = 2.0 / std::sqrt(solver.eigenvalues()(n - 1));
  modes.highest_mode.assign(static_cast<std::size_t>(n), 0.0);
  double peak = 0.0;
  for (long a = 0; a < n; ++a) {
    modes.highest_mode[a] = solver.eigenvectors()(a, n - 1) / std::sqrt(M(a));
    peak = std::max(peak, std::fabs(modes.highest_mode[a]));
  }
  for (double& u : modes.highest_mode) u /= peak;
  return modes;
}

Model structure_model(BlockMesh mesh, const ElasticMaterial& rock, double interface_stiffness) {
  FdemParams p;
  p.rock = rock;
  // Strengths so high that the growth runs (to 1e8 times 1e-9 m) stay elastic.
  p.cohesive = {interface_stiffness, 1e13, 1e13, 1e9, 1e9, MixedModeCriterion::power_law, 2.0};
  Model m;
  m.kind = "structure";
  auto sys = std::make_unique<FdemSystem>(std::move(mesh), std::move(p));
  m.u0.assign(sys->dof_count(), 0.0);
  m.v0.assign(sys->dof_count(), 0.0);
  m.stable_step = sys->stable_step();
  m.dt = 0.9 * m.stable_step;  // the default dt_safety of [run]
  m.system = std::move(sys);
  return m;
}

// One irregular polyhedral block: the first cell of a small Voronoi structure, on its own.
BlockMesh single_voronoi_block() {
  VoronoiBlockParams vp;
  vp.min = Vec3(0, 0, 0);
  vp.max = Vec3(2, 2, 2);
  vp.block_size = 1.26;
  vp.seed = 3;
  const BlockMesh all = voronoi_blocks(vp);
  BlockMesh one;
  std::vector<int> renumber(all.nodes.size(), -1);
  for (std::size_t i = 0; i < all.nodes.size(); ++i)
    if (all.node_block[i] == 0) {
      renumber[i] = static_cast<int>(one.nodes.size());
      one.nodes.push_back(all.nodes[i]);
      one.node_block.push_back(0);
    }
  for (std::size_t e = 0; e < all.tetrahedra.size(); ++e)
    if (all.tet_block[e] == 0) {
      std::array<int, 4> t{};
      for (int k = 0; k < 4; ++k) t[k] = renumber[all.tetrahedra[e][k]];
      one.tetrahedra.push_back(t);
      one.tet_block.push_back(0);
    }
  one.blocks = 1;
  one.source = "block 0 of a 2 m Voronoi box (seed 3)";
  return one;
}

// Two single-tetrahedron blocks sharing a face, bonded by one interface element.
BlockMesh two_tetrahedra() {
  BlockMesh m;
  const Vec3 p[5] = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0.3, 0.3, 1), Vec3(0.6, 0.5, -0.9)};
  // block 0: tet (0,1,2,3); block 1: tet on the other side of face (0,1,2), apex 4.
  for (int k : {0, 1, 2, 3}) m.nodes.push_back(p[k]), m.node_block.push_back(0);
  for (int k : {0, 1, 2, 4}) m.nodes.push_back(p[k]), m.node_block.push_back(1);
  m.tetrahedra = {{0, 1, 2, 3}, {4, 6, 5, 7}};
  m.tet_block = {0, 1};
  m.blocks = 2;
  m.interfaces = {{0, 2, 1, 4, 6, 5}};  // (1-0) x (2-0) points from block 0 (above z = 0) to block 1 (below)
  m.interface_blocks = {{0, 1}};
  m.source = "two tetrahedra bonded across one face";
  return m;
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

  // 3. FDEM: an irregular tetrahedral block (Eq. 32) and a stiff cohesive link between two
  //    tetrahedra (two masses on the spring of a node pair).
  const ElasticMaterial rock{2500.0, 38e9, 0.25};
  BlockMesh block_mesh = single_voronoi_block();
  const BarModes block_modes = structure_modes(block_mesh, rock, 0.0);
  std::vector<double> block_u0 = block_modes.highest_mode;
  for (double& u : block_u0) u *= 1e-9;
  const std::size_t block_tets = block_mesh.tetrahedra.size();
  const SystemStudy s3 = study("tet_block", structure_model(std::move(block_mesh), rock, 1e12), block_u0,
                               block_modes.critical_step, ctx, r);
  const double link_k = 1e14;  // Pa/m: the node pairs' springs far stiffer than the tetrahedra
  BlockMesh link_mesh = two_tetrahedra();
  const BarModes link_modes = structure_modes(link_mesh, rock, link_k);
  std::vector<double> link_u0 = link_modes.highest_mode;
  for (double& u : link_u0) u *= 1e-9;
  // The two-mass formula for one node pair: 2 / sqrt(K A_pair (1/ma + 1/mb)).
  double link_formula = INFINITY;
  {
    const auto& c = link_mesh.interfaces[0];
    const double area = 0.5 * (link_mesh.nodes[c[1]] - link_mesh.nodes[c[0]]).cross(link_mesh.nodes[c[2]] - link_mesh.nodes[c[0]]).norm();
    for (int q = 0; q < 3; ++q) {
      const TetReference ra = tet_reference(link_mesh.nodes[0], link_mesh.nodes[1], link_mesh.nodes[2], link_mesh.nodes[3]);
      const TetReference rb = tet_reference(link_mesh.nodes[4], link_mesh.nodes[6], link_mesh.nodes[5], link_mesh.nodes[7]);
      const double ma = rock.density * ra.volume / 4.0, mb = rock.density * rb.volume / 4.0;
      link_formula = std::min(link_formula, 2.0 / std::sqrt(link_k * area / 3.0 * (1.0 / ma + 1.0 / mb)));
    }
  }
  const SystemStudy s4 = study("cohesive_link", structure_model(std::move(link_mesh), rock, link_k), link_u0,
                               link_modes.critical_step, ctx, r);
  r.metrics.push_back({"cohesive_link_formula_rel_error", std::fabs(s4.measured - link_formula) / link_formula, 0.0,
                       0.0, 0.01, "max", "1", "analytic",
                       "measured critical step against 2/sqrt(K A/3 (1/ma + 1/mb)) of one node pair = " +
                           seconds(link_formula) + " (the tetrahedra add ~K_tet/K_link)"});
  r.notes.push_back("tet_block: " + std::to_string(block_tets) +
                    " tetrahedra of one Voronoi block; the solver's estimate is the element eigenvalue bound "
                    "min_e 2/omega_e (Eq. 32 with L_e = smallest altitude would give " +
                    seconds(dynamic_cast<const FdemSystem&>(*structure_model(single_voronoi_block(), rock, 1e12).system).eq32_step()) +
                    ")");

  // 4. The bar through the whole run pipeline (HDF5/XDMF snapshots, series, run.json) at 0.98
  // of its measured critical step; its series is the regression reference.
  RunOptions opts = case_run_options(ctx, ctx.report_dir / "bar_run_0.98");
  opts.dt_override = 0.98 * s2.measured;
  const RunSummary run = run_scene(bar_scene, opts);
  std::filesystem::copy_file(opts.out_dir / "series.csv", ctx.report_dir / "regression" / "bar_series.csv",
                             std::filesystem::copy_options::overwrite_existing);
  r.regression.push_back({"bar_series", 1e-9, 1e-12});
  r.state_hash = run.state_hash;
  r.threads = run.threads;
  r.steps = run.steps;
  r.particles = static_cast<long>(bar_dofs);

  // 5. And at 1.02: the run must stop as unstable (exit code 3) and leave its last good state.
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

  for (const SystemStudy* s : {&s1, &s2, &s3, &s4}) {
    char margin[64];
    std::snprintf(margin, sizeof margin, "%.4g%%", 100.0 * (1.0 - s->estimate / s->measured));
    r.notes.push_back(s->label + ": exact 2/omega_max " + seconds(s->exact) + ", measured " + seconds(s->measured) +
                      ", solver estimate " + seconds(s->estimate) + " (margin " + margin + "), default step " +
                      seconds(s->used));
  }
  r.notes.push_back("growth runs start from a single mode (the spring's only mode; the bar's highest, from the "
                    "independent eigen-solve); the full-pipeline bar runs start from the scene's random field");
  // Regression: each system's steps. A change of the solver's estimate (Eq. 32 or the element
  // bound) shows here even while it stays below the limit.
  std::vector<std::vector<double>> steps_table;
  for (const SystemStudy* s : {&s1, &s2, &s3, &s4})
    steps_table.push_back({static_cast<double>(steps_table.size()), s->exact, s->measured, s->estimate, s->used});
  write_csv(ctx.report_dir / "regression" / "critical_steps.csv",
            {"system (0 spring 1 bar 2 tet_block 3 cohesive_link)", "exact [s]", "bisected [s]", "estimate [s]", "used [s]"},
            steps_table);
  r.regression.push_back({"critical_steps", 1e-9, 0.0});

  // 6. Plots: amplification against dt / dt_exact, and the envelopes at 0.98 and 1.02.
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
                  {"sweep_bar.csv", "dt_over_exact", "max_growth", "lumped bar, 40 elements", "linespoints pt 2 ps 1"},
                  {"sweep_tet_block.csv", "dt_over_exact", "max_growth", "tetrahedral block", "linespoints pt 4 ps 1"},
                  {"sweep_cohesive_link.csv", "dt_over_exact", "max_growth", "cohesive link", "linespoints pt 8 ps 1"}};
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
                {"growth_bar_102.csv", "step", "envelope_ratio", "bar, 1.02", "lines"},
                {"growth_tet_block_098.csv", "step", "envelope_ratio", "tet block, 0.98", "lines"},
                {"growth_tet_block_102.csv", "step", "envelope_ratio", "tet block, 1.02", "lines"},
                {"growth_cohesive_link_098.csv", "step", "envelope_ratio", "cohesive link, 0.98", "lines"},
                {"growth_cohesive_link_102.csv", "step", "envelope_ratio", "cohesive link, 1.02", "lines"}};
  r.plots.push_back(env);
  return r;
}

}  // namespace sphfdem::verification
