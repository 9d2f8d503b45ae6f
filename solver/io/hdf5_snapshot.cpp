#include "io/hdf5_snapshot.hpp"

#include <hdf5.h>

#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace sphfdem {

namespace {

// HDF5 prints its own error stack by default; we report errors ourselves, with the file name.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// Closes an HDF5 handle when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle& operator=(Handle&&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void write_dataset(hid_t parent, const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
                   std::vector<hsize_t> dims, const std::filesystem::path& file) {
  Handle space(dims.empty() ? H5Screate(H5S_SCALAR)
                            : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
               H5Sclose);
  Handle set(H5Dcreate2(parent, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose);
  SPHFDEM_REQUIRE(internal, set.ok(), file.string() << ": cannot create dataset " << name);
  SPHFDEM_REQUIRE(internal, H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0,
                  file.string() << ": cannot write dataset " << name);
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

SnapshotWriter::SnapshotWriter(std::filesystem::path folder) : folder_(std::move(folder)) {
  std::filesystem::create_directories(folder_);
}

void SnapshotWriter::write(long step, double time, const MeshFields& mesh) {
  QuietHdf5 quiet;
  char name[64];
  std::snprintf(name, sizeof name, "snap_%08ld.h5", step);
  const std::filesystem::path final_path = folder_ / name;
  const std::filesystem::path tmp = partial_path(final_path);
  const hsize_t nodes = mesh.positions.size() / 3;
  const hsize_t cells = mesh.nodes_per_cell > 0 ? mesh.cells.size() / static_cast<std::size_t>(mesh.nodes_per_cell) : 0;
  {
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    SPHFDEM_REQUIRE(internal, file.ok(), tmp.string() << ": cannot create HDF5 file");
    write_dataset(file.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time, {}, tmp);
    const long long step64 = step;
    write_dataset(file.get(), "step", H5T_STD_I64LE, H5T_NATIVE_LLONG, &step64, {}, tmp);
    Handle g_nodes(H5Gcreate2(file.get(), "nodes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    Handle g_cells(H5Gcreate2(file.get(), "cells", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    SPHFDEM_REQUIRE(internal, g_nodes.ok() && g_cells.ok(), tmp.string() << ": cannot create groups");
    write_dataset(g_nodes.get(), "position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, mesh.positions.data(), {nodes, 3},
                  tmp);
    for (const auto& [field, values] : mesh.node_fields) {
      SPHFDEM_VERIFY(values.size() == nodes, "node field " << field << " has the wrong size");
      write_dataset(g_nodes.get(), field, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), {nodes}, tmp);
    }
    for (const auto& [field, values] : mesh.node_vectors) {
      SPHFDEM_VERIFY(values.size() == 3 * nodes, "node vector " << field << " has the wrong size");
      write_dataset(g_nodes.get(), field, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), {nodes, 3}, tmp);
    }
    std::vector<long long> conn(mesh.cells.begin(), mesh.cells.end());
    write_dataset(g_cells.get(), "connectivity", H5T_STD_I64LE, H5T_NATIVE_LLONG, conn.data(),
                  {cells, static_cast<hsize_t>(mesh.nodes_per_cell)}, tmp);
    for (const auto& [field, values] : mesh.element_fields) {
      SPHFDEM_VERIFY(values.size() == cells, "cell field " << field << " has the wrong size");
      write_dataset(g_cells.get(), field, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), {cells}, tmp);
    }
    SPHFDEM_REQUIRE(internal, H5Fflush(file.get(), H5F_SCOPE_GLOBAL) >= 0, tmp.string() << ": flush failed");
  }
  commit_partial(final_path);

  SnapshotEntry e;
  e.file = name;
  e.step = step;
  e.time = time;
  e.nodes = static_cast<long>(nodes);
  e.cells = static_cast<long>(cells);
  e.topology = mesh.topology;
  e.nodes_per_cell = mesh.nodes_per_cell;
  for (const auto& f : mesh.node_fields) e.node_fields.push_back(f.first);
  for (const auto& f : mesh.node_vectors) e.node_vectors.push_back(f.first);
  for (const auto& f : mesh.element_fields) e.cell_fields.push_back(f.first);
  entries_.push_back(std::move(e));
  write_xdmf();
}

std::string SnapshotWriter::entries_text() const {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& e : entries_)
    j.push_back({{"file", e.file}, {"step", e.step}, {"time", e.time}, {"nodes", e.nodes}, {"cells", e.cells},
                 {"topology", e.topology}, {"nodes_per_cell", e.nodes_per_cell}, {"node_fields", e.node_fields},
                 {"node_vectors", e.node_vectors}, {"cell_fields", e.cell_fields}});
  return j.dump();  // nlohmann writes doubles in round-trip precision
}

void SnapshotWriter::resume(const std::string& text) {
  entries_.clear();
  for (const auto& j : nlohmann::json::parse(text)) {
    SnapshotEntry e;
    e.file = j.at("file").get<std::string>();
    e.step = j.at("step").get<long>();
    e.time = j.at("time").get<double>();
    e.nodes = j.at("nodes").get<long>();
    e.cells = j.at("cells").get<long>();
    e.topology = j.at("topology").get<std::string>();
    e.nodes_per_cell = j.at("nodes_per_cell").get<int>();
    e.node_fields = j.at("node_fields").get<std::vector<std::string>>();
    e.node_vectors = j.at("node_vectors").get<std::vector<std::string>>();
    e.cell_fields = j.at("cell_fields").get<std::vector<std::string>>();
    entries_.push_back(std::move(e));
  }
  write_xdmf();
}

void SnapshotWriter::write_xdmf() const {
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& e : entries_) {
    const std::string f = xml_escape(e.file);
    auto item = [&](const std::string& dims, const std::string& type, const std::string& path) {
      std::ostringstream d;
      d << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\"8\" Format=\"HDF\">"
        << f << ":" << path << "</DataItem>";
      return d.str();
    };
    x << "   <Grid Name=\"step_" << e.step << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << e.time << "\"/>\n"
      << "    <Topology TopologyType=\"" << e.topology << "\" NumberOfElements=\"" << e.cells
      << "\" NodesPerElement=\"" << e.nodes_per_cell << "\">\n     "
      << item(std::to_string(e.cells) + " " + std::to_string(e.nodes_per_cell), "Int", "/cells/connectivity")
      << "\n    </Topology>\n"
      << "    <Geometry GeometryType=\"XYZ\">\n     " << item(std::to_string(e.nodes) + " 3", "Float", "/nodes/position")
      << "\n    </Geometry>\n";
    for (const auto& n : e.node_fields) {
      x << "    <Attribute Name=\"" << xml_escape(n) << "\" AttributeType=\"Scalar\" Center=\"Node\">\n     "
        << item(std::to_string(e.nodes), "Float", "/nodes/" + n) << "\n    </Attribute>\n";
    }
    for (const auto& n : e.node_vectors) {
      x << "    <Attribute Name=\"" << xml_escape(n) << "\" AttributeType=\"Vector\" Center=\"Node\">\n     "
        << item(std::to_string(e.nodes) + " 3", "Float", "/nodes/" + n) << "\n    </Attribute>\n";
    }
    for (const auto& c : e.cell_fields) {
      x << "    <Attribute Name=\"" << xml_escape(c) << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n     "
        << item(std::to_string(e.cells), "Float", "/cells/" + c) << "\n    </Attribute>\n";
    }
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomically(xdmf_path(), x.str());
}

namespace {
Handle open_dataset(hid_t file, const std::filesystem::path& path, const std::string& dataset) {
  Handle set(H5Dopen2(file, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  SPHFDEM_REQUIRE(input, set.ok(), path.string() << ": no dataset " << dataset);
  return set;
}
std::vector<unsigned long long> dims_of(hid_t set) {
  Handle space(H5Dget_space(set), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> d(static_cast<std::size_t>(rank > 0 ? rank : 0));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
  return {d.begin(), d.end()};
}
}  // namespace

Hdf5Array read_hdf5_dataset(const std::filesystem::path& path, const std::string& dataset) {
  QuietHdf5 quiet;
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  SPHFDEM_REQUIRE(input, file.ok(), path.string() << ": cannot open as HDF5");
  Handle set = open_dataset(file.get(), path, dataset);
  Hdf5Array out;
  out.dims = dims_of(set.get());
  std::size_t count = 1;
  for (auto d : out.dims) count *= d;
  out.values.resize(count);
  SPHFDEM_REQUIRE(input,
                  H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.values.data()) >= 0,
                  path.string() << ": cannot read " << dataset);
  return out;
}

std::vector<long> read_hdf5_int_dataset(const std::filesystem::path& path, const std::string& dataset) {
  QuietHdf5 quiet;
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  SPHFDEM_REQUIRE(input, file.ok(), path.string() << ": cannot open as HDF5");
  Handle set = open_dataset(file.get(), path, dataset);
  std::size_t count = 1;
  for (auto d : dims_of(set.get())) count *= d;
  std::vector<long long> raw(count);
  SPHFDEM_REQUIRE(input, H5Dread(set.get(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) >= 0,
                  path.string() << ": cannot read " << dataset);
  return {raw.begin(), raw.end()};
}

}  // namespace sphfdem
