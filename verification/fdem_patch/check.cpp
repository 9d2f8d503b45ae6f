// fdem_patch: the elastic blocks of the FDEM structure (corotational linear tetrahedra with
// lumped mass, see solver/fdem/corotational_tetrahedron.hpp), on a bonded structure of
// irregular Voronoi blocks:
//   1. patch test: an affine displacement u = E X with a symmetric E gives, in every
//      tetrahedron, the exact stress lambda tr(E) I + 2 mu E, and zero net force on every node
//      inside a block (the element forces of a uniform stress cancel), to round-off;
//   2. objectivity: the free structure spun through 90 degrees by the explicit integrator stays
//      stress-free (a small-strain element would see strains of order one);
//   3. energy: the free structure vibrating in a smooth stretch conserves kinetic + elastic
//      energy over 10^4 steps at the solver's default step.
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.hpp"
#include "core/state_hash.hpp"
#include "fdem/fdem_system.hpp"
#include "harness/case.hpp"
#include "io/csv_series.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"
#include "time/central_difference.hpp"

namespace sphfdem::verification {

namespace {

constexpr long spin_steps = 200000;
constexpr long energy_steps = 10000;

double max_von_mises(const FdemSystem& sys, const std::vector<double>& u) {
  const std::vector<double> v(u.size(), 0.0);
  const MeshFields m = sys.mesh_fields(u, v);
  for (const auto& [name, values] : m.element_fields)
    if (name == "von_mises_stress") return *std::max_element(values.begin(), values.end());
  SPHFDEM_FAIL(internal, "no von_mises_stress field");
}

}  // namespace

CaseResult run_fdem_patch(const CaseContext& ctx) {
  CaseResult r;
  r.description = "corotational tetrahedra of the FDEM blocks: patch test, 90-degree spin, energy conservation";
  const Scene scene = read_scene(ctx.case_dir / "blocks.toml");
  Model model = build_model(scene);
  auto& sys = dynamic_cast<FdemSystem&>(*model.system);
  const BlockMesh& mesh = sys.mesh();
  const ElasticMaterial& rock = sys.params().rock;
  const std::size_t nn = mesh.nodes.size();
  StateHash hash;

  // 1. Patch test.
  {
    Mat3 E;
    E << 2e-4, 5e-5, -3e-5, 5e-5, -1e-4, 4e-5, -3e-5, 4e-5, 1.5e-4;
    std::vector<double> u(3 * nn), f(3 * nn);
    for (std::size_t i = 0; i < nn; ++i) {
      const Vec3 d = E * mesh.nodes[i];
      for (int k = 0; k < 3; ++k) u[3 * i + k] = d[k];
    }
    // Lame's parameters from the scene's E and nu, written here (not the solver's own).
    const double young = scene.structure->youngs_modulus, nu = scene.structure->poisson_ratio;
    const double lame_mu = young / (2.0 * (1.0 + nu)), lame_lambda = young * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    Mat3 exact = 2.0 * lame_mu * E;
    exact.diagonal().array() += lame_lambda * E.trace();
    double worst = 0.0;
    for (std::size_t e = 0; e < mesh.tetrahedra.size(); ++e) {
      const auto& t = mesh.tetrahedra[e];
      Vec3 x[4];
      for (int k = 0; k < 4; ++k) x[k] = mesh.nodes[t[k]] + E * mesh.nodes[t[k]];
      const TetReference ref = tet_reference(mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]], mesh.nodes[t[3]]);
      TetResponse resp;
      tet_response(ref, rock, x, resp, true);
      worst = std::max(worst, (resp.stress - exact).norm() / exact.norm());
    }
    sys.reset_history();
    sys.forces(u, f);
    // Nodes inside a block: on no block face (outer or interface).
    std::vector<char> on_face(nn, 0);
    for (const auto& face : mesh.outer_faces)
      for (int k : face) on_face[k] = 1;
    for (const auto& c : mesh.interfaces)
      for (int k : c) on_face[k] = 1;
    double worst_force = 0.0;
    long inside = 0;
    const double scale = exact.norm() * std::pow(scene.structure->block_size, 2);
    for (std::size_t i = 0; i < nn; ++i) {
      if (on_face[i]) continue;
      ++inside;
      worst_force = std::max(worst_force, Vec3(f[3 * i], f[3 * i + 1], f[3 * i + 2]).norm() / scale);
    }
    r.metrics.push_back({"patch_stress_rel_error", worst, 0.0, 0.0, 1e-10, "max", "1", "analytic",
                         "worst |sigma - (lambda tr E I + 2 mu E)| / |exact| over " +
                             std::to_string(mesh.tetrahedra.size()) + " tetrahedra"});
    r.metrics.push_back({"patch_interior_force", worst_force, 0.0, 0.0, 1e-10, "max", "1", "analytic",
                         "worst |net force| / (|sigma| block_size^2) over the " + std::to_string(inside) +
                             " nodes inside blocks"});
    hash.add(f);
  }

  // 2. Spin through 90 degrees about z, free, from a rigid-rotation velocity field. The
  // physical centrifugal stress, about rho omega^2 R^2, is ~1e-8 E at this rate.
  {
    sys.reset_history();
    const double dt = model.dt;
    const double omega = 0.5 * std::numbers::pi / (static_cast<double>(spin_steps) * dt);
    Vec3 centre = Vec3::Zero();
    for (const auto& x : mesh.nodes) centre += x;
    centre /= static_cast<double>(nn);
    std::vector<double> u0(3 * nn, 0.0), v0(3 * nn, 0.0);
    for (std::size_t i = 0; i < nn; ++i) {
      const Vec3 v = Vec3(0, 0, omega).cross(mesh.nodes[i] - centre);
      for (int k = 0; k < 3; ++k) v0[3 * i + k] = v[k];
    }
    CentralDifference cd(sys, u0, v0, dt);
    std::vector<std::vector<double>> trace;
    double worst = 0.0;
    for (long n = 1; n <= spin_steps; ++n) {
      cd.step();
      if (n % 2500 == 0) {
        const double vm = max_von_mises(sys, cd.displacement());
        worst = std::max(worst, vm);
        // The angle turned: rotation of the best-fit rigid motion of all nodes (polar factor of
        // sum (x - c)(X - c)^T), so that vibration of one node does not masquerade as turning.
        Mat3 A = Mat3::Zero();
        Vec3 c = Vec3::Zero();
        for (std::size_t i = 0; i < nn; ++i)
          c += mesh.nodes[i] + Vec3(cd.displacement()[3 * i], cd.displacement()[3 * i + 1], cd.displacement()[3 * i + 2]);
        c /= static_cast<double>(nn);
        for (std::size_t i = 0; i < nn; ++i) {
          const Vec3 x = mesh.nodes[i] +
                         Vec3(cd.displacement()[3 * i], cd.displacement()[3 * i + 1], cd.displacement()[3 * i + 2]);
          A += (x - c) * (mesh.nodes[i] - centre).transpose();
        }
        Mat3 R;
        polar_rotation(A, R);
        const double angle = std::atan2(R(1, 0), R(0, 0));
        trace.push_back({angle * 180.0 / std::numbers::pi, vm / rock.youngs_modulus});
      }
    }
    const double angle = trace.back()[0];
    double radius = 0.0;
    for (const auto& x : mesh.nodes) radius = std::max(radius, Vec3(x - centre).head<2>().norm());
    char physical[200];
    std::snprintf(physical, sizeof physical,
                  "spin: omega = %.4g rad/s; the physical centrifugal stress scale rho omega^2 R^2 / E = %.3g (R = %.3g m)",
                  omega, rock.density * omega * omega * radius * radius / rock.youngs_modulus, radius);
    r.notes.push_back(physical);
    write_csv(ctx.report_dir / "spin.csv", {"angle_deg", "max_von_mises_over_E"}, trace);
    // Regression: the spin's trace. The stress is round-off of a rigid rotation, so it is compared
    // to an absolute 1e-12 of E; the angle to 1e-9.
    write_csv(ctx.report_dir / "regression" / "spin.csv", {"angle_deg", "max_von_mises_over_E"}, trace);
    r.regression.push_back({"spin", 1e-9, 1e-12});
    r.metrics.push_back({"spin_max_von_mises_over_E", worst / rock.youngs_modulus, 0.0, 0.0, 1e-6, "max", "1",
                         "analytic",
                         "largest von Mises stress / E while the free structure turns through " +
                             std::to_string(angle) + " degrees in " + std::to_string(spin_steps) + " steps"});
    r.metrics.push_back({"spin_angle_deg", angle, 90.0, 0.0, 0.005, "rel", "deg", "analytic",
                         "angle of the best-fit rotation of all nodes; rigid rotation at the initial rate gives 90"});
    hash.add(cd.displacement());
    Plot plot;
    plot.file = "spin_stress.png";
    plot.title = "free structure spun through 90 degrees: largest von Mises stress / E";
    plot.xlabel = "angle turned [deg]";
    plot.ylabel = "max von Mises / E";
    plot.logy = true;
    plot.extra = {"set arrow from graph 0, first 1e-6 to graph 1, first 1e-6 nohead dt 2 lw 2 lc rgb 'red'",
                  "set label 'gate' at graph 0.02, first 1.5e-6"};
    plot.series = {{"spin.csv", "angle_deg", "max_von_mises_over_E", "corotational tetrahedra", "linespoints"}};
    r.plots.push_back(plot);
  }

  // 3. Energy: a smooth stretch along x released from rest, 10^4 steps at the default step.
  {
    sys.reset_history();
    std::vector<double> u0(3 * nn, 0.0), v0(3 * nn, 0.0);
    const double length = scene.structure->max[0] - scene.structure->min[0];
    for (std::size_t i = 0; i < nn; ++i)
      u0[3 * i] = 1e-7 * length * std::sin(std::numbers::pi * (mesh.nodes[i].x() / length - 0.5));
    CentralDifference cd(sys, u0, v0, model.dt);
    // Reference of the staggered energy: at step 0 it is 1/2 v_{-1/2} M v_{1/2} + U(u0).
    const double e0 = cd.staggered_kinetic_energy() + sys.strain_energy(u0);
    const double e0_plain = sys.strain_energy(u0);  // at rest
    double worst = 0.0, worst_plain = 0.0;
    std::vector<std::vector<double>> trace;
    std::vector<double> plain;
    for (long n = 1; n <= energy_steps; ++n) {
      cd.step();
      const double u = sys.strain_energy(cd.displacement());
      const double e = cd.staggered_kinetic_energy() + u;
      const double ep = cd.kinetic_energy() + u;
      worst = std::max(worst, std::fabs(e - e0) / e0);
      worst_plain = std::max(worst_plain, std::fabs(ep - e0_plain) / e0_plain);
      plain.push_back(ep);
      if (n % 20 == 0) trace.push_back({cd.time(), (e - e0) / e0, (ep - e0_plain) / e0_plain});
    }
    // Secular drift of the plain energy: mean over the last 10% of the run against the first 10%.
    const std::size_t tenth = plain.size() / 10;
    double first = 0.0, last = 0.0;
    for (std::size_t i = 0; i < tenth; ++i) first += plain[i], last += plain[plain.size() - 1 - i];
    const double drift = std::fabs(last - first) / first;
    write_csv(ctx.report_dir / "energy.csv", {"time_s", "staggered_rel_change", "plain_rel_change"}, trace);
    // Regression: the energy's trace. The plain energy's O((omega dt)^2) fluctuation follows the
    // stiffness and the mass, so a change of the element of 1e-6 shows here.
    write_csv(ctx.report_dir / "regression" / "vibration_energy.csv",
              {"time_s", "staggered_rel_change", "plain_rel_change"}, trace);
    r.regression.push_back({"vibration_energy", 1e-9, 1e-12});
    r.metrics.push_back({"vibration_energy_rel_drift", worst, 0.0, 0.0, 1e-3, "max", "1", "analytic",
                         "largest |E(t) - E(0)| / E(0) over 10^4 steps at dt = " + std::to_string(model.dt) +
                             " s (0.9 of the stable estimate); E = 1/2 v_{n-1/2} M v_{n+1/2} + U(u_n), the energy "
                             "the scheme conserves"});
    r.metrics.push_back({"vibration_plain_energy_secular_drift", drift, 0.0, 0.0, 1e-3, "max", "1", "analytic",
                         "|mean of 1/2 v_n M v_n + U over the last 1000 steps / over the first 1000 - 1|"});
    r.metrics.push_back({"vibration_plain_energy_fluctuation", worst_plain, 0.0, 0.0, 1e-2, "max", "1", "analytic",
                         "largest |1/2 v_n M v_n + U - E(0)| / E(0): the scheme's bounded O((omega dt)^2) error"});
    const DamageStatistics d = sys.damage_statistics();
    r.notes.push_back("vibration stays elastic: " + std::to_string(d.damaged) + " damaged interfaces");
    Plot plot;
    plot.file = "vibration_energy.png";
    plot.title = "free vibration: relative change of kinetic + elastic energy";
    plot.xlabel = "time [s]";
    plot.ylabel = "(E - E0) / E0";
    plot.series = {{"energy.csv", "time_s", "plain_rel_change", "1/2 v_n M v_n + U(u_n)", "lines"},
                   {"energy.csv", "time_s", "staggered_rel_change", "1/2 v_{n-1/2} M v_{n+1/2} + U(u_n)", "lines"}};
    r.plots.push_back(plot);
    hash.add(cd.displacement());
  }
  r.notes.push_back(std::string("structure: ") + structure_record(sys).dump());
  r.state_hash = hash.hex();
  r.particles = static_cast<long>(nn);
  r.steps = spin_steps + energy_steps;
  return r;
}

}  // namespace sphfdem::verification
