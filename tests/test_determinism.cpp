// DESIGN.md §4: the same scene and build give bit-identical results on any thread count, and
// on repeated runs. Each test runs a scene on 1 and on 2 threads and compares the state hash
// and the whole time series.
#include <gtest/gtest.h>

#include "model/model.hpp"
#include "scene/scene.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

const std::filesystem::path source = SPHFDEM_SOURCE_DIR;

std::string run_hash(const Scene& scene, int threads, const std::filesystem::path& out) {
  RunOptions o;
  o.out_dir = out;
  o.threads = threads;
  o.quiet = true;
  return run_scene(scene, o).state_hash;
}

// Runs the scene on 1 and 2 threads (and `repeats` more times on 2); all must agree exactly.
void expect_thread_independent(const Scene& scene, const std::string& tag, int repeats = 0) {
  test::TempDir dir(tag);
  const std::string one = run_hash(scene, 1, dir / "t1");
  EXPECT_EQ(one, run_hash(scene, 2, dir / "t2"));
  for (int r = 0; r < repeats; ++r) EXPECT_EQ(one, run_hash(scene, 2, dir / "repeat" / std::to_string(r)));
  EXPECT_EQ(test::read_file(dir / "t1" / "series.csv"), test::read_file(dir / "t2" / "series.csv"));
}

TEST(Determinism, BarIsBitIdenticalOnOneAndTwoThreadsAndOnRepeat) {
  // 20000 elements: large enough that every structural loop runs threaded.
  expect_thread_independent(read_scene(source / "tests" / "data" / "determinism_bar.toml"), "det", 1);
}

TEST(Determinism, SphChannelIsBitIdenticalOnOneAndTwoThreads) {
  // A short run of the Newtonian channel: two neighbour passes, kernel corrections, reordering.
  expect_thread_independent(
      read_scene(source / "verification" / "poiseuille_bingham" / "newtonian.toml", SceneUse::run,
                 {"run.end_time=0.02", "output.snapshot_interval=0", "sph.reorder_interval=7", "output.snapshots=false"}),
      "detsph");
}

TEST(Determinism, ImplicitViscosityIsBitIdenticalOnOneAndTwoThreads) {
  // The near-ideal Bingham plug channel, whose viscous term is a BiCGSTAB solve every step
  // (sparse products row by row, fixed-order dot products). The 20-row file's matrix has about
  // 10^5 non-zeros, above the size at which Eigen threads its sparse products.
  expect_thread_independent(
      read_scene(source / "verification" / "poiseuille_bingham" / "bingham_plug.toml", SceneUse::run,
                 {"run.end_time=2e-4", "output.snapshot_interval=0", "output.snapshots=false", "sph.reorder_interval=7"}),
      "detimplicit");
}

TEST(Determinism, DamBreakIsBitIdenticalOnOneAndTwoThreads) {
  // A short, coarse run of the CaseDambreak benchmark scene: walls, artificial viscosity and
  // density diffusion, the fused single-pass loop, reordering every 5 steps.
  expect_thread_independent(
      read_scene(source / "verification" / "benchmark_dambreak" / "dambreak.toml", SceneUse::run,
                 {"sph.dp=0.04", "run.end_time=0.02", "output.snapshot_interval=0", "output.snapshots=false",
                  "sph.reorder_interval=5"}),
      "detdam");
}

TEST(Determinism, SoilIsBitIdenticalOnOneAndTwoThreads) {
  // The Drucker-Prager oedometer (issue 17) while it falls onto its own stiffness: stress rates,
  // the walls' deviator, the tensor pair term, the serial return; artificial stress on (the
  // layer is in compression, but the principal-axes decomposition still runs where it is not).
  expect_thread_independent(
      read_scene(source / "verification" / "granular_closed_forms" / "oedometer.toml", SceneUse::run,
                 {"run.end_time=0.02", "output.snapshot_interval=0", "output.snapshots=false", "sph.reorder_interval=7",
                  "material.artificial_stress=0.5", "material.cohesion=0"}),
      "detsoil");
}

// A soil block sliding on Coulomb walls (sph/wall_friction.hpp): the friction's normals and
// stick/slip per particle.
TEST(Determinism, SoilOnCoulombWallsIsBitIdenticalOnOneAndTwoThreads) {
  expect_thread_independent(read_scene(source / "tests" / "data" / "soil_on_coulomb_bed.toml", SceneUse::run,
                                       {"run.end_time=0.1", "output.snapshot_interval=0.1"}),
                            "coulomb_walls");
}

TEST(Determinism, FdemStructureIsBitIdenticalOnOneAndTwoThreads) {
  // A bonded Voronoi structure (about 70 blocks, several thousand elements: the element loops
  // run threaded) under gravity.
  expect_thread_independent(read_scene(source / "tests" / "data" / "small_structure.toml", SceneUse::run,
                                       {"output.snapshots=false", "output.snapshot_interval=0"}),
                            "detfdem");
}

TEST(Determinism, FdemContactIsBitIdenticalOnOneAndTwoThreads) {
  // The structure with every interface failing at once (strengths far below its self-weight):
  // contact between loose blocks, friction and restitution.
  expect_thread_independent(read_scene(source / "tests" / "data" / "small_structure.toml", SceneUse::run,
                                       {"output.snapshots=false", "output.snapshot_interval=0",
                                        "cohesive.normal_strength=1e3", "cohesive.shear_strength=1e3",
                                        "cohesive.mode_I_energy=1e-3", "cohesive.mode_II_energy=1e-3",
                                        "cohesive.stiffness=1e9", "run.end_time=0.004"}),
                            "detfdemc");
}

TEST(Determinism, FlowOnStructureIsBitIdenticalOnOneAndTwoThreads) {
  // The hydrostatic_wall case for 0.03 s: particles on a wall of tetrahedra, reactions gathered
  // on its nodes, the energy budget's sums.
  expect_thread_independent(read_scene(source / "verification" / "hydrostatic_wall" / "wall.toml", SceneUse::run,
                                       {"run.end_time=0.03", "output.snapshots=false", "output.snapshot_interval=0",
                                        "sph.reorder_interval=5"}),
                            "detcoupled");
}

}  // namespace
}  // namespace sphfdem
