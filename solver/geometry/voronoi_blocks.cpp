#include "geometry/voronoi_blocks.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <unordered_map>
#include <vector>

#include "core/error.hpp"
#include "core/random.hpp"
#include "geometry/block_mesh_faces.hpp"

namespace sphfdem {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<int, K>;  // info: original index, -1 for mirrors
using Cb = CGAL::Delaunay_triangulation_cell_base_3<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
using Point = K::Point_3;

struct Face {
  int neighbour = -1;            // the other cell, or -1 on the box boundary
  std::vector<Vec3> corners;     // in order around the face
};

struct Cell {
  std::vector<Face> faces;
};

Vec3 to_vec(const Point& p) { return Vec3(p.x(), p.y(), p.z()); }

// Voronoi cells of `seeds` clipped to the box [lo, hi].
std::vector<Cell> voronoi_cells(const std::vector<Vec3>& seeds, const Vec3& lo, const Vec3& hi) {
  const int n = static_cast<int>(seeds.size());
  std::vector<std::pair<Point, int>> points;
  points.reserve(7 * seeds.size());
  for (int i = 0; i < n; ++i) points.push_back({Point(seeds[i].x(), seeds[i].y(), seeds[i].z()), i});
  for (int i = 0; i < n; ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      for (double plane : {lo[axis], hi[axis]}) {
        Vec3 m = seeds[i];
        m[axis] = 2.0 * plane - m[axis];
        points.push_back({Point(m.x(), m.y(), m.z()), -1});
      }
    }
  }
  Delaunay dt(points.begin(), points.end());
  std::vector<Delaunay::Vertex_handle> vertex(n);
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v)
    if (v->info() >= 0) vertex[v->info()] = v;
  std::vector<Cell> cells(n);
  for (int i = 0; i < n; ++i) {
    SPHFDEM_VERIFY(vertex[i] != Delaunay::Vertex_handle(), "Voronoi seed " << i << " was merged with another (duplicate point)");
    std::vector<Delaunay::Edge> edges;
    dt.finite_incident_edges(vertex[i], std::back_inserter(edges));
    std::vector<std::pair<int, Face>> faces;  // sort key: neighbour index (mirrors after)
    for (const auto& e : edges) {
      const auto a = e.first->vertex(e.second), b = e.first->vertex(e.third);
      const auto other = a == vertex[i] ? b : a;
      Face f;
      f.neighbour = other->info();
      auto c = dt.incident_cells(e), done = c;
      do {
        SPHFDEM_VERIFY(!dt.is_infinite(c), "Voronoi cell " << i << " is unbounded");
        f.corners.push_back(to_vec(dt.dual(c)));
      } while (++c != done);
      // Orient outward: the normal must point from seed i to the other point.
      const Vec3 other_p = to_vec(other->point());
      Vec3 normal = Vec3::Zero();
      for (std::size_t k = 0; k < f.corners.size(); ++k)
        normal += f.corners[k].cross(f.corners[(k + 1) % f.corners.size()]);
      if (normal.dot(other_p - seeds[i]) < 0.0) std::reverse(f.corners.begin(), f.corners.end());
      faces.push_back({f.neighbour >= 0 ? f.neighbour : n + static_cast<int>(faces.size()), std::move(f)});
    }
    std::stable_sort(faces.begin(), faces.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (auto& [key, f] : faces) cells[i].faces.push_back(std::move(f));
  }
  return cells;
}

// Smallest altitude of tetrahedron (a, b, c, d), signed as its volume: 3 V / (largest face area).
double signed_min_height(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double largest = std::max({(c - b).cross(d - b).norm(), (c - a).cross(d - a).norm(),
                                   (b - a).cross(d - a).norm(), (b - a).cross(c - a).norm()});
  return largest > 0.0 ? 6.0 * tetrahedron_volume(a, b, c, d) / largest : 0.0;
}

// Volume and centroid of a cell from its fan of tetrahedra about the corner average.
std::pair<double, Vec3> cell_centroid(const Cell& cell) {
  Vec3 ref = Vec3::Zero();
  int count = 0;
  for (const auto& f : cell.faces)
    for (const auto& c : f.corners) ref += c, ++count;
  ref /= count;
  double volume = 0.0;
  Vec3 moment = Vec3::Zero();
  for (const auto& f : cell.faces) {
    for (std::size_t k = 1; k + 1 < f.corners.size(); ++k) {
      const double v = tetrahedron_volume(ref, f.corners[0], f.corners[k], f.corners[k + 1]);
      volume += v;
      moment += v * 0.25 * (ref + f.corners[0] + f.corners[k] + f.corners[k + 1]);
    }
  }
  return {volume, moment / volume};
}

// Welds corners closer than tol to one representative, in an order that does not depend on
// CGAL's internal order (sorted coordinates), and snaps corners to the box planes. A corner
// joins only a representative that lies on every box plane the corner lies on: a corner of a
// boundary face never leaves its plane, so the cells still fill the box exactly (without this,
// tolerances above ~0.15 of the block size pulled boundary corners off their planes and lost
// up to 0.4 % of the volume).
class Welder {
 public:
  Welder(double tol, const Vec3& lo, const Vec3& hi) : tol_(tol), lo_(lo), hi_(hi) {}
  void add(const Vec3& p) { raw_.push_back(p); }
  void weld() {
    // Corners on the box's faces (to round-off) are snapped onto them and chosen first as
    // representatives, so welding never pulls a boundary face off its plane.
    std::vector<std::pair<int, Vec3>> sorted;
    for (const Vec3& p : raw_) {
      const Vec3 q = snapped(p);
      sorted.push_back({-std::popcount(planes(q)), q});
    }
    std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
      if (a.first != b.first) return a.first < b.first;
      return std::lexicographical_compare(a.second.data(), a.second.data() + 3, b.second.data(), b.second.data() + 3);
    });
    for (const auto& [rank, q] : sorted) {
      if (find(q) >= 0) continue;
      const int id = static_cast<int>(points_.size());
      points_.push_back(q);
      plane_mask_.push_back(planes(q));
      grid_[cell_key(q)].push_back(id);
    }
  }
  int find(const Vec3& raw) const {
    const Vec3 p = snapped(raw);
    const unsigned need = planes(p);
    const auto k = cell_index(p);
    int best = -1;
    double best_d = tol_;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = grid_.find(pack(k[0] + dx, k[1] + dy, k[2] + dz));
          if (it == grid_.end()) continue;
          for (int id : it->second) {
            if ((plane_mask_[id] & need) != need) continue;
            const double d = (points_[id] - p).norm();
            if (d <= best_d && (best < 0 || d < best_d || id < best)) best = id, best_d = d;
          }
        }
    return best;
  }
  const Vec3& point(int id) const { return points_[id]; }

 private:
  Vec3 snapped(const Vec3& p) const {
    Vec3 q = p;
    for (int d = 0; d < 3; ++d) {
      const double snap = 1e-9 * (hi_[d] - lo_[d]);
      if (std::fabs(q[d] - lo_[d]) <= snap) q[d] = lo_[d];
      if (std::fabs(q[d] - hi_[d]) <= snap) q[d] = hi_[d];
    }
    return q;
  }
  unsigned planes(const Vec3& q) const {  // bit 2d: on the low plane of axis d, 2d+1: the high one
    unsigned m = 0;
    for (int d = 0; d < 3; ++d) {
      if (q[d] == lo_[d]) m |= 1u << (2 * d);
      if (q[d] == hi_[d]) m |= 1u << (2 * d + 1);
    }
    return m;
  }
  std::array<long, 3> cell_index(const Vec3& p) const {
    return {static_cast<long>(std::floor(p.x() / tol_)), static_cast<long>(std::floor(p.y() / tol_)),
            static_cast<long>(std::floor(p.z() / tol_))};
  }
  static long long pack(long i, long j, long k) {
    return ((static_cast<long long>(i) & 0x1FFFFF) << 42) | ((static_cast<long long>(j) & 0x1FFFFF) << 21) |
           (static_cast<long long>(k) & 0x1FFFFF);
  }
  long long cell_key(const Vec3& p) const {
    const auto k = cell_index(p);
    return pack(k[0], k[1], k[2]);
  }
  double tol_;
  Vec3 lo_, hi_;
  std::vector<Vec3> raw_, points_;
  std::vector<unsigned> plane_mask_;
  std::unordered_map<long long, std::vector<int>> grid_;
};

}  // namespace

BlockMesh voronoi_blocks(const VoronoiBlockParams& p) {
  const Vec3 size = p.max - p.min;
  SPHFDEM_VERIFY(size.minCoeff() > 0.0 && p.block_size > 0.0, "voronoi_blocks: empty box or block size");
  const long count = std::max(1L, std::lround(size.prod() / std::pow(p.block_size, 3)));
  SPHFDEM_REQUIRE(input, count <= 2000000,
                  "[structure] block_size = " << p.block_size << " m gives " << count
                                              << " Voronoi blocks; allowed: at most 2e6 (use a larger block_size)");
  // 1. Seeds, uniformly at random in the box (GSL's defined sequence).
  Random rng(static_cast<std::uint64_t>(p.seed));
  std::vector<Vec3> seeds(static_cast<std::size_t>(count));
  for (auto& s : seeds) {
    const double x = rng.uniform(p.min.x(), p.max.x());
    const double y = rng.uniform(p.min.y(), p.max.y());
    const double z = rng.uniform(p.min.z(), p.max.z());
    s = Vec3(x, y, z);
  }
  // 2. Lloyd relaxation: each seed moves to its cell's centroid.
  std::vector<Cell> cells = voronoi_cells(seeds, p.min, p.max);
  for (int it = 0; it < p.lloyd_iterations; ++it) {
    for (std::size_t i = 0; i < seeds.size(); ++i) seeds[i] = cell_centroid(cells[i]).second;
    cells = voronoi_cells(seeds, p.min, p.max);
  }
  // 3. Weld the corners (shared ids across cells), then mesh each cell.
  Welder welder(p.merge_fraction * p.block_size, p.min, p.max);
  for (const auto& c : cells)
    for (const auto& f : c.faces)
      for (const auto& q : f.corners) welder.add(q);
  welder.weld();

  BlockMesh mesh;
  mesh.blocks = static_cast<int>(cells.size());
  // 4. Each cell's faces as welded corner ids (consecutive repeats removed; faces welded to
  //    fewer than three corners vanish, on both sides alike) and its centre, the corner average.
  struct WeldedFace {
    int neighbour = -1;
    std::vector<int> ids;  // in order around the face, outward for this cell
  };
  std::vector<std::vector<WeldedFace>> faces(cells.size());
  std::vector<Vec3> centre(cells.size(), Vec3::Zero());
  for (int i = 0; i < mesh.blocks; ++i) {
    std::vector<int> distinct;
    for (const auto& f : cells[i].faces) {
      std::vector<int> ids;
      for (const auto& q : f.corners) {
        const int id = welder.find(q);
        SPHFDEM_VERIFY(id >= 0, "Voronoi corner lost in welding");
        if (ids.empty() || ids.back() != id) ids.push_back(id);
      }
      while (ids.size() > 1 && ids.front() == ids.back()) ids.pop_back();
      if (ids.size() < 3) continue;
      for (int id : ids)
        if (std::find(distinct.begin(), distinct.end(), id) == distinct.end()) distinct.push_back(id);
      faces[i].push_back({f.neighbour, std::move(ids)});
    }
    for (int id : distinct) centre[i] += welder.point(id);
    centre[i] /= static_cast<double>(distinct.size());
  }
  // 5. Triangulate each face once (shared by its two cells, so both sides of an interface carry
  //    the same triangles) and join each triangle to the cell centre. A tetrahedron's critical
  //    step scales with its smallest altitude. A face keeps the fan about its corner average
  //    (the finer cut, which keeps the blocks' bending stiffness) unless the fan's worst
  //    tetrahedron (on either side) is lower than fan_altitude * block_size; then it takes, of
  //    the fan and every triangulation of its corner polygon, the one whose worst tetrahedron has
  //    the largest smallest altitude. Thin faces are better cut along their length: the fan puts
  //    its centre next to a long edge.
  struct FaceMesh {
    Vec3 centre = Vec3::Zero();              // used when a triangle has corner -1
    std::vector<std::array<int, 3>> triangles;  // welded ids (-1: the face centre), outward for the lower cell
  };
  std::map<std::pair<int, int>, FaceMesh> shared;
  auto triangulate = [&](int i, const WeldedFace& f) {
    const std::vector<int>& ids = f.ids;
    const int n = static_cast<int>(ids.size());
    FaceMesh fm;
    for (int id : ids) fm.centre += welder.point(id);
    fm.centre /= static_cast<double>(n);
    if (f.neighbour < 0) {
      for (int d = 0; d < 3; ++d) {  // boundary face centres lie exactly on their box plane
        bool lo_plane = true, hi_plane = true;
        for (int id : ids) {
          lo_plane = lo_plane && welder.point(id)[d] == p.min[d];
          hi_plane = hi_plane && welder.point(id)[d] == p.max[d];
        }
        if (lo_plane) fm.centre[d] = p.min[d];
        if (hi_plane) fm.centre[d] = p.max[d];
      }
    }
    auto pos = [&](int id) -> const Vec3& { return id < 0 ? fm.centre : welder.point(id); };
    // Quality of triangle (a, b, c), outward for cell i: the smaller signed smallest altitude of
    // its tetrahedra with the two cell centres (negative when one would be inverted).
    auto quality = [&](int a, int b, int c) {
      double q = signed_min_height(centre[i], pos(a), pos(b), pos(c));
      if (f.neighbour >= 0) q = std::min(q, signed_min_height(centre[f.neighbour], pos(a), pos(c), pos(b)));
      return q;
    };
    double fan = INFINITY;
    for (int k = 0; k < n; ++k) fan = std::min(fan, quality(-1, ids[k], ids[(k + 1) % n]));
    // Max-min triangulation of the polygon by dynamic programming over its diagonals
    // (best[a][b]: the best worst triangle of the sub-polygon a..b); n is small (< 20).
    std::vector<double> best(static_cast<std::size_t>(n * n), INFINITY);
    std::vector<int> split(static_cast<std::size_t>(n * n), -1);
    for (int len = 2; len < n; ++len)
      for (int a = 0; a + len < n; ++a) {
        const int b = a + len;
        double& out = best[a * n + b];
        out = -INFINITY;
        for (int k = a + 1; k < b; ++k) {
          // best[] of a single edge stays at +inf
          const double q = std::min({best[a * n + k], best[k * n + b], quality(ids[a], ids[k], ids[b])});
          if (q > out) out = q, split[a * n + b] = k;
        }
      }
    if (fan >= p.fan_altitude * p.block_size || !(best[n - 1] > fan)) {
      for (int k = 0; k < n; ++k) fm.triangles.push_back({-1, ids[k], ids[(k + 1) % n]});
    } else {
      std::vector<std::pair<int, int>> todo = {{0, n - 1}};
      while (!todo.empty()) {
        const auto [a, b] = todo.back();
        todo.pop_back();
        if (b - a < 2) continue;
        const int k = split[a * n + b];
        fm.triangles.push_back({ids[a], ids[k], ids[b]});
        todo.push_back({a, k});
        todo.push_back({k, b});
      }
    }
    return fm;
  };
  for (int i = 0; i < mesh.blocks; ++i) {
    // Block-local nodes: its corners (by welded id), its face centres, its centre.
    std::map<int, int> local;
    auto corner_node = [&](int id) {
      auto [it, inserted] = local.try_emplace(id, static_cast<int>(mesh.nodes.size()));
      if (inserted) {
        mesh.nodes.push_back(welder.point(id));
        mesh.node_block.push_back(i);
      }
      return it->second;
    };
    for (const auto& f : faces[i])
      for (int id : f.ids) corner_node(id);
    const int centre_node = static_cast<int>(mesh.nodes.size());
    mesh.nodes.push_back(centre[i]);
    mesh.node_block.push_back(i);
    for (const auto& f : faces[i]) {
      FaceMesh own;
      const FaceMesh* fm = &own;
      bool reversed = false;
      if (f.neighbour >= 0) {
        const auto key = std::minmax(i, f.neighbour);
        auto it = shared.find(key);
        if (it == shared.end()) it = shared.emplace(key, triangulate(i, f)).first;
        fm = &it->second;
        reversed = i != key.first;
      } else {
        own = triangulate(i, f);
      }
      int fc_node = -1;
      for (const auto& tri : fm->triangles) {
        auto node = [&](int id) {
          if (id >= 0) return corner_node(id);
          if (fc_node < 0) {
            fc_node = static_cast<int>(mesh.nodes.size());
            mesh.nodes.push_back(fm->centre);
            mesh.node_block.push_back(i);
          }
          return fc_node;
        };
        std::array<int, 4> t = {centre_node, node(tri[0]), node(tri[reversed ? 2 : 1]), node(tri[reversed ? 1 : 2])};
        const double v = tetrahedron_volume(mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]], mesh.nodes[t[3]]);
        if (v < 0.0) std::swap(t[2], t[3]);
        if (std::fabs(v) <= 1e-12 * std::pow(p.block_size, 3)) continue;  // flat sliver of a warped face
        mesh.tetrahedra.push_back(t);
        mesh.tet_block.push_back(i);
      }
    }
  }
  mesh.box_volume = size.prod();
  // Merging moves corners by up to the merge distance; too far, and a cell folds over itself
  // (an inverted tetrahedron, turned round above, then overlaps its neighbours). The cells of a
  // sound mesh fill the box to round-off.
  const double filled = mesh_volume(mesh);
  SPHFDEM_REQUIRE(input, std::fabs(filled - mesh.box_volume) <= 1e-9 * mesh.box_volume,
                  "[structure] merge_fraction = " << p.merge_fraction << " folds a Voronoi cell: the blocks' volume "
                      << "differs from the box's by " << (filled - mesh.box_volume) / mesh.box_volume
                      << " (relative); allowed: a smaller merge_fraction (0.1 always served so far)");
  detail::find_interfaces(mesh);
  mesh.source = "Voronoi blocks: " + std::to_string(mesh.blocks) + " cells, seed " + std::to_string(p.seed) + ", " +
                std::to_string(p.lloyd_iterations) + " Lloyd iterations";
  check_block_mesh(mesh);
  return mesh;
}

}  // namespace sphfdem
