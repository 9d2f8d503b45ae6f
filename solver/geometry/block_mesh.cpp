#include "geometry/block_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"
#include "geometry/block_mesh_faces.hpp"

namespace sphfdem {

double tetrahedron_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

double tetrahedron_aspect_ratio(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double v = std::fabs(tetrahedron_volume(a, b, c, d));
  const double area = 0.5 * ((b - a).cross(c - a).norm() + (b - a).cross(d - a).norm() +
                             (c - a).cross(d - a).norm() + (c - b).cross(d - b).norm());
  const double longest = std::max({(b - a).norm(), (c - a).norm(), (d - a).norm(), (c - b).norm(),
                                   (d - b).norm(), (d - c).norm()});
  if (!(v > 0.0)) return INFINITY;
  const double inradius = 3.0 * v / area;
  return longest / (2.0 * std::sqrt(6.0) * inradius);
}

double worst_aspect_ratio(const BlockMesh& mesh) {
  double worst = 0.0;
  for (const auto& t : mesh.tetrahedra) {
    worst = std::max(worst, tetrahedron_aspect_ratio(mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]],
                                                     mesh.nodes[t[3]]));
  }
  return worst;
}

double mesh_volume(const BlockMesh& mesh) {
  std::vector<double> v(mesh.tetrahedra.size());
  for (std::size_t e = 0; e < v.size(); ++e) {
    const auto& t = mesh.tetrahedra[e];
    v[e] = tetrahedron_volume(mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]], mesh.nodes[t[3]]);
  }
  return pairwise_sum(v);
}

void check_block_mesh(const BlockMesh& mesh) {
  const int nn = static_cast<int>(mesh.nodes.size());
  SPHFDEM_VERIFY(mesh.node_block.size() == mesh.nodes.size(), "block mesh: node_block has the wrong size");
  SPHFDEM_VERIFY(mesh.tet_block.size() == mesh.tetrahedra.size(), "block mesh: tet_block has the wrong size");
  SPHFDEM_VERIFY(mesh.interface_blocks.size() == mesh.interfaces.size(), "block mesh: interface_blocks size");
  for (std::size_t e = 0; e < mesh.tetrahedra.size(); ++e) {
    const auto& t = mesh.tetrahedra[e];
    for (int k = 0; k < 4; ++k) {
      SPHFDEM_VERIFY(t[k] >= 0 && t[k] < nn, "block mesh: tetrahedron " << e << " has node " << t[k] << " out of range");
      SPHFDEM_VERIFY(mesh.node_block[t[k]] == mesh.tet_block[e],
                     "block mesh: tetrahedron " << e << " uses node " << t[k] << " of another block");
    }
    const double v = tetrahedron_volume(mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]], mesh.nodes[t[3]]);
    SPHFDEM_VERIFY(v > 0.0, "block mesh: tetrahedron " << e << " has volume " << v << " m^3 (must be positive)");
  }
  for (std::size_t c = 0; c < mesh.interfaces.size(); ++c) {
    const auto& f = mesh.interfaces[c];
    for (int k = 0; k < 3; ++k) {
      SPHFDEM_VERIFY(f[k] >= 0 && f[k] < nn && f[k + 3] >= 0 && f[k + 3] < nn,
                     "block mesh: interface " << c << " has a node out of range");
      SPHFDEM_VERIFY(mesh.node_block[f[k]] == mesh.interface_blocks[c][0] &&
                         mesh.node_block[f[k + 3]] == mesh.interface_blocks[c][1],
                     "block mesh: interface " << c << " nodes are not on its two blocks");
      SPHFDEM_VERIFY((mesh.nodes[f[k]] - mesh.nodes[f[k + 3]]).norm() == 0.0,
                     "block mesh: interface " << c << " triangles do not coincide at corner " << k);
    }
  }
}

namespace detail {

FaceKey face_key(const Vec3& a, const Vec3& b, const Vec3& c) {
  std::array<std::array<double, 3>, 3> v = {{{a.x(), a.y(), a.z()}, {b.x(), b.y(), b.z()}, {c.x(), c.y(), c.z()}}};
  std::sort(v.begin(), v.end());
  FaceKey k;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) k[3 * i + j] = v[i][j];
  return k;
}

void find_interfaces(BlockMesh& mesh) {
  // 1. Boundary faces of each block: faces of its tetrahedra that no other tetrahedron of the
  //    same block shares (same node ids). Outward orientation of a positive tetrahedron.
  static constexpr int local[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  std::map<std::array<int, 3>, std::pair<std::array<int, 3>, int>> open;  // sorted ids -> (oriented, count)
  for (const auto& t : mesh.tetrahedra) {
    for (const auto& f : local) {
      std::array<int, 3> face = {t[f[0]], t[f[1]], t[f[2]]};
      std::array<int, 3> key = face;
      std::sort(key.begin(), key.end());
      auto [it, inserted] = open.try_emplace(key, face, 0);
      ++it->second.second;
    }
  }
  // 2. Pair block-boundary faces of different blocks that coincide in space.
  std::map<FaceKey, std::array<int, 3>> by_position;
  std::vector<std::array<int, 3>> boundary;
  for (const auto& [key, value] : open) {
    SPHFDEM_VERIFY(value.second <= 2, "block mesh: a face is shared by more than two tetrahedra");
    if (value.second == 1) boundary.push_back(value.first);
  }
  mesh.interfaces.clear();
  mesh.interface_blocks.clear();
  mesh.outer_faces.clear();
  std::vector<bool> matched(boundary.size(), false);
  std::map<FaceKey, std::size_t> first;
  for (std::size_t i = 0; i < boundary.size(); ++i) {
    const auto& f = boundary[i];
    const FaceKey key = face_key(mesh.nodes[f[0]], mesh.nodes[f[1]], mesh.nodes[f[2]]);
    auto [it, inserted] = first.try_emplace(key, i);
    if (inserted) continue;
    const auto& a = boundary[it->second];
    SPHFDEM_VERIFY(!matched[it->second], "block mesh: three block faces coincide");
    SPHFDEM_VERIFY(mesh.node_block[a[0]] != mesh.node_block[f[0]], "block mesh: a block touches itself");
    std::array<int, 6> iface{};
    for (int k = 0; k < 3; ++k) {
      iface[k] = a[k];
      int match = -1;
      for (int j = 0; j < 3; ++j)
        if (mesh.nodes[f[j]] == mesh.nodes[a[k]]) match = f[j];
      SPHFDEM_VERIFY(match >= 0, "block mesh: coincident faces with unmatched corners");
      iface[k + 3] = match;
    }
    mesh.interfaces.push_back(iface);
    mesh.interface_blocks.push_back({mesh.node_block[a[0]], mesh.node_block[f[0]]});
    matched[it->second] = matched[i] = true;
  }
  for (std::size_t i = 0; i < boundary.size(); ++i)
    if (!matched[i]) mesh.outer_faces.push_back(boundary[i]);
}

}  // namespace detail

BlockMesh merge_block_meshes(const BlockMesh& a, const BlockMesh& b) {
  BlockMesh m = a;
  const int offset = static_cast<int>(a.nodes.size());
  for (std::size_t i = 0; i < b.nodes.size(); ++i) {
    m.nodes.push_back(b.nodes[i]);
    m.node_block.push_back(b.node_block[i] + a.blocks);
  }
  for (std::size_t e = 0; e < b.tetrahedra.size(); ++e) {
    auto t = b.tetrahedra[e];
    for (int& k : t) k += offset;
    m.tetrahedra.push_back(t);
    m.tet_block.push_back(b.tet_block[e] + a.blocks);
  }
  m.blocks = a.blocks + b.blocks;
  m.box_volume = a.box_volume + b.box_volume;
  detail::find_interfaces(m);
  m.source = a.source + " + " + b.source;
  check_block_mesh(m);
  return m;
}

BlockMesh box_blocks(const Vec3& lo, const Vec3& hi, const std::array<int, 3>& n) {
  SPHFDEM_VERIFY(n[0] >= 1 && n[1] >= 1 && n[2] >= 1, "box_blocks: at least one block per axis");
  BlockMesh mesh;
  const Vec3 size = hi - lo;
  auto corner = [&](int i, int j, int k) {
    // Computed from integer indices alone, so that neighbouring blocks get identical bits.
    return Vec3(lo.x() + size.x() * i / n[0], lo.y() + size.y() * j / n[1], lo.z() + size.z() * k / n[2]);
  };
  static constexpr int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  int block = 0;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i, ++block) {
        const int base = static_cast<int>(mesh.nodes.size());
        for (int c = 0; c < 8; ++c) {
          mesh.nodes.push_back(corner(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)));
          mesh.node_block.push_back(block);
        }
        for (const auto& p : perms) {
          int v = 0;
          std::array<int, 4> t{};
          t[0] = base + v;
          for (int s = 0; s < 3; ++s) {
            v |= 1 << p[s];
            t[s + 1] = base + v;
          }
          const auto& x = mesh.nodes;
          if (tetrahedron_volume(x[t[0]], x[t[1]], x[t[2]], x[t[3]]) < 0.0) std::swap(t[2], t[3]);
          mesh.tetrahedra.push_back(t);
          mesh.tet_block.push_back(block);
        }
      }
  mesh.blocks = block;
  mesh.box_volume = size.prod();
  detail::find_interfaces(mesh);
  mesh.source = "box of " + std::to_string(n[0]) + " x " + std::to_string(n[1]) + " x " + std::to_string(n[2]) +
                " cube blocks";
  check_block_mesh(mesh);
  return mesh;
}

}  // namespace sphfdem
