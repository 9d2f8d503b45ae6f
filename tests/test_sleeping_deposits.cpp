// Sleeping deposits ([sph] sleep_speed, SphSystem::update_sleep): a Bingham column slumps on a
// rough floor and falls asleep; a jet then strikes the deposit and wakes what it reaches. The
// sleeping run must leave the deposit within one particle spacing of the awake run's, keep its
// mass and energy budget, and give the same bits on 1 and 2 threads. Bad combinations are
// refused before any work (exit 2 through Error(input)).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

const std::filesystem::path slump_scene = std::filesystem::path(SPHFDEM_SOURCE_DIR) / "tests" / "data" / "sleeping_slump.toml";
constexpr double dp = 0.025;  // the scene's

struct SlumpRun {
  RunSummary summary;
  CsvTable series;
};

SlumpRun run_slump(const test::TempDir& dir, const std::string& name, std::vector<std::string> overrides, int threads = 2) {
  const Scene scene = read_scene(slump_scene, SceneUse::run, overrides);
  RunOptions o;
  o.out_dir = dir / name;
  o.quiet = true;
  o.threads = threads;
  SlumpRun r{run_scene(scene, o), {}};
  r.series = read_csv(dir / name / "series.csv");
  return r;
}

// The deposit's extent: the largest distance of a particle's edge from the column's axis, and
// its top, from the series' last snapshot (first and last states are written).
struct Deposit {
  double radius = 0.0, top = 0.0;
};

Deposit deposit_of(const std::filesystem::path& out) {
  std::vector<std::filesystem::path> snaps;
  for (const auto& e : std::filesystem::directory_iterator(out / "snapshots"))
    if (e.path().extension() == ".h5") snaps.push_back(e.path());
  std::sort(snaps.begin(), snaps.end());
  const std::vector<double> x = read_hdf5_dataset(snaps.back(), "/nodes/position").values;
  const std::vector<double> wall = read_hdf5_dataset(snaps.back(), "/nodes/wall").values;
  Deposit d;
  for (std::size_t i = 0; i < wall.size(); ++i) {
    if (wall[i] != 0.0) continue;
    d.radius = std::max(d.radius, std::hypot(x[3 * i], x[3 * i + 1]) + 0.5 * dp);
    d.top = std::max(d.top, x[3 * i + 2] + 0.5 * dp);
  }
  return d;
}

TEST(SleepingDeposits, ASlumpFallsAsleepWithinOneSpacingOfTheAwakeDeposit) {
  test::TempDir dir("sleep_slump");
  // To 0.6 s: the jet's hydrograph releases nothing before then.
  const SlumpRun awake = run_slump(dir, "awake", {"sph.sleep_speed=0.0", "run.end_time=0.6"});
  const SlumpRun asleep = run_slump(dir, "asleep", {"run.end_time=0.6"});
  ASSERT_EQ(awake.summary.status, "completed") << awake.summary.message;
  ASSERT_EQ(asleep.summary.status, "completed") << asleep.summary.message;
  const auto sleeping = asleep.series.values("sleeping_particles");
  const auto fluid = asleep.series.values("fluid_particles");
  const auto speed = asleep.series.values("max_speed [m/s]");
  // Nobody sleeps while the column slumps, and the whole deposit sleeps, stopped, by the end.
  EXPECT_EQ(sleeping[asleep.series.rows.size() / 3], 0.0);
  EXPECT_EQ(sleeping.back(), fluid.back());
  EXPECT_EQ(speed.back(), 0.0);
  const Deposit a = deposit_of(dir / "awake"), s = deposit_of(dir / "asleep");
  EXPECT_NEAR(s.radius, a.radius, dp) << "run-out radius";
  EXPECT_NEAR(s.top, a.top, dp) << "deposit top";
  EXPECT_GT(a.radius, 0.2) << "the column must have slumped (it starts 0.14 m from its axis at most)";
  // The kinetic energy taken at sleep is booked: the budget closes as the awake run's does.
  const double scale = asleep.series.values("energy_scale [J]").back();
  EXPECT_LT(std::fabs(asleep.series.values("energy_imbalance [J]").back()), 1e-3 * scale);
  EXPECT_GT(asleep.series.values("sleep_dissipation [J]").back(), 0.0);
  EXPECT_LT(asleep.series.values("sleep_dissipation [J]").back(), 1e-3 * scale);
}

TEST(SleepingDeposits, AJetWakesTheSleepersItReachesAndTheMassIsKept) {
  test::TempDir dir("sleep_jet");
  const SlumpRun awake = run_slump(dir, "awake", {"sph.sleep_speed=0.0"});
  const SlumpRun asleep = run_slump(dir, "asleep", {});
  ASSERT_EQ(asleep.summary.status, "completed") << asleep.summary.message;
  const CsvTable& t = asleep.series;
  const auto time = t.values("time [s]"), sleeping = t.values("sleeping_particles");
  const auto fluid = t.values("fluid_particles"), released = t.values("released_volume [m^3]");
  double before = 0.0, least_after = 1e9;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (time[r] <= 0.6 + 1e-9) before = sleeping[r];
    else least_after = std::min(least_after, sleeping[r]);
    // Released = in the domain (every particle of the column and the jet stays in it).
    EXPECT_NEAR((fluid[r] - 512.0) * dp * dp * dp, released[r], 1e-12) << "row " << r;
  }
  EXPECT_EQ(before, 512.0) << "the deposit sleeps when the jet starts";
  EXPECT_LT(least_after, 0.8 * before) << "the jet must wake part of it";
  EXPECT_GT(released.back(), 0.0);
  const Deposit a = deposit_of(dir / "awake"), s = deposit_of(dir / "asleep");
  EXPECT_NEAR(s.radius, a.radius, dp) << "run-out radius";
  EXPECT_NEAR(s.top, a.top, dp) << "deposit top";
  const double scale = t.values("energy_scale [J]").back();
  EXPECT_LT(std::fabs(t.values("energy_imbalance [J]").back()), 1e-3 * scale);
}

TEST(SleepingDeposits, SameBitsOnOneAndTwoThreads) {
  test::TempDir dir("sleep_threads");
  // To 0.8 s: the deposit falls asleep, and the jet has woken part of it.
  const SlumpRun one = run_slump(dir, "one", {"run.end_time=0.8"}, 1);
  const SlumpRun two = run_slump(dir, "two", {"run.end_time=0.8"}, 2);
  ASSERT_EQ(one.summary.status, "completed");
  EXPECT_EQ(one.summary.state_hash, two.summary.state_hash);
  EXPECT_EQ(one.series.values("sleeping_particles"), two.series.values("sleeping_particles"));
  EXPECT_GT(one.series.values("sleeping_particles").back(), 0.0);
}

TEST(SleepingDeposits, UnsupportedCombinationsAreRefusedOnTheirKey) {
  auto refused = [](const std::vector<std::string>& overrides, const std::string& what) {
    try {
      (void)read_scene(slump_scene, SceneUse::run, overrides);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
      const std::string m = e.what();
      EXPECT_NE(m.find("sleeping_slump.toml:27:"), std::string::npos) << m;  // the key's line
      EXPECT_NE(m.find("sleep_speed = 0.03"), std::string::npos) << m;
      EXPECT_NE(m.find(what), std::string::npos) << m;
    }
  };
  refused({"sph.viscosity_integration=\"implicit\""}, "viscosity_integration");
  refused({"sph.body_acceleration=[0.0, 0.0, 0.0]"}, "no body force");
  refused({"sph.pair_viscosity=\"pair_shear_rate\""}, "pair_shear_rate");
  EXPECT_NO_THROW((void)read_scene(slump_scene, SceneUse::run, {"sph.sleep_speed=0.0", "sph.viscosity_integration=\"implicit\""}));
}

}  // namespace
}  // namespace sphfdem
