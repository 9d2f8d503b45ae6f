#include "geometry/gmsh_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"
#include "geometry/block_mesh_faces.hpp"

namespace sphfdem {

namespace {

// Line-numbered tokens of the file, so that every complaint can say where.
class Tokens {
 public:
  explicit Tokens(const std::filesystem::path& file) : file_(file) {
    std::ifstream in(file, std::ios::binary);
    SPHFDEM_REQUIRE(input, in.good(), file.string() << ": cannot open the Gmsh mesh");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      std::istringstream ss(line);
      for (std::string t; ss >> t;) tokens_.push_back({t, number});
    }
  }
  bool done() const { return pos_ >= tokens_.size(); }
  int line() const { return pos_ < tokens_.size() ? tokens_[pos_].second : (tokens_.empty() ? 0 : tokens_.back().second); }
  std::string where() const { return file_.string() + ":" + std::to_string(line()) + ": "; }
  std::string next(const char* what) {
    SPHFDEM_REQUIRE(input, !done(), file_.string() << ": the file ends where " << what << " was expected");
    return tokens_[pos_++].first;
  }
  std::size_t left() const { return tokens_.size() - pos_; }
  // A count that must fit in what is left of the file (a corrupt count must not allocate).
  long count(const char* what) {
    const std::string w = where();
    const long n = integer(what);
    SPHFDEM_REQUIRE(input, n >= 0 && static_cast<std::size_t>(n) <= left(),
                    w << what << " = " << n << " does not fit the file (" << left() << " values left)");
    return n;
  }
  long integer(const char* what) { return parse<long>(what, "an integer"); }
  double real(const char* what) { return parse<double>(what, "a number"); }
  void expect(const std::string& word) {
    const std::string w = where();
    const std::string t = next(word.c_str());
    SPHFDEM_REQUIRE(input, t == word, w << "expected " << word << ", found \"" << t << "\"");
  }
  // Skips to just after `end` (an unknown section).
  void skip_to(const std::string& end) {
    while (!done() && tokens_[pos_].first != end) ++pos_;
    SPHFDEM_REQUIRE(input, !done(), file_.string() << ": missing " << end);
    ++pos_;
  }

 private:
  // The next token as a T, all of it (std::stol / std::stod), or an Error naming file:line.
  template <class T>
  T parse(const char* what, const char* kind) {
    const std::string w = where();
    const std::string t = next(what);
    try {
      std::size_t used = 0;
      const T v = std::is_integral_v<T> ? static_cast<T>(std::stol(t, &used)) : static_cast<T>(std::stod(t, &used));
      if (used == t.size()) return v;
    } catch (const std::exception&) {
    }
    SPHFDEM_FAIL(input, w << "expected " << what << " (" << kind << "), found \"" << t << "\"");
  }
  std::filesystem::path file_;
  std::vector<std::pair<std::string, int>> tokens_;
  std::size_t pos_ = 0;
};

// $MeshFormat: version 4.1, ASCII.
void read_format(Tokens& in) {
  const std::string wv = in.where();
  const std::string version = in.next("the format version");
  const long binary = in.integer("the file type (0 for ASCII)");
  in.integer("the data size");
  SPHFDEM_REQUIRE(input, version == "4.1",
                  wv << "Gmsh mesh format " << version << "; allowed: 4.1 (in Gmsh: File > Export, "
                    << "\"Version 4 ASCII\")");
  SPHFDEM_REQUIRE(input, binary == 0,
                  wv << "binary Gmsh mesh; allowed: ASCII (in Gmsh: File > Export, \"Version 4 ASCII\")");
  in.expect("$EndMeshFormat");
}

// $Entities: the physical tag of each volume (0: none); points, curves and surfaces skipped.
std::map<long, long> read_entities(Tokens& in) {
  std::map<long, long> volume_physical;
  const long points = in.integer("the number of points"), curves = in.integer("the number of curves"),
             surfaces = in.integer("the number of surfaces"), volumes = in.integer("the number of volumes");
  for (long i = 0; i < points; ++i) {
    in.integer("a point tag");
    for (int k = 0; k < 3; ++k) in.real("a coordinate");
    const long n = in.integer("the number of physical tags");
    for (long j = 0; j < n; ++j) in.integer("a physical tag");
  }
  auto bounded = [&](long count, const char* bounding) {
    for (long i = 0; i < count; ++i) {
      in.integer("an entity tag");
      for (int k = 0; k < 6; ++k) in.real("a bounding-box coordinate");
      const long n = in.integer("the number of physical tags");
      for (long j = 0; j < n; ++j) in.integer("a physical tag");
      const long b = in.integer(bounding);
      for (long j = 0; j < b; ++j) in.integer("a bounding entity tag");
    }
  };
  bounded(curves, "the number of bounding points");
  bounded(surfaces, "the number of bounding curves");
  for (long i = 0; i < volumes; ++i) {
    const long tag = in.integer("a volume tag");
    for (int k = 0; k < 6; ++k) in.real("a bounding-box coordinate");
    const long n = in.integer("the number of physical tags");
    long physical = 0;
    for (long j = 0; j < n; ++j) {
      const long p = in.integer("a physical tag");
      if (j == 0) physical = p;
    }
    volume_physical[tag] = physical;
    const long b = in.integer("the number of bounding surfaces");
    for (long j = 0; j < b; ++j) in.integer("a bounding surface tag");
  }
  in.expect("$EndEntities");
  return volume_physical;
}

// $Nodes: tag -> position.
void read_nodes(Tokens& in, std::map<long, Vec3>& nodes) {
  const long blocks = in.count("the number of node blocks");
  in.integer("the number of nodes");
  in.integer("the smallest node tag");
  in.integer("the largest node tag");
  for (long b = 0; b < blocks; ++b) {
    in.integer("the entity dimension");
    in.integer("the entity tag");
    const long parametric = in.integer("the parametric flag");
    const long count = in.count("the number of nodes in the block");
    std::vector<long> tags(static_cast<std::size_t>(count));
    for (auto& t : tags) t = in.integer("a node tag");
    for (long t : tags) {
      Vec3 x;
      for (int k = 0; k < 3; ++k) x[k] = in.real("a node coordinate");
      SPHFDEM_REQUIRE(input, std::isfinite(x.x()) && std::isfinite(x.y()) && std::isfinite(x.z()),
                      in.where() << "node " << t << " has a non-finite coordinate");
      if (parametric) {
        SPHFDEM_FAIL(input, in.where() << "parametric node coordinates are not supported; export without "
                                          "\"Save parametric coordinates\"");
      }
      nodes[t] = x;
    }
  }
  in.expect("$EndNodes");
}

// $Elements: the tetrahedra of volumes, as (volume entity, node tags); lower-dimensional
// elements are counted and skipped.
void read_elements(Tokens& in, std::vector<std::pair<long, std::array<long, 4>>>& tets, long& skipped) {
  const long blocks = in.count("the number of element blocks");
  in.integer("the number of elements");
  in.integer("the smallest element tag");
  in.integer("the largest element tag");
  static const std::map<long, int> nodes_of_type = {{1, 2}, {2, 3}, {3, 4}, {4, 4}, {5, 8}, {6, 6}, {7, 5},
                                                    {8, 3}, {9, 6}, {11, 10}, {15, 1}};
  for (long b = 0; b < blocks; ++b) {
    const long dim = in.integer("the entity dimension");
    const long entity = in.integer("the entity tag");
    const std::string wt = in.where();
    const long type = in.integer("the element type");
    const long count = in.count("the number of elements in the block");
    auto it = nodes_of_type.find(type);
    SPHFDEM_REQUIRE(input, it != nodes_of_type.end(),
                    wt << "element type " << type << " is not supported; allowed: 4-node tetrahedra (type 4) "
                       << "in volumes, lower-dimensional elements are ignored");
    SPHFDEM_REQUIRE(input, dim != 3 || type == 4,
                    wt << "volume " << entity << " holds elements of type " << type
                       << "; allowed: 4-node tetrahedra (type 4); set Mesh > Element order 1 and no recombination");
    for (long e = 0; e < count; ++e) {
      in.integer("an element tag");
      std::array<long, 4> t{};
      for (int k = 0; k < it->second; ++k) {
        const long n = in.integer("a node tag");
        if (k < 4) t[k] = n;
      }
      if (dim == 3) tets.push_back({entity, t});
      else ++skipped;
    }
  }
  in.expect("$EndElements");
}

// The blocks: physical volumes, numbered in ascending physical tag; nodes duplicated per block
// so that blocks meet at interfaces.
BlockMesh assemble_blocks(const std::filesystem::path& file, const std::map<long, Vec3>& nodes,
                          const std::map<long, long>& volume_physical,
                          const std::vector<std::pair<long, std::array<long, 4>>>& tets) {
  std::map<long, int> block_of_physical;
  std::map<long, bool> meshed;
  for (const auto& [volume, t] : tets) meshed[volume] = true;
  for (const auto& [volume, physical] : volume_physical) {
    if (!meshed.count(volume)) continue;  // an empty volume is no block
    SPHFDEM_REQUIRE(input, physical != 0,
                    file.string() << ": volume " << volume << " has no physical group; every volume must belong to "
                                  << "a physical volume, which is its block");
    block_of_physical.emplace(physical, 0);
  }
  int next = 0;
  for (auto& [physical, block] : block_of_physical) block = next++;
  BlockMesh mesh;
  mesh.blocks = next;
  std::map<std::pair<int, long>, int> local;  // (block, gmsh node) -> node index
  // (block, position) -> gmsh node: two nodes of one block at one point are not merged by
  // Gmsh's export and would make faces that coincide in space but not in nodes.
  std::map<std::pair<int, std::array<double, 3>>, long> at_position;
  for (const auto& [volume, t] : tets) {
    auto v = volume_physical.find(volume);
    SPHFDEM_REQUIRE(input, v != volume_physical.end(), file.string() << ": elements in volume " << volume
                                                                     << ", which $Entities does not list");
    const int block = block_of_physical[v->second];
    std::array<int, 4> tet{};
    for (int k = 0; k < 4; ++k) {
      auto n = nodes.find(t[k]);
      SPHFDEM_REQUIRE(input, n != nodes.end(), file.string() << ": a tetrahedron uses node " << t[k]
                                                             << ", which $Nodes does not define");
      auto [it, inserted] = local.try_emplace({block, t[k]}, static_cast<int>(mesh.nodes.size()));
      if (inserted) {
        const Vec3& x = n->second;
        auto [p, fresh] = at_position.try_emplace({block, {x.x(), x.y(), x.z()}}, t[k]);
        SPHFDEM_REQUIRE(input, fresh,
                        file.string() << ": nodes " << p->second << " and " << t[k] << " of physical volume "
                                      << v->second << " lie at the same point (" << x.x() << ", " << x.y() << ", "
                                      << x.z() << "); allowed: one node per point in a block (in Gmsh: Geometry > "
                                         "Coherence, or Mesh > Remove duplicate nodes)");
        mesh.nodes.push_back(x);
        mesh.node_block.push_back(block);
      }
      tet[k] = it->second;
    }
    const double volume6 = tetrahedron_volume(mesh.nodes[tet[0]], mesh.nodes[tet[1]], mesh.nodes[tet[2]], mesh.nodes[tet[3]]);
    SPHFDEM_REQUIRE(input, volume6 != 0.0, file.string() << ": a tetrahedron of volume " << volume << " is flat");
    // Finite coordinates can overflow the volume (|x| above about 1e100 m): a NaN or infinite
    // volume passed the test above and reached check_block_mesh as an internal error (found by
    // fuzzing, issue 14).
    SPHFDEM_REQUIRE(input, std::isfinite(volume6),
                    file.string() << ": a tetrahedron of volume " << volume << " (nodes " << t[0] << ", " << t[1]
                                  << ", " << t[2] << ", " << t[3]
                                  << ") has a volume that overflows; allowed: coordinates below about 1e100 m");
    if (volume6 < 0.0) std::swap(tet[2], tet[3]);
    mesh.tetrahedra.push_back(tet);
    mesh.tet_block.push_back(block);
  }
  // A tetrahedron listed twice, or a face of more than two tetrahedra of one block (tetrahedra
  // that overlap), breaks find_interfaces' invariants or doubles mass; here it comes from the
  // file, so it is the file's error (exit 2), not the program's (found by fuzzing).
  {
    static constexpr int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    std::map<std::array<int, 3>, int> uses;
    std::set<std::array<int, 4>> seen;
    for (const auto& t : mesh.tetrahedra) {
      std::array<int, 4> sorted = t;
      std::sort(sorted.begin(), sorted.end());
      SPHFDEM_REQUIRE(input, seen.insert(sorted).second,
                      file.string() << ": a tetrahedron of block " << mesh.node_block[t[0]] + 1
                                    << " (the physical volumes, numbered from 1 in ascending tag) is listed twice "
                                       "(it would count its mass twice); allowed: each tetrahedron once");
      for (const auto& f : faces) {
        std::array<int, 3> key = {t[f[0]], t[f[1]], t[f[2]]};
        std::sort(key.begin(), key.end());
        SPHFDEM_REQUIRE(input, ++uses[key] <= 2,
                        file.string() << ": a triangle of block " << mesh.node_block[key[0]] + 1
                                      << " (the physical volumes, numbered from 1 in ascending tag) is a face of "
                                         "more than two tetrahedra: tetrahedra overlap; allowed: a conforming mesh, each face shared by at most two");
      }
    }
  }
  // The blocks' faces are matched in space. Faces of three blocks at one place (blocks that
  // overlap) break that matching's invariants; for a mesh read from a file they are the file's
  // fault, so its internal Error becomes an input one naming the file.
  try {
    detail::find_interfaces(mesh);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::internal) throw;
    SPHFDEM_FAIL(input, file.string() << ": the blocks (physical volumes) do not fit together: " << e.what()
                                      << "; allowed: blocks that meet face to face without overlapping");
  }
  for (const auto& t : mesh.tetrahedra)
    mesh.box_volume += tetrahedron_volume(mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]], mesh.nodes[t[3]]);
  mesh.source = "Gmsh mesh " + file.filename().string() + ": " + std::to_string(mesh.blocks) + " physical volumes";
  check_block_mesh(mesh);
  return mesh;
}

}  // namespace

BlockMesh read_gmsh_blocks(const std::filesystem::path& file) {
  Tokens in(file);
  std::map<long, Vec3> nodes;                           // Gmsh node tag -> position
  std::map<long, long> volume_physical;                 // volume entity tag -> physical tag (0: none)
  std::vector<std::pair<long, std::array<long, 4>>> tets;  // (volume entity, node tags)
  bool format = false, entities = false;
  long skipped = 0;
  while (!in.done()) {
    const std::string w = in.where();
    const std::string section = in.next("a section");
    if (section == "$MeshFormat") {
      read_format(in);
      format = true;
    } else if (section == "$Entities") {
      SPHFDEM_REQUIRE(input, format, w << "$Entities before $MeshFormat");
      volume_physical = read_entities(in);
      entities = true;
    } else if (section == "$Nodes") {
      read_nodes(in, nodes);
    } else if (section == "$Elements") {
      read_elements(in, tets, skipped);
    } else if (!section.empty() && section[0] == '$') {
      in.skip_to("$End" + section.substr(1));
    } else {
      SPHFDEM_FAIL(input, w << "expected a section such as $MeshFormat, found \"" << section << "\"");
    }
  }
  SPHFDEM_REQUIRE(input, format, file.string() << ": no $MeshFormat section: not a Gmsh mesh");
  SPHFDEM_REQUIRE(input, entities, file.string() << ": no $Entities section (MSH 4.1 writes one)");
  SPHFDEM_REQUIRE(input, !tets.empty(), file.string() << ": no tetrahedra in any volume");
  return assemble_blocks(file, nodes, volume_physical, tets);
}

}  // namespace sphfdem
