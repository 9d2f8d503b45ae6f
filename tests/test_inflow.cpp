// Inflow: hydrograph integrals, the particle count within one particle volume of the
// released volume, and a run whose series checks it at every output time.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "io/csv_series.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"
#include "sph/inflow.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

TEST(Hydrograph, TriangularHoldsItsVolume) {
  const Hydrograph h = Hydrograph::triangular(4e4, 120.0, 40.0);  // the paper's G62 inflow shape
  EXPECT_NEAR(h.peak(), 2.0 * 4e4 / 120.0, 1e-9);
  EXPECT_NEAR(h.total(), 4e4, 1e-7);
  EXPECT_NEAR(h.volume(40.0), 0.5 * 40.0 * h.peak(), 1e-7);
  EXPECT_NEAR(h.discharge(20.0), 0.5 * h.peak(), 1e-9);
  EXPECT_EQ(h.discharge(-1.0), 0.0);
  EXPECT_EQ(h.discharge(121.0), 0.0);
  EXPECT_NEAR(h.volume(500.0), 4e4, 1e-7);
}

TEST(Hydrograph, TableIsPiecewiseLinearAndValidated) {
  const Hydrograph h({0.0, 10.0, 20.0}, {1.0, 3.0, 3.0}, "t");
  EXPECT_NEAR(h.volume(10.0), 20.0, 1e-12);
  EXPECT_NEAR(h.volume(15.0), 35.0, 1e-12);
  EXPECT_THROW(Hydrograph({0.0, 0.0}, {1.0, 1.0}, "t"), Error);   // times must increase
  EXPECT_THROW(Hydrograph({0.0, 1.0}, {1.0, -1.0}, "t"), Error);  // no negative discharge
  EXPECT_THROW(Hydrograph({0.0}, {1.0}, "t"), Error);
}

TEST(InflowSource, ReleasedCountStaysWithinOneParticleVolume) {
  InflowParams p;
  p.center = {0, 0, 0}, p.normal = {1, 0, 0}, p.tangent = {0, 1, 0};
  p.width = 0.1, p.height = 0.05, p.speed = 1.0;
  p.triangular_volume = 1e-3, p.triangular_duration = 0.4, p.triangular_peak_time = 0.1;
  const double dp = 0.01;
  const InflowSource src(p, dp);
  EXPECT_EQ(src.sites(), 50u);
  for (int k = 0; k <= 500; ++k) {
    const double t = 1e-3 * k;
    const double released = static_cast<double>(src.due(t)) * dp * dp * dp;
    const double wanted = src.hydrograph().volume(t);
    ASSERT_LE(released, wanted + 1e-15) << t;
    ASSERT_LT(wanted - released, dp * dp * dp) << t;
  }
  // A released particle starts on the rectangle and leaves along the normal at the speed.
  const auto s = src.particle(0, 0.4);
  EXPECT_DOUBLE_EQ(s[3], 1.0);
  EXPECT_GT(s[0], 0.0);
}

TEST(Inflow, RunReleasesTheHydrographVolumeAtEveryOutputTime) {
  const Scene scene = read_scene(std::filesystem::path(SPHFDEM_SOURCE_DIR) / "tests" / "data" / "inflow_channel.toml");
  test::TempDir dir("inflow");
  RunOptions o;
  o.out_dir = dir / "run";
  o.quiet = true;
  o.threads = 1;
  (void)run_scene(scene, o);
  const CsvTable t = read_csv(dir / "run" / "series.csv");
  const auto wanted = t.values("inflow_volume [m^3]"), released = t.values("released_volume [m^3]");
  const auto count = t.values("fluid_particles"), removed = t.values("removed_particles");
  const double vp = 1e-6;
  ASSERT_GT(t.rows.size(), 40u);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    EXPECT_LE(released[r], wanted[r] + 1e-15) << "row " << r;
    EXPECT_LT(wanted[r] - released[r], vp) << "row " << r;
    // Released = in the domain + removed (issue 18's mass check), to round-off.
    EXPECT_NEAR((count[r] + removed[r]) * vp, released[r], 1e-15) << "row " << r;
  }
  EXPECT_NEAR(released.back(), 1e-3, vp);  // all of it, by the end
}

// With implicit viscosity the viscous rates take the step's start velocity, kept from before
// the step's release of new particles (which moves the first wall particles to the end): the
// released ones must join that record, and the walls' entries follow their new places. Before
// they did, the rates indexed past the record's end (an inflow with implicit viscosity had never
// run); this runs the path and checks that it completes with finite speeds.
TEST(Inflow, ImplicitViscosityTakesParticlesReleasedWithinAStep) {
  const Scene scene =
      read_scene(std::filesystem::path(SPHFDEM_SOURCE_DIR) / "tests" / "data" / "inflow_channel.toml", SceneUse::run,
                 {"sph.viscosity_integration=\"implicit\"", "material.dynamic_viscosity=1.0", "run.end_time=0.1"});
  test::TempDir dir("inflow_implicit");
  RunOptions o;
  o.out_dir = dir / "run";
  o.quiet = true;
  o.threads = 1;
  const RunSummary summary = run_scene(scene, o);
  EXPECT_EQ(summary.status, "completed") << summary.message;
  const CsvTable t = read_csv(dir / "run" / "series.csv");
  const auto released = t.values("released_volume [m^3]"), speed = t.values("max_speed [m/s]");
  ASSERT_GT(released.back(), 0.0);
  for (double v : speed) EXPECT_TRUE(std::isfinite(v));
}

TEST(Inflow, PeakAboveTheRectanglesCapacityIsRejected) {
  const auto file = std::filesystem::path(SPHFDEM_SOURCE_DIR) / "tests" / "data" / "inflow_channel.toml";
  const Scene scene = read_scene(file, SceneUse::run, {"inflow.0.speed=0.5"});
  try {
    RunOptions o;
    o.out_dir = std::filesystem::temp_directory_path() / "sphfdem_never_written";
    (void)run_scene(scene, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("peak discharge"), std::string::npos) << e.what();
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::temp_directory_path() / "sphfdem_never_written"));
  }
}

// Particles that cross a closed side of the domain leave the run: at every row the particles
// in the domain plus those removed are the ones it started with, the removed mass is their
// mass, and the energy budget, with the energy they carried out booked, stays closed.
TEST(Outflow, ParticlesLeavingTheDomainAreRemovedAndBooked) {
  const std::string scene =
      "[run]\nend_time = 0.1\nthreads = 1\n[output]\nseries_interval = 0.01\nsnapshot_interval = 0.0\n"
      "[material]\neos = \"tait\"\nreference_density = 1000.0\nsound_speed = 20.0\nrheology = \"newtonian\"\n"
      "dynamic_viscosity = 0.01\n[sph]\ndp = 0.02\nbody_acceleration = [0.0, 0.0, -9.81]\n"
      "[domain]\nmin = [0.0, 0.0, -0.1]\nmax = [0.3, 0.2, 0.3]\n"
      "[[fluid_box]]\nmin = [0.1, 0.0, 0.0]\nmax = [0.3, 0.2, 0.1]\nvelocity = [2.0, 0.0, 0.0]\n"
      "[[surface]]\nname = \"floor\"\nkind = \"rectangle\"\ncorner = [-1.0, -1.0, 0.0]\nedge1 = [3.0, 0.0, 0.0]\n"
      "edge2 = [0.0, 3.0, 0.0]\n";
  test::TempDir dir("outflow");
  RunOptions o;
  o.quiet = true;
  o.threads = 1;
  o.out_dir = dir.path();
  const RunSummary s = run_scene(read_scene_string(scene, "outflow.toml"), o);
  const CsvTable t = read_csv(dir / "series.csv");
  const auto in = t.values("fluid_particles"), out = t.values("removed_particles"), mass = t.values("removed_mass [kg]");
  const double m = 1000.0 * 0.02 * 0.02 * 0.02, n0 = in.front();
  EXPECT_EQ(n0, 500.0);
  for (std::size_t k = 0; k < in.size(); ++k) {
    EXPECT_EQ(in[k] + out[k], n0) << k;
    EXPECT_NEAR(mass[k], out[k] * m, 1e-12 * n0 * m) << k;
  }
  EXPECT_GT(out.back(), 0.5 * n0);  // at 2 m/s the block is past x = 0.3 m within 0.1 s
  EXPECT_EQ(s.record["removed_particles"], out.back());
  const auto imbalance = t.values("energy_imbalance [J]");
  const double scale = t.values("energy_scale [J]").back();
  EXPECT_GT(t.values("outflow_energy [J]").back(), 0.0);
  double worst = 0.0;
  for (double v : imbalance) worst = std::max(worst, std::fabs(v));
  EXPECT_LT(worst / scale, 1e-3) << "worst imbalance " << worst << " J of " << scale << " J";
}

}  // namespace
}  // namespace sphfdem
