// DESIGN.md §4: the same scene and build give bit-identical results on any thread count, and
// on repeated runs. The 20000-element bar of tests/data is large enough to run threaded.
#include <gtest/gtest.h>

#include "model/model.hpp"
#include "scene/scene.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

std::string run_hash(const Scene& scene, int threads, const std::filesystem::path& out) {
  RunOptions o;
  o.out_dir = out;
  o.threads = threads;
  o.quiet = true;
  return run_scene(scene, o).state_hash;
}

TEST(Determinism, SameStateHashOnOneAndTwoThreadsAndOnRepeat) {
  const Scene scene = read_scene(std::filesystem::path(SPHFDEM_SOURCE_DIR) / "tests" / "data" / "determinism_bar.toml");
  test::TempDir dir("det");
  const std::string one = run_hash(scene, 1, dir / "t1");
  const std::string two = run_hash(scene, 2, dir / "t2");
  const std::string again = run_hash(scene, 2, dir / "t2b");
  EXPECT_EQ(one, two);
  EXPECT_EQ(two, again);
  EXPECT_EQ(test::read_file(dir / "t1" / "series.csv"), test::read_file(dir / "t2" / "series.csv"));
}

}  // namespace
}  // namespace sphfdem

namespace sphfdem {
namespace {

TEST(Determinism, SphRunIsBitIdenticalOnOneAndTwoThreads) {
  // A short run of the Newtonian channel: every SPH loop is threaded, reordering included.
  const Scene scene = read_scene(std::filesystem::path(SPHFDEM_SOURCE_DIR) / "verification" / "poiseuille_bingham" /
                                     "newtonian.toml",
                                 SceneUse::run, {"run.end_time=0.02", "output.snapshot_interval=0", "sph.reorder_interval=7", "output.snapshots=false"});
  test::TempDir dir("detsph");
  const std::string one = run_hash(scene, 1, dir / "t1");
  const std::string two = run_hash(scene, 2, dir / "t2");
  EXPECT_EQ(one, two);
  EXPECT_EQ(test::read_file(dir / "t1" / "series.csv"), test::read_file(dir / "t2" / "series.csv"));
}

}  // namespace
}  // namespace sphfdem

namespace sphfdem {
namespace {

TEST(Determinism, DamBreakIsBitIdenticalOnOneAndTwoThreads) {
  // A short, coarse run of the CaseDambreak benchmark scene: walls, artificial viscosity and
  // density diffusion, the fused single-pass loop, reordering every 5 steps.
  const Scene scene = read_scene(std::filesystem::path(SPHFDEM_SOURCE_DIR) / "verification" / "benchmark_dambreak" /
                                     "dambreak.toml",
                                 SceneUse::run,
                                 {"sph.dp=0.04", "run.end_time=0.02", "output.snapshot_interval=0",
                                  "output.snapshots=false", "sph.reorder_interval=5"});
  test::TempDir dir("detdam");
  const std::string one = run_hash(scene, 1, dir / "t1");
  const std::string two = run_hash(scene, 2, dir / "t2");
  EXPECT_EQ(one, two);
  EXPECT_EQ(test::read_file(dir / "t1" / "series.csv"), test::read_file(dir / "t2" / "series.csv"));
}

}  // namespace
}  // namespace sphfdem
