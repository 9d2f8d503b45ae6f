#pragma once
// HDF5 snapshots with an XDMF index beside them, which ParaView opens directly (File > Open
// snapshots.xdmf, reader "XDMF Reader"). One HDF5 file per snapshot:
//   /time                  scalar [s]
//   /step                  scalar
//   /nodes/position        N x 3 [m]
//   /nodes/<field>         N (scalars) or N x 3 (vectors)
//   /cells/connectivity    C x nodes_per_cell (int64)
//   /cells/<field>         C
#include <filesystem>
#include <string>
#include <vector>

#include "time/mechanical_system.hpp"

namespace sphfdem {

struct SnapshotEntry {
  std::string file;  // relative to the snapshot folder
  long step = 0;
  double time = 0.0;
  long nodes = 0;
  long cells = 0;
  std::string topology;
  int nodes_per_cell = 0;
  std::vector<std::string> node_fields;
  std::vector<std::string> node_vectors;
  std::vector<std::string> cell_fields;
};

class SnapshotWriter {
 public:
  explicit SnapshotWriter(std::filesystem::path folder);
  // Writes one snapshot through a partial file, then rewrites the XDMF index.
  void write(long step, double time, const MeshFields& mesh);
  const std::vector<SnapshotEntry>& entries() const { return entries_; }
  // The index as text, for a checkpoint; resume() takes it back after a restart and rewrites
  // the XDMF index from it, so snapshots a killed run wrote after its checkpoint drop out of
  // the index (their files are written again, under the same names, as the run continues).
  std::string entries_text() const;
  void resume(const std::string& entries_text);
  std::filesystem::path xdmf_path() const { return folder_ / "snapshots.xdmf"; }

 private:
  void write_xdmf() const;
  std::filesystem::path folder_;
  std::vector<SnapshotEntry> entries_;
};

// A dataset read back: values in row-major order and its dimensions.
struct Hdf5Array {
  std::vector<double> values;
  std::vector<unsigned long long> dims;
};

Hdf5Array read_hdf5_dataset(const std::filesystem::path& file, const std::string& dataset);
std::vector<long> read_hdf5_int_dataset(const std::filesystem::path& file, const std::string& dataset);

}  // namespace sphfdem
