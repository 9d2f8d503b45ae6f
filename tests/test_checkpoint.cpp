// Checkpoints (issue 14): the state archive and its file round-trip bit for bit, a truncated,
// damaged or partial file is passed over, the newest two are kept, and a restart refuses a
// checkpoint of another scene, program or format; the series continues byte for byte; the
// structure's and the particles' state come back exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "core/build_info.hpp"
#include "core/error.hpp"
#include "core/state_archive.hpp"
#include "fdem/fdem_system.hpp"
#include "io/atomic_file.hpp"
#include "io/checkpoint.hpp"
#include "io/csv_series.hpp"
#include "model/checkpointing.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"
#include "sph/particle_arrays.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

// Doubles whose bits a text or a careless conversion would change.
std::vector<double> awkward_doubles() {
  double payload_nan = 0.0;
  const std::uint64_t bits = 0x7ff80000deadbeefULL;  // a quiet NaN with a payload
  std::memcpy(&payload_nan, &bits, sizeof bits);
  return {0.1, -0.0, 1.0 / 3.0, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max(),
          -std::numeric_limits<double>::infinity(), payload_nan, 6.02214076e23, std::nextafter(1.0, 2.0)};
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

CheckpointHeader header(std::int64_t step, const std::string& scene_hash = "0123456789abcdef") {
  CheckpointHeader h;
  h.program_version = build_info::version();
  h.git_revision = build_info::git_revision();
  h.scene_hash = scene_hash;
  h.step = step;
  h.time = 0.1 * static_cast<double>(step);
  return h;
}

struct Plain {
  double x;
  int k;
  bool flag;
};

TEST(Checkpoint, RoundTripIsBitExact) {
  test::TempDir dir("ckpt_roundtrip");
  StateArchive a;
  a.put("values", awkward_doubles());
  a.put_real("time.sum", 0.30000000000000004);
  a.put_real("time.compensation", -2.7755575615628914e-17);
  a.put_integer("step", 1234567890123LL);
  a.put("ids", std::vector<std::int64_t>{3, -1, std::numeric_limits<std::int64_t>::max()});
  a.put_text("text", std::string("scene\0with a zero byte", 22));
  a.put_raw("plain", std::vector<Plain>{{1.5, 7, true}, {-2.25, -3, false}});
  a.put("empty", std::vector<double>{});
  const auto file = write_checkpoint(dir.path(), header(42), a);
  EXPECT_EQ(file.filename(), "checkpoint_000000000042.ckpt");
  EXPECT_FALSE(std::filesystem::exists(partial_path(file)));

  const CheckpointFile c = read_checkpoint(file);
  EXPECT_EQ(c.header.step, 42);
  EXPECT_EQ(c.header.time, 0.1 * 42.0);
  EXPECT_EQ(c.header.scene_hash, "0123456789abcdef");
  EXPECT_TRUE(same_bits(c.state.doubles("values"), awkward_doubles()));
  EXPECT_EQ(c.state.real("time.sum"), 0.30000000000000004);
  EXPECT_EQ(c.state.real("time.compensation"), -2.7755575615628914e-17);
  EXPECT_EQ(c.state.integer("step"), 1234567890123LL);
  EXPECT_EQ(c.state.integers("ids"), (std::vector<std::int64_t>{3, -1, std::numeric_limits<std::int64_t>::max()}));
  EXPECT_EQ(c.state.text("text"), std::string("scene\0with a zero byte", 22));
  std::vector<Plain> plain;
  c.state.raw_into("plain", plain);
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[0].x, 1.5);
  EXPECT_EQ(plain[1].k, -3);
  EXPECT_FALSE(plain[1].flag);
  EXPECT_TRUE(c.state.doubles("empty").empty());
  // A missing record, or one read as another type, is refused naming the key.
  EXPECT_THROW(c.state.real("absent"), Error);
  EXPECT_THROW(c.state.integer("values"), Error);
}

TEST(Checkpoint, KeepsTheNewestTwo) {
  test::TempDir dir("ckpt_keep");
  StateArchive a;
  a.put_real("x", 1.0);
  for (std::int64_t step : {10, 20, 30, 40}) write_checkpoint(dir.path(), header(step), a);
  const auto files = list_checkpoints(dir.path());
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].filename(), "checkpoint_000000000030.ckpt");
  EXPECT_EQ(files[1].filename(), "checkpoint_000000000040.ckpt");
}

TEST(Checkpoint, PassesOverTruncatedDamagedAndPartialFiles) {
  test::TempDir dir("ckpt_truncated");
  StateArchive a;
  a.put("v", std::vector<double>(100, 2.5));
  write_checkpoint(dir.path(), header(10), a, 0);
  const auto newest = write_checkpoint(dir.path(), header(20), a, 0);
  const auto damaged = write_checkpoint(dir.path(), header(30), a, 0);
  // A run killed while writing step 40 leaves a partial file; a truncated 50 and a bit flip in 30.
  std::filesystem::copy_file(newest, partial_path(checkpoint_path(dir.path(), 40)));
  std::filesystem::copy_file(newest, checkpoint_path(dir.path(), 50));
  std::filesystem::resize_file(checkpoint_path(dir.path(), 50), std::filesystem::file_size(newest) - 9);
  {
    std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  std::vector<std::string> skipped;
  const auto found = read_newest_checkpoint(dir.path(), &skipped);
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(found->header.step, 20);
  EXPECT_EQ(skipped.size(), 3u);  // the partial 40, the truncated 50, the damaged 30
  EXPECT_THROW(read_checkpoint(checkpoint_path(dir.path(), 50)), Error);
  EXPECT_THROW(read_checkpoint(damaged), Error);
  EXPECT_FALSE(read_newest_checkpoint(dir / "nothing_here").has_value());
}

TEST(Checkpoint, RefusesAnotherFormat) {
  test::TempDir dir("ckpt_format");
  StateArchive a;
  CheckpointHeader h = header(5);
  h.format = checkpoint_format + 1;
  write_checkpoint(dir.path(), h, a);
  try {
    read_newest_checkpoint(dir.path());
    FAIL() << "a checkpoint of another format was read";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("format"), std::string::npos) << e.what();
  }
}

const char* small_scene = R"(
[run]
end_time = 1.0e-3
[output]
series_interval = 1.0e-4
[spring_mass]
mass = 1.0
stiffness = 100.0
initial_displacement = 0.01
)";

// A checkpoint as checkpoint_policy writes it for a scene, into out/checkpoints.
void write_for(const Scene& scene, const std::filesystem::path& out, std::int64_t step, CheckpointHeader h) {
  StateArchive a;
  a.put_text("scene.identity", scene_identity(scene).dump());
  h.step = step;
  write_checkpoint(out / "checkpoints", h, a);
}

TEST(Checkpoint, RestartRefusesAnotherSceneNamingTheKey) {
  test::TempDir dir("ckpt_scene");
  const Scene written = read_scene_string(small_scene, "written.toml");
  write_for(written, dir.path(), 3, header(3, scene_hash(written)));
  // The same scene on other threads and other checkpoint intervals is the same scene.
  const Scene same = read_scene_string(small_scene, "same.toml", SceneUse::run,
                                       {"run.threads=1", "output.checkpoint_interval=1e-4"});
  EXPECT_EQ(scene_hash(same), scene_hash(written));
  EXPECT_EQ(find_restart(same, dir.path()).checkpoint.header.step, 3);
  EXPECT_EQ(find_restart(same, dir / "checkpoints").out_dir, dir.path());
  const Scene other = read_scene_string(small_scene, "other.toml", SceneUse::run, {"spring_mass.stiffness=200.0"});
  try {
    find_restart(other, dir.path());
    FAIL() << "a checkpoint of another scene was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    const std::string m = e.what();
    EXPECT_NE(m.find("another scene"), std::string::npos) << m;
    EXPECT_NE(m.find("spring_mass.stiffness"), std::string::npos) << m;
  }
}

TEST(Checkpoint, RestartRefusesAnotherProgram) {
  test::TempDir dir("ckpt_program");
  const Scene scene = read_scene_string(small_scene, "scene.toml");
  CheckpointHeader h = header(3, scene_hash(scene));
  h.program_version = "0.0.0-elsewhere";
  write_for(scene, dir.path(), 3, h);
  try {
    find_restart(scene, dir.path());
    FAIL() << "a checkpoint of another program version was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("0.0.0-elsewhere"), std::string::npos) << e.what();
  }
  // A folder without checkpoints is refused too.
  test::TempDir empty("ckpt_empty");
  EXPECT_THROW(find_restart(scene, empty.path()), Error);
}

TEST(Checkpoint, SeriesContinuesByteForByte) {
  test::TempDir dir("ckpt_series");
  const std::vector<std::string> columns = {"time [s]", "x [m]"};
  CsvSeriesMark mark;
  {
    CsvSeriesWriter w(dir / "series.csv", columns);
    w.row({0.0, 1.0 / 3.0});
    w.row({0.1, -2.0});
    mark = w.mark();
    w.row({0.2, 99.0});  // written after the checkpoint, then killed
  }
  {
    std::ofstream tail(partial_path(dir / "series.csv"), std::ios::app);
    tail << "0.3,4";  // a row cut off by the kill
  }
  {
    CsvSeriesWriter w(dir / "series.csv", columns, mark);
    w.row({0.2, 5.0});
    w.commit();
  }
  {
    CsvSeriesWriter w(dir / "expected.csv", columns);
    w.row({0.0, 1.0 / 3.0});
    w.row({0.1, -2.0});
    w.row({0.2, 5.0});
    w.commit();
  }
  EXPECT_EQ(test::read_file(dir / "series.csv"), test::read_file(dir / "expected.csv"));
  // Another run's series is refused before anything is written.
  CsvSeriesMark wrong = mark;
  wrong.hash ^= 1;
  EXPECT_THROW(CsvSeriesWriter(dir / "series.csv", columns, wrong), Error);
  EXPECT_FALSE(std::filesystem::exists(partial_path(dir / "series.csv")));
}

TEST(Checkpoint, ParticlesRoundTripExactly) {
  ParticleArrays P;
  P.resize(0);
  for (int i = 0; i < 5; ++i) P.add_fluid({0.1 * i, 0.2, 1.0 / (i + 3.0), 1.0, 0.0, -0.5}, 1000.0 + i, 1e-3, 10 + i, 0.25);
  P.add_wall(Vec3(1.0, 2.0, 3.0), 1000.0, 1e-3, 99);
  P.ax[2] = 1.0 / 7.0, P.drho[1] = -3.5e-9;
  StateArchive a;
  P.save_state(a, "p.");
  ParticleArrays Q;
  Q.resize(0);
  Q.add_wall(Vec3(0.0, 0.0, 0.0), 1.0, 1.0, 0);  // the walls a build lays, overwritten
  Q.restore_state(a, "p.");
  EXPECT_EQ(Q.fluid, 5u);
  EXPECT_EQ(Q.wall, 1u);
  EXPECT_EQ(Q.id, P.id);
  for (const auto& f : particle_fields()) EXPECT_TRUE(same_bits(Q.*f.member, P.*f.member)) << f.name;
}

TEST(Checkpoint, StructureHistoryRoundTripsExactly) {
  // A structure whose interfaces damage; its history saved, restored into a fresh build of the
  // same structure, saved again: the same bytes, and the same forces next.
  const Scene scene = read_scene(std::filesystem::path(SPHFDEM_SOURCE_DIR) / "tests/data/restart/structure.toml");
  auto a = build_structure(scene), b = build_structure(scene);
  std::vector<double> u(a->dof_count(), 0.0), f(a->dof_count()), g(a->dof_count());
  for (std::size_t q = 0; q < u.size(); ++q) u[q] = (q % 3 == 0 ? 1e-3 : 2e-4) * std::sin(0.1 * static_cast<double>(q));
  a->forces(u, f);
  a->commit_history();
  ASSERT_GT(a->damage_statistics().damaged, 0);
  StateArchive saved, again;
  a->save_state(saved, "s.");
  b->restore_state(saved, "s.");
  b->save_state(again, "s.");
  ASSERT_EQ(saved.records().size(), again.records().size());
  for (const auto& [key, r] : saved.records()) EXPECT_EQ(r.data, again.records().at(key).data) << key;
  for (double& x : u) x *= 1.5;
  a->forces(u, f);
  b->forces(u, g);
  EXPECT_TRUE(same_bits(f, g));
}

}  // namespace
}  // namespace sphfdem
