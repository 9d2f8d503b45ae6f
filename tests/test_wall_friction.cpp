// Coulomb walls of particles for a soil (sph/wall_friction.hpp): the mirror of the deviator in
// the wall's plane, and a block of soil on a bed of them (tests/data/soil_on_coulomb_bed.toml)
// against the closed forms of a block on an inclined plane: it slides at g (sin theta - mu cos
// theta) above the friction angle, freely at g sin theta on a smooth wall, and stays where it is
// below it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "io/csv_series.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"
#include "sph/granular_flow.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

constexpr double g = 9.81;

// The mirror keeps the normal stress on the plane and the stresses within it, and reverses the
// shear across it: the mean of a tensor and its mirror has no shear traction on the plane.
TEST(WallFriction, MirrorInThePlaneCancelsTheShearTractionAndKeepsTheNormalOne) {
  const double s[6] = {-300.0, -250.0, -1000.0, 20.0, 180.0, -40.0};  // xx, yy, zz, xy, xz, yz
  double flat[6];
  std::copy(s, s + 6, flat);
  const double z[3] = {0.0, 0.0, 1.0};
  reflect_in_plane(z, flat);
  const double expected[6] = {-300.0, -250.0, -1000.0, 20.0, -180.0, 40.0};
  for (int a = 0; a < 6; ++a) EXPECT_DOUBLE_EQ(flat[a], expected[a]) << a;
  // An inclined plane: n = (1, 2, 2) / 3.
  const double n[3] = {1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0};
  double m[6];
  std::copy(s, s + 6, m);
  reflect_in_plane(n, m);
  auto traction = [&](const double* t, double out[3]) {
    out[0] = t[0] * n[0] + t[3] * n[1] + t[4] * n[2];
    out[1] = t[3] * n[0] + t[1] * n[1] + t[5] * n[2];
    out[2] = t[4] * n[0] + t[5] * n[1] + t[2] * n[2];
  };
  double ts[3], tm[3];
  traction(s, ts);
  traction(m, tm);
  const double ns = ts[0] * n[0] + ts[1] * n[1] + ts[2] * n[2], nm = tm[0] * n[0] + tm[1] * n[1] + tm[2] * n[2];
  EXPECT_NEAR(nm, ns, 1e-12 * std::fabs(ns));  // the normal stress on the plane is kept
  for (int a = 0; a < 3; ++a) {
    const double mean_shear = 0.5 * ((ts[a] - ns * n[a]) + (tm[a] - nm * n[a]));
    EXPECT_NEAR(mean_shear, 0.0, 1e-12 * std::fabs(ns)) << a;
  }
  EXPECT_NEAR(m[0] + m[1] + m[2], s[0] + s[1] + s[2], 1e-12 * std::fabs(s[2]));  // the trace is kept
  // A zero normal (a wall with no soil near) leaves the tensor as it is.
  const double none[3] = {0.0, 0.0, 0.0};
  double same[6];
  std::copy(s, s + 6, same);
  reflect_in_plane(none, same);
  for (int a = 0; a < 6; ++a) EXPECT_EQ(same[a], s[a]);
}

struct BlockRun {
  std::vector<double> t, vx;  // series rows: time [s], the block's mean velocity down the slope [m/s]
  double dp = 0.0;
};

// The block of soil_on_coulomb_bed.toml, with gravity tilted by theta and the bed's mu, to 0.6 s.
BlockRun run_block(double theta_deg, double mu, const std::string& tag,
                   const std::string& file = "tests/data/soil_on_coulomb_bed.toml") {
  const test::TempDir dir("wall_friction_" + tag);
  const double th = theta_deg * M_PI / 180.0;
  const std::string gravity = "sph.body_acceleration=[" + std::to_string(g * std::sin(th)) + ",0.0," +
                              std::to_string(-g * std::cos(th)) + "]";
  const bool surface = file.find("surface") != std::string::npos;
  const Scene scene = read_scene(std::filesystem::path(SPHFDEM_SOURCE_DIR) / file, SceneUse::run,
                                 {gravity, (surface ? "surface.0.friction=" : "wall_box.0.friction=") + std::to_string(mu),
                                  "run.end_time=0.6",
                                  "output.series_interval=0.002", "output.snapshot_interval=0.6"});
  RunOptions o;
  o.quiet = true;
  o.threads = 1;
  o.out_dir = dir / "run";
  (void)run_scene(scene, o);
  const CsvTable series = read_csv(o.out_dir / "series.csv");
  return {series.values("time [s]"), series.values("mean_vx [m/s]"), scene.sph->dp};
}

// The least-squares slope of vx over the rows in [t0, t1].
double acceleration(const BlockRun& r, double t0, double t1) {
  double n = 0, st = 0, sv = 0, stt = 0, stv = 0;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    if (r.t[k] < t0 || r.t[k] > t1) continue;
    n += 1, st += r.t[k], sv += r.vx[k], stt += r.t[k] * r.t[k], stv += r.t[k] * r.vx[k];
  }
  return (n * stv - st * sv) / (n * stt - st * st);
}

// The displacement down the slope over [t0, t1], from the rows (trapezoids).
double displacement(const BlockRun& r, double t0, double t1) {
  double d = 0.0;
  for (std::size_t k = 1; k < r.t.size(); ++k)
    if (r.t[k - 1] >= t0 && r.t[k] <= t1) d += 0.5 * (r.vx[k] + r.vx[k - 1]) * (r.t[k] - r.t[k - 1]);
  return d;
}

// 30 degrees, mu = 0.3 < tan 30: the block slides at g (sin - mu cos). It starts unstressed and
// rings on its own stiffness at first (the bed's normal force swings between about 8 and 36 N
// about its 26 N weight); a fit over [0.1, 0.6] s averages the ringing out. Measured +0.30 %.
TEST(WallFriction, ABlockAboveItsFrictionAngleSlidesAtGSinMinusMuCos) {
  const double th = 30.0 * M_PI / 180.0, mu = 0.3;
  const BlockRun r = run_block(30.0, mu, "slide");
  const double expected = g * (std::sin(th) - mu * std::cos(th));
  EXPECT_NEAR(acceleration(r, 0.1, 0.6), expected, 0.01 * expected);
}

// A smooth wall (mu = 0) is free slip: no drag from the wall particles, the block accelerates at
// g sin theta (a no-slip wall holds it).
TEST(WallFriction, ABlockOnASmoothWallSlidesFreely) {
  const BlockRun r = run_block(30.0, 0.0, "smooth");
  const double expected = g * std::sin(30.0 * M_PI / 180.0);
  EXPECT_NEAR(acceleration(r, 0.1, 0.6), expected, 0.005 * expected);
}

// 10 degrees, mu = 0.3 > tan 10 = 0.176: after the first settling (the block shears elastically
// by about 0.1 mm as it falls onto its stiffness) it stays where it is, to issue 17's 1e-3 dp over
// [0.3, 0.6] s. Before the prediction of the step's end took the friction in (SphSystem::predict),
// the rows above the stuck ones crept at 0.4 mm/s, 2e-3 dp per step of 0.1 s.
TEST(WallFriction, ABlockBelowItsFrictionAngleStaysWhereItIs) {
  const BlockRun r = run_block(10.0, 0.3, "stick");
  EXPECT_LT(std::fabs(displacement(r, 0.3, 0.6)), 1e-3 * r.dp);
  EXPECT_LT(std::fabs(r.vx.back()), 1e-5);
}

// The same block on a penalty surface with Coulomb friction (Eq. 8-9, contact/particle_surface):
// at rest at 10 degrees. Before the step's prediction took the surfaces' friction in, it crept
// 57 um over [0.3, 0.6] s (0.16 mm/s at the end); now 2.2 um.
TEST(WallFriction, ABlockOnAFrictionalSurfaceBelowItsFrictionAngleStaysWhereItIs) {
  const BlockRun r = run_block(10.0, 0.3, "surface_stick", "tests/data/soil_on_surface.toml");
  EXPECT_LT(std::fabs(displacement(r, 0.3, 0.6)), 1e-3 * r.dp);
}

}  // namespace
}  // namespace sphfdem
