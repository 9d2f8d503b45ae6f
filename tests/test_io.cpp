// Outputs: HDF5 snapshots read back exactly, the XDMF index names them, CSV series round-trip
// bit for bit, and nothing is left under a partial name.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_series.hpp"
#include "io/hdf5_snapshot.hpp"
#include "io/json_file.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

MeshFields sample_mesh() {
  MeshFields m;
  m.positions = {0.0, 0.0, 0.0, 0.5, 0.1, 0.0, 1.0, 0.0, 0.2};
  m.cells = {0, 1, 1, 2};
  m.node_fields.push_back({"displacement", {0.0, 1.0 / 3.0, -2.5e-7}});
  m.element_fields.push_back({"axial_stress", {1.25e6, -3.0e-300}});
  return m;
}

TEST(Hdf5Snapshot, RoundTripIsExact) {
  test::TempDir dir("h5");
  SnapshotWriter writer(dir.path());
  const MeshFields mesh = sample_mesh();
  writer.write(7, 0.125, mesh);
  const auto file = dir / "snap_00000007.h5";
  ASSERT_TRUE(std::filesystem::exists(file));
  const Hdf5Array pos = read_hdf5_dataset(file, "/nodes/position");
  ASSERT_EQ(pos.dims.size(), 2u);
  EXPECT_EQ(pos.dims[0], 3u);
  EXPECT_EQ(pos.dims[1], 3u);
  EXPECT_EQ(pos.values, mesh.positions);
  EXPECT_EQ(read_hdf5_dataset(file, "/nodes/displacement").values, mesh.node_fields[0].second);
  EXPECT_EQ(read_hdf5_dataset(file, "/cells/axial_stress").values, mesh.element_fields[0].second);
  EXPECT_EQ(read_hdf5_int_dataset(file, "/cells/connectivity"), mesh.cells);
  EXPECT_EQ(read_hdf5_dataset(file, "/time").values.at(0), 0.125);
  EXPECT_EQ(read_hdf5_dataset(file, "/step").values.at(0), 7.0);
}

TEST(Hdf5Snapshot, XdmfIndexesEverySnapshotWithItsTime) {
  test::TempDir dir("xdmf");
  SnapshotWriter writer(dir.path());
  writer.write(0, 0.0, sample_mesh());
  writer.write(10, 0.5, sample_mesh());
  const std::string x = test::read_file(writer.xdmf_path());
  EXPECT_NE(x.find("CollectionType=\"Temporal\""), std::string::npos);
  EXPECT_NE(x.find("snap_00000000.h5:/nodes/position"), std::string::npos);
  EXPECT_NE(x.find("snap_00000010.h5:/cells/axial_stress"), std::string::npos);
  EXPECT_NE(x.find("<Time Value=\"0.5\"/>"), std::string::npos);
  EXPECT_NE(x.find("TopologyType=\"Polyline\""), std::string::npos);
  EXPECT_NE(x.find("Center=\"Cell\""), std::string::npos);
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_NE(e.path().extension(), ".part") << e.path();
}

TEST(Hdf5Snapshot, MissingFileOrDatasetIsAnInputError) {
  test::TempDir dir("h5missing");
  EXPECT_THROW((void)read_hdf5_dataset(dir / "none.h5", "/time"), Error);
  SnapshotWriter writer(dir.path());
  writer.write(1, 0.0, sample_mesh());
  try {
    (void)read_hdf5_dataset(dir / "snap_00000001.h5", "/nodes/nothing");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nodes/nothing"), std::string::npos);
  }
}

TEST(CsvSeries, RoundTripIsBitExactAndCommittedAtomically) {
  test::TempDir dir("csv");
  const auto path = dir / "series.csv";
  const std::vector<double> row = {0.1, 1.0 / 3.0, -1e-300, 6.02214076e23};
  {
    CsvSeriesWriter w(path, {"a [s]", "b", "c", "d"});
    w.row(row);
    EXPECT_FALSE(std::filesystem::exists(path));  // still under its partial name
    EXPECT_TRUE(std::filesystem::exists(partial_path(path)));
    w.commit();
  }
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(partial_path(path)));
  const CsvTable t = read_csv(path);
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0], row);
  EXPECT_EQ(t.column("b"), 1u);
  EXPECT_THROW((void)t.column("zz"), Error);
}

TEST(CsvSeries, UncommittedSeriesNeverLooksFinished) {
  test::TempDir dir("csvpart");
  const auto path = dir / "series.csv";
  {
    CsvSeriesWriter w(path, {"t"});
    w.row({1.0});
  }  // destroyed without commit, as when a run is interrupted
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(CsvSeries, MalformedFilesNameTheLine) {
  test::TempDir dir("csvbad");
  test::write_file(dir / "a.csv", "x,y\n1,2\n3\n");
  try {
    (void)read_csv(dir / "a.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("a.csv:3:"), std::string::npos) << e.what();
  }
  test::write_file(dir / "b.csv", "x\nabc\n");
  EXPECT_THROW((void)read_csv(dir / "b.csv"), Error);
}

TEST(JsonFile, WriteReadAndProgramInfo) {
  test::TempDir dir("json");
  write_json(dir / "a.json", {{"x", 1.5}, {"program", program_info()}});
  const auto j = read_json(dir / "a.json");
  EXPECT_EQ(j["x"], 1.5);
  EXPECT_TRUE(j["program"].contains("git_revision"));
  EXPECT_TRUE(j["program"].contains("compiler"));
  test::write_file(dir / "bad.json", "{nope");
  EXPECT_THROW((void)read_json(dir / "bad.json"), Error);
}

}  // namespace
}  // namespace sphfdem
