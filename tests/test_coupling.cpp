// The coupling of flow and blocks: boundary particles carried by tetrahedra
// (model/structure_boundary), the flow's force on named walls, and the energy budget of the
// kick-drift-kick step with predicted rates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/random.hpp"
#include "geometry/block_mesh.hpp"
#include "io/csv_series.hpp"
#include "model/model.hpp"
#include "model/structure_boundary.hpp"
#include "scene/scene.hpp"
#include "model/sph_setup.hpp"
#include "sph/sph_system.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

// Distance from a point inside an axis-aligned box to the box's surface.
double inside_distance(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  double d = INFINITY;
  for (int a = 0; a < 3; ++a) d = std::min({d, p[a] - lo[a], hi[a] - p[a]});
  return d;
}

TEST(StructureBoundary, LatticeSitesInsideTheTetrahedraWithinReachOfTheFaces) {
  const Vec3 lo(0.3, 0.0, 0.0), hi(0.36, 0.16, 0.4);
  const BlockMesh mesh = box_blocks(lo, hi, {1, 3, 8});
  const double dp = 0.02;
  for (double reach : {0.052, 0.015}) {
    const auto points = carried_boundary_points(mesh, dp, Vec3::Zero(), reach);
    // Brute force: every lattice site (i + 1/2) dp inside the box within reach of its surface.
    std::size_t expected = 0;
    for (int k = 0; k < 20; ++k)
      for (int j = 0; j < 8; ++j)
        for (int i = 15; i < 18; ++i)
          if (inside_distance(dp * Vec3(i + 0.5, j + 0.5, k + 0.5), lo, hi) <= reach) ++expected;
    ASSERT_EQ(points.size(), expected) << "reach " << reach;
    std::vector<double> x;
    for (const Vec3& n : mesh.nodes) x.insert(x.end(), {n.x(), n.y(), n.z()});
    const auto pos = carried_positions(mesh, points, x.data());
    for (std::size_t q = 0; q < points.size(); ++q) {
      double sum = 0.0;
      for (double w : points[q].weight) {
        EXPECT_GE(w, -1e-9);
        sum += w;
      }
      EXPECT_NEAR(sum, 1.0, 1e-12);
      // On a lattice site, within the box, within reach of its surface.
      for (int a = 0; a < 3; ++a) {
        const double cell = pos[q][a] / dp - 0.5;
        EXPECT_NEAR(cell, std::round(cell), 1e-9);
      }
      EXPECT_LE(inside_distance(pos[q], lo, hi), reach + 1e-12);
      EXPECT_GE(inside_distance(pos[q], lo, hi), 0.0);
    }
  }
  // Far from the mesh's lattice: a site is kept only inside the tetrahedra.
  const auto offset = carried_boundary_points(mesh, dp, Vec3(0.005, 0.0, 0.0), 0.052);
  EXPECT_EQ(offset.size(), 3u * 8u * 20u);  // x = 0.315, 0.335, 0.355: 3 sites, all in reach
}

TEST(StructureBoundary, ForcesReachTheNodesWithTheirTotalAndMoment) {
  const BlockMesh mesh = box_blocks(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.2), {1, 1, 2});
  const auto points = carried_boundary_points(mesh, 0.02, Vec3::Zero(), 0.03);
  ASSERT_FALSE(points.empty());
  Random rng(7);
  // Moved nodes: the points follow by their weights; velocities likewise.
  std::vector<double> x, v;
  for (const Vec3& n : mesh.nodes) {
    x.insert(x.end(), {n.x() + 0.01 * rng.uniform(), n.y(), n.z() - 0.01 * rng.uniform()});
    v.insert(v.end(), {rng.uniform(), 0.5, -rng.uniform()});
  }
  std::vector<double> state;
  carried_states(mesh, points, x.data(), v.data(), state);
  const auto pos = carried_positions(mesh, points, x.data());
  ASSERT_EQ(state.size(), 6 * points.size());
  for (std::size_t q = 0; q < points.size(); ++q)
    for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(state[6 * q + a], pos[q][a]);
  std::vector<double> force(3 * points.size()), f(x.size(), 0.0);
  Vec3 total = Vec3::Zero(), moment = Vec3::Zero();
  for (std::size_t q = 0; q < points.size(); ++q) {
    const Vec3 F(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    for (int a = 0; a < 3; ++a) force[3 * q + a] = F[a];
    total += F, moment += pos[q].cross(F);
  }
  add_carried_forces(mesh, points, force, f.data());
  Vec3 node_total = Vec3::Zero(), node_moment = Vec3::Zero();
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n) {
    const Vec3 F(f[3 * n], f[3 * n + 1], f[3 * n + 2]), r(x[3 * n], x[3 * n + 1], x[3 * n + 2]);
    node_total += F, node_moment += r.cross(F);
  }
  EXPECT_LT((node_total - total).norm(), 1e-12);
  EXPECT_LT((node_moment - moment).norm(), 1e-12);  // linear weights keep the moment too
}

// A periodic layer of water on a floor of wall particles: the floor's reported force is the
// layer's weight; falling from rest density onto it, the budget closes.
std::string layer_on_wall_box(bool hydrostatic) {
  return std::string(R"([run]
end_time = 0.3
[output]
series_interval = 0.005
snapshots = false
[material]
eos = "tait"
reference_density = 1000.0
sound_speed = 30.0
rheology = "newtonian"
dynamic_viscosity = 1.0
[sph]
dp = 0.04
body_acceleration = [0.0, 0.0, -9.81]
artificial_viscosity = 0.1
density_diffusion = 0.1
kernel_correction = false
hydrostatic_start = )") + (hydrostatic ? "true" : "false") + R"(
[domain]
min = [0.0, 0.0, -0.2]
max = [0.32, 0.32, 0.5]
periodic = [true, true, false]
[[fluid_box]]
min = [0.0, 0.0, 0.0]
max = [0.32, 0.32, 0.32]
[[wall_box]]
name = "floor"
report_force = true
min = [0.0, 0.0, -0.12]
max = [0.32, 0.32, 0.0]
[[surface]]
name = "lid"
kind = "rectangle"
corner = [-1.0, -1.0, 0.45]
edge1 = [3.0, 0.0, 0.0]
edge2 = [0.0, 3.0, 0.0]
)";
}

// Runs the layer quietly into dir and returns its series. One thread: ctest runs two tests at
// once on two cores, and two threaded runs time-slice each other's parallel regions and crawl
// (measured: a 4 s test took minutes beside ParticleSurfaceContact.FloorCarries...).
CsvTable run_layer(bool hydrostatic, const test::TempDir& dir) {
  const Scene scene = read_scene_string(layer_on_wall_box(hydrostatic), "layer.toml");
  RunOptions o;
  o.quiet = true;
  o.threads = 1;
  o.out_dir = dir.path();
  run_scene(scene, o);
  return read_csv(dir / "series.csv");
}

TEST(WallGroups, WallBoxWithReportForceCarriesTheWeightOfALayerAtRest) {
  // Without report_force the box's reactions are neither computed nor written.
  {
    std::string text = layer_on_wall_box(true);
    text.replace(text.find("report_force = true\n"), 20, "");
    const SphSystem quiet(sph_setup(read_scene_string(text, "layer.toml")));
    EXPECT_EQ(quiet.wall_groups(), 0u);
    const SphSystem reporting(sph_setup(read_scene_string(layer_on_wall_box(true), "layer.toml")));
    ASSERT_EQ(reporting.wall_groups(), 1u);
    EXPECT_EQ(reporting.wall_group_name(0), "floor");
  }
  test::TempDir dir("wallgroup");
  const CsvTable t = run_layer(true, dir);
  const auto time = t.values("time [s]"), fz = t.values("force_floor_z [N]"), fx = t.values("force_floor_x [N]");
  double weight = 0.0;  // the hydrostatic start's masses: rho(depth) dp^3 per particle
  {
    const double rho0 = 1000.0, c0 = 30.0, dp = 0.04, g = 9.81;
    for (int k = 0; k < 8; ++k) {
      const double p = rho0 * g * (0.32 - (k + 0.5) * dp);
      weight += 64.0 * rho0 * std::pow(1.0 + 7.0 * p / (rho0 * c0 * c0), 1.0 / 7.0) * dp * dp * dp * g;
    }
  }
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    EXPECT_NEAR(fx[i], 0.0, 1e-9 * weight);  // a periodic layer pushes straight down
    if (time[i] > 0.1) sum += -fz[i], ++n;
  }
  EXPECT_NEAR(sum / n, weight, 0.01 * weight);
}

TEST(EnergyBudget, ALayerFallingOntoWallsClosesItsBudget) {
  // Starting at rest density the layer falls onto the floor and rings; the budget (the lid's
  // contact turns it on, no particle reaches it) must close to a fraction of what moved. With the
  // rates at mid-step velocity and density it did not: the imbalance grew with time, at first
  // order in dt (hydrostatic_wall README).
  test::TempDir dir("budget");
  const CsvTable t = run_layer(false, dir);
  const auto imbalance = t.values("energy_imbalance [J]"), scale = t.values("energy_scale [J]");
  double worst = 0.0;
  for (double v : imbalance) worst = std::max(worst, std::fabs(v));
  ASSERT_GT(scale.back(), 0.0);
  EXPECT_LT(worst / scale.back(), 1e-3) << "worst imbalance " << worst << " J of " << scale.back() << " J moved";
}

// A weakly viscous block sliding down a 45-degree surface with friction, its viscous term
// implicit against explicit. The implicit mode's first version took every rate at the step's
// start velocity: a first-order scheme for the pressure and the artificial viscosity, under
// which this block's kinetic energy ran 18 % high by 0.12 s and its budget opened by 70 %.
std::string sliding_block(const std::string& rheology, const std::string& integration) {
  return "[run]\nend_time = 0.15\nthreads = 1\n[output]\nseries_interval = 0.01\nsnapshot_interval = 0.0\n"
         "[material]\neos = \"tait\"\nreference_density = 1000.0\nsound_speed = 20.0\n" +
         rheology +
         "[sph]\ndp = 0.02\nbody_acceleration = [6.936718, 0.0, -6.936718]\nartificial_viscosity = 0.1\n"
         "hydrostatic_start = true\nviscosity_integration = \"" +
         integration +
         "\"\n[domain]\nmin = [-0.1, -0.1, -0.1]\nmax = [1.5, 0.4, 0.6]\n"
         "[[fluid_box]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.2, 0.2, 0.1]\n"
         "[[surface]]\nname = \"bed\"\nkind = \"rectangle\"\ncorner = [-0.1, -0.1, 0.0]\nedge1 = [1.6, 0.0, 0.0]\n"
         "edge2 = [0.0, 0.5, 0.0]\nfriction = 0.3\n";
}

TEST(ImplicitViscosity, AWeaklyViscousSlideMatchesTheExplicitRun) {
  const std::vector<std::string> rheologies = {
      "rheology = \"newtonian\"\ndynamic_viscosity = 0.01\n",
      "rheology = \"bingham\"\nyield_stress = 0.0\nfriction_angle = 35.0\neta0 = 5000.0\nconsistency = 1.0\n"};
  for (const std::string& rheology : rheologies) {
    CsvTable runs[2];
    const char* modes[2] = {"explicit", "implicit"};
    for (int k = 0; k < 2; ++k) {
      test::TempDir dir(std::string("slide_") + modes[k]);
      RunOptions o;
      o.quiet = true;
      o.threads = 1;
      o.out_dir = dir.path();
      run_scene(read_scene_string(sliding_block(rheology, modes[k]), "slide.toml"), o);
      runs[k] = read_csv(dir / "series.csv");
    }
    const double ke_explicit = runs[0].values("fluid_kinetic [J]").back();
    const double ke_implicit = runs[1].values("fluid_kinetic [J]").back();
    EXPECT_NEAR(ke_implicit, ke_explicit, 0.01 * ke_explicit) << rheology;
    const auto imbalance = runs[1].values("energy_imbalance [J]");
    const double scale = runs[1].values("energy_scale [J]").back();
    double worst = 0.0;
    for (double v : imbalance) worst = std::max(worst, std::fabs(v));
    EXPECT_LT(worst / scale, 1e-3) << rheology << ": worst imbalance " << worst << " J of " << scale << " J";
  }
}

// A nearly rigid block held by friction on a 10-degree slope (mu = 0.3 > tan 10 deg; the frame
// is the slope's, gravity tilted, the bed a flat surface), its viscous term implicit. It does not
// accelerate, so its momentum balance asks the bed's tangential reaction to carry the weight's
// tangential component, W sin 10 deg. The reported friction used to be the last kick's alone,
// while the step's first kick, on the velocity the implicit solve hands the stuck particles,
// takes a share of it too.
TEST(SurfaceForce, FrictionHoldingABlockOnASlopeBalancesItsWeight) {
  const double theta = 10.0 * M_PI / 180.0, g = 9.81;
  char body[96];
  std::snprintf(body, sizeof body, "body_acceleration = [%.17g, 0.0, %.17g]\n", g * std::sin(theta), -g * std::cos(theta));
  const std::string scene =
      std::string("[run]\nend_time = 0.3\nthreads = 1\n[output]\nseries_interval = 0.005\nsnapshot_interval = 0.0\n"
                  "[material]\neos = \"tait\"\nreference_density = 1000.0\nsound_speed = 20.0\nrheology = \"bingham\"\n"
                  "yield_stress = 1.0e5\neta0 = 1.0e6\nconsistency = 1.0\n"
                  "[sph]\ndp = 0.02\nartificial_viscosity = 0.1\nviscosity_integration = \"implicit\"\n") +
      body +
      "[domain]\nmin = [-0.1, -0.1, -0.1]\nmax = [0.3, 0.2, 0.2]\n"
      "[[fluid_box]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.1, 0.1, 0.06]\n"
      "[[surface]]\nname = \"bed\"\nkind = \"rectangle\"\ncorner = [-0.1, -0.1, 0.0]\nedge1 = [0.4, 0.0, 0.0]\n"
      "edge2 = [0.0, 0.3, 0.0]\nfriction = 0.3\n";
  test::TempDir dir("held_block");
  const RunSummary run = run_scene(read_scene_string(scene, "held.toml"), RunOptions{dir.path(), 1, true});
  const double weight = run.record["fluid_particles"].get<double>() * 1000.0 * 0.02 * 0.02 * 0.02 * g;
  const CsvTable s = read_csv(dir / "series.csv");
  const auto time = s.values("time [s]"), fx = s.values("force_bed_x [N]"), fz = s.values("force_bed_z [N]");
  // The mean over the second half, after the landing on the penalty springs has rung down.
  double tangential = 0.0, normal = 0.0, rows = 0.0;
  for (std::size_t i = 0; i < time.size(); ++i) {
    if (time[i] < 0.15) continue;
    tangential += fx[i], normal -= fz[i], rows += 1.0;
  }
  tangential /= rows, normal /= rows;
  EXPECT_NEAR(tangential, weight * std::sin(theta), 0.01 * weight * std::sin(theta));
  EXPECT_NEAR(normal, weight * std::cos(theta), 0.01 * weight * std::cos(theta));
}

}  // namespace
}  // namespace sphfdem
