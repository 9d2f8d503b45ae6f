#include "contact/block_contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"
#include "geometry/triangle_mesh.hpp"

namespace sphfdem {

namespace {

Vec3 at(const double* x, int n) { return Vec3(x[3 * n], x[3 * n + 1], x[3 * n + 2]); }

}  // namespace

BlockContact::BlockContact(const BlockMesh& mesh, const BlockContactParams& p) : mesh_(mesh), p_(p) {
  SPHFDEM_VERIFY(p_.normal_stiffness > 0.0 && p_.thickness > 0.0 && p_.friction >= 0.0 && p_.restitution > 0.0 &&
                     p_.restitution <= 1.0,
                 "contact parameters");
  // Surface triangles of every block, outward: outer faces, and both sides of each interface
  // (the a side as stored, the b side reversed).
  for (const auto& f : mesh.outer_faces) faces_.push_back({f, mesh.node_block[f[0]], true});
  outer_count_ = faces_.size();
  for (const auto& c : mesh.interfaces) {
    faces_.push_back({{c[0], c[1], c[2]}, mesh.node_block[c[0]], false});
    faces_.push_back({{c[3], c[5], c[4]}, mesh.node_block[c[3]], false});
  }
  active_faces_of_node_.assign(mesh.nodes.size(), 0);
  for (const auto& f : faces_) {
    const Vec3 &a = mesh.nodes[f.node[0]], &b = mesh.nodes[f.node[1]], &c = mesh.nodes[f.node[2]];
    face_area_.push_back(0.5 * (b - a).cross(c - a).norm());
  }
  for (std::size_t i = 0; i < faces_.size(); ++i)
    if (faces_[i].active)
      for (int n : faces_[i].node) ++active_faces_of_node_[n];
  node_face_offset_.assign(mesh.nodes.size() + 1, 0);
  for (const auto& f : faces_)
    for (int n : f.node) ++node_face_offset_[n + 1];
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i) node_face_offset_[i + 1] += node_face_offset_[i];
  node_face_.assign(static_cast<std::size_t>(node_face_offset_.back()), 0);
  {
    std::vector<int> fill(node_face_offset_.begin(), node_face_offset_.end() - 1);
    for (std::size_t i = 0; i < faces_.size(); ++i)
      for (int n : faces_[i].node) node_face_[fill[n]++] = static_cast<int>(i);
  }
  node_slave_.assign(mesh.nodes.size(), -1);
  for (const auto& f : faces_)
    for (int n : f.node) node_slave_[n] = 0;
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
    if (node_slave_[i] == 0) {
      node_slave_[i] = static_cast<int>(slaves_.size());
      slaves_.push_back(static_cast<int>(i));
    }
  bonds_.assign(mesh.nodes.size(), {});
  for (std::size_t e = 0; e < mesh.interfaces.size(); ++e) {
    const auto& c = mesh.interfaces[e];
    const int ba = mesh.interface_blocks[e][0], bb = mesh.interface_blocks[e][1];
    auto add = [&](int node, int block) {
      auto& list = bonds_[node];
      auto it = std::find_if(list.begin(), list.end(), [&](const auto& b) { return b.first == block; });
      if (it == list.end()) list.push_back({block, 1});
      else ++it->second;
    };
    for (int k = 0; k < 3; ++k) add(c[k], bb), add(c[k + 3], ba);
  }
  double mean_edge = 0.0;
  for (const auto& f : faces_)
    for (int k = 0; k < 3; ++k) mean_edge += (mesh.nodes[f.node[k]] - mesh.nodes[f.node[(k + 1) % 3]]).norm();
  mean_edge /= std::max<double>(1.0, 3.0 * static_cast<double>(faces_.size()));
  // Contact is needed at all only between separate bonded assemblies, or once an interface
  // has failed: count the assemblies (union-find over intact interfaces).
  std::vector<int> parent(static_cast<std::size_t>(mesh.blocks));
  for (int i = 0; i < mesh.blocks; ++i) parent[i] = i;
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& ib : mesh.interface_blocks) parent[root(ib[0])] = root(ib[1]);
  for (int i = 0; i < mesh.blocks; ++i) assemblies_ += root(i) == i ? 1 : 0;
  // Cells about the mean face edge: faces are binned into every cell they overlap.
  cell_ = std::max(mean_edge, 2.0 * p_.thickness);
  records_.assign(slaves_.size(), Record{});
  history_.assign(slaves_.size(), History{});
  trial_ = history_;
  pending_ = false;
}

double BlockContact::stored_energy() const {
  std::vector<double> e(slaves_.size(), 0.0);
  for (std::size_t s = 0; s < slaves_.size(); ++s) {
    const Record& r = records_[s];
    if (r.face < 0) continue;
    const double k1 = r.stiffness;
    const double k2 = k1 / (p_.restitution * p_.restitution);
    const double g = r.gap, gmax = history_[s].deepest;
    // On the loading line 1/2 k1 g^2; below the deepest gap the unloading line k2 (g - g0),
    // g0 = gmax (1 - k1/k2), holds 1/2 k2 (g - g0)^2.
    const double g0 = gmax * (1.0 - k1 / k2);
    const double normal = g >= gmax ? 0.5 * k1 * g * g : (g > g0 ? 0.5 * k2 * (g - g0) * (g - g0) : 0.0);
    e[s] = normal + (k1 > 0.0 ? 0.5 * history_[s].tangential.squaredNorm() / k1 : 0.0);
  }
  return pairwise_sum(e);
}

double BlockContact::slave_area(int node, const Vec3& n, const double* x) const {
  double area = 0.0;
  for (int j = node_face_offset_[node]; j < node_face_offset_[node + 1]; ++j) {
    const Face& f = faces_[node_face_[j]];
    if (!f.active) continue;
    const Vec3 a = at(x, f.node[0]);
    const Vec3 cross = (at(x, f.node[1]) - a).cross(at(x, f.node[2]) - a);  // 2 area x outward normal
    area += std::max(0.0, -cross.dot(n)) / 6.0;  // a third of the projected area
  }
  return area;
}

double BlockContact::max_stiffness_over_mass(const std::vector<double>& node_mass) const {
  std::vector<double> area(mesh_.nodes.size(), 0.0);
  for (std::size_t i = 0; i < faces_.size(); ++i)
    for (int n : faces_[i].node) area[n] += face_area_[i] / 3.0;
  double worst = 0.0;
  for (int n : slaves_) worst = std::max(worst, p_.unloading_stiffness() * area[n] / node_mass[n]);
  return 4.0 * worst;
}

void BlockContact::reset() {
  records_.assign(slaves_.size(), Record{});
  history_.assign(slaves_.size(), History{});
  trial_ = history_;
  pending_ = false;
  active_ = 0;
  max_gap_ = 0.0;
}

void BlockContact::save_state(StateArchive& a, const std::string& prefix) const {
  a.put_raw(prefix + "records", records_);
  a.put_raw(prefix + "history", history_);
  a.put_raw(prefix + "trial", trial_);
  a.put_integer(prefix + "pending", pending_ ? 1 : 0);
  a.put_integer(prefix + "active", active_);
  a.put_integer(prefix + "released", released_);
  a.put_real(prefix + "max_gap", max_gap_);
}

void BlockContact::restore_state(const StateArchive& a, const std::string& prefix) {
  a.raw_into(prefix + "records", records_);
  a.raw_into(prefix + "history", history_);
  a.raw_into(prefix + "trial", trial_);
  SPHFDEM_REQUIRE(input, records_.size() == slaves_.size() && history_.size() == slaves_.size() &&
                             trial_.size() == slaves_.size(),
                  a.source << ": block contact of " << history_.size() << " slave nodes; this structure has "
                           << slaves_.size());
  pending_ = a.integer(prefix + "pending") != 0;
  active_ = a.integer(prefix + "active");
  SPHFDEM_REQUIRE(input, a.integer(prefix + "released") == released_,
                  a.source << ": " << a.integer(prefix + "released") << " released interfaces in the block contact, "
                           << released_ << " removed in the structure");
  max_gap_ = a.real(prefix + "max_gap");
}

void BlockContact::commit_history() {
  if (pending_) history_.swap(trial_);
  pending_ = false;
}

void BlockContact::release_interface(std::size_t e) {
  const auto& c = mesh_.interfaces[e];
  const int ba = mesh_.interface_blocks[e][0], bb = mesh_.interface_blocks[e][1];
  auto unbond = [&](int node, int block) {
    for (auto& b : bonds_[node])
      if (b.first == block && b.second > 0) --b.second;
  };
  for (int k = 0; k < 3; ++k) unbond(c[k], bb), unbond(c[k + 3], ba);
  ++released_;
  for (std::size_t side = 0; side < 2; ++side) {
    Face& f = faces_[outer_count_ + 2 * e + side];
    if (f.active) continue;
    f.active = true;
    for (int n : f.node) ++active_faces_of_node_[n];
  }
}

bool BlockContact::bonded(int node, int block) const {
  for (const auto& b : bonds_[node])
    if (b.first == block) return b.second > 0;
  return false;
}

void BlockContact::build_grid(const double* x) {
  // Grid over the current bounding box of the exposed surface nodes.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int n : slaves_) {
    if (active_faces_of_node_[n] == 0) continue;
    lo = lo.cwiseMin(at(x, n));
    hi = hi.cwiseMax(at(x, n));
  }
  if (!(lo.x() <= hi.x())) lo = hi = Vec3::Zero();
  // Cells of about the mean face size, and no more than eight per face (blocks thrown far apart
  // would otherwise ask for a huge, empty grid).
  const Vec3 extent = hi - lo + Vec3::Constant(2.0 * cell_);
  const double budget = 8.0 * static_cast<double>(faces_.size()) + 8.0;
  const double size = std::max(cell_, std::cbrt(extent.prod() / budget));
  std::array<long, 3> dims{};
  const Vec3 corner = lo - Vec3::Constant(size);
  for (int d = 0; d < 3; ++d) dims[d] = std::max(1L, static_cast<long>(std::ceil((hi[d] - corner[d]) / size)) + 2);
  // Each active face goes into every cell its bounding box (grown by the contact thickness)
  // overlaps, so a slave need look only in its own cell.
  bins_.reset(corner, size, dims);
  bins_.fill(faces_.size(), p_.thickness, [&](std::size_t i, Vec3& flo, Vec3& fhi) {
    if (!faces_[i].active) return false;
    flo = at(x, faces_[i].node[0]), fhi = flo;
    for (int k = 1; k < 3; ++k) {
      flo = flo.cwiseMin(at(x, faces_[i].node[k]));
      fhi = fhi.cwiseMax(at(x, faces_[i].node[k]));
    }
    return true;
  });
}

void BlockContact::add_forces(const double* x, const double* x_prev, double* f) {
  if (!needed()) {  // one bonded assembly, nothing failed: no free face can touch another
    active_ = 0;
    max_gap_ = 0.0;
    return;
  }
  build_grid(x);
  pending_ = true;
  const long ns = static_cast<long>(slaves_.size());
  // 1. Narrow phase per slave (gather form: each slave writes only its own record).
#pragma omp parallel for schedule(static) if (ns >= 2048)
  for (long s = 0; s < ns; ++s) {
    const int node = slaves_[s];
    History& next = trial_[s];
    next = history_[s];
    Record rec;
    if (active_faces_of_node_[node] == 0) {  // inside a bonded assembly: no surface to touch
      records_[s] = rec;
      next.tangential.setZero();
      next.last_face = -1;
      next.deepest = 0.0;
      continue;
    }
    const int block = mesh_.node_block[node];
    const Vec3 p = at(x, node);
    // The nearest face of each other block decides whether the slave is inside that block (a
    // slave just below one block's top face may also lie a little behind a neighbouring
    // block's side face); of the blocks it is inside, the shallowest penetration wins.
    constexpr int max_blocks = 8;
    int cand_block[max_blocks], cand_face[max_blocks], cands = 0;
    double cand_dist[max_blocks], cand_w[max_blocks][3];
    bool cand_behind[max_blocks];
    Vec3 cand_n[max_blocks];
    const auto [first, last] = bins_.items(bins_.cell_of(p, true));
    for (const int* q = first; q != last; ++q) {
      const int fi = *q;
      const Face& face = faces_[fi];
      if (face.block == block || bonded(node, face.block)) continue;
      const Vec3 a = at(x, face.node[0]), b = at(x, face.node[1]), cc = at(x, face.node[2]);
      Vec3 n = (b - a).cross(cc - a);
      const double len = n.norm();
      if (!(len > 0.0)) continue;
      n /= len;
      const double signed_distance = (p - a).dot(n);
      if (std::fabs(signed_distance) > p_.thickness) continue;
      double w[3];
      closest_point_on_triangle(p, a, b, cc, w);
      const Vec3 q3 = w[0] * a + w[1] * b + w[2] * cc;
      // Only a slave whose projection falls on the face (not beyond an edge) touches it; the
      // tolerance is relative to the face's size.
      if ((p - q3 - signed_distance * n).norm() > 1e-9 * std::sqrt(len)) continue;
      const double distance = std::fabs(signed_distance);
      int slot = -1;
      for (int k = 0; k < cands; ++k)
        if (cand_block[k] == face.block) slot = k;
      if (slot < 0) {
        if (cands == max_blocks) continue;
        slot = cands++;
        cand_block[slot] = face.block;
        cand_dist[slot] = INFINITY;
        cand_face[slot] = -1;
      }
      if (distance < cand_dist[slot] || (distance == cand_dist[slot] && fi < cand_face[slot])) {
        cand_dist[slot] = distance, cand_face[slot] = fi, cand_n[slot] = n;
        cand_behind[slot] = signed_distance < 0.0;
        for (int k = 0; k < 3; ++k) cand_w[slot][k] = w[k];
      }
    }
    double best = std::numeric_limits<double>::infinity();
    Vec3 best_n = Vec3::Zero();
    for (int k = 0; k < cands; ++k) {
      if (!cand_behind[k]) continue;
      if (cand_dist[k] < best || (cand_dist[k] == best && cand_face[k] < rec.face)) {
        best = cand_dist[k], best_n = cand_n[k], rec.face = cand_face[k];
        for (int j = 0; j < 3; ++j) rec.w[j] = cand_w[k][j];
      }
    }
    const bool behind = rec.face >= 0;
    if (rec.face >= 0 && !behind) rec.face = -1;  // nearest face is in front: no contact
    if (rec.face < 0) {
      next.tangential.setZero();
      next.last_face = -1;
      next.deepest = 0.0;
      records_[s] = rec;
      continue;
    }
    // Walton-Braun: load along k, unload and reload along k/e^2 below the deepest gap.
    double fn = 0.0;
    const double k1 = p_.normal_stiffness * slave_area(node, best_n, x);
    if (!(k1 > 0.0)) {  // no exposed area facing the master face: nothing to press with
      next.tangential.setZero();
      next.last_face = -1;
      next.deepest = 0.0;
      records_[s] = Record{};
      continue;
    }
    rec.stiffness = k1;
    if (best >= next.deepest) {
      next.deepest = best;
      fn = k1 * best;
    } else {
      const double k2 = k1 / (p_.restitution * p_.restitution);
      fn = std::max(0.0, k1 * next.deepest + k2 * (best - next.deepest));
    }
    // Friction: slip increment of the slave against the contact point on the face.
    const Face& face = faces_[rec.face];
    Vec3 slip = (p - at(x_prev, node));
    for (int k = 0; k < 3; ++k) slip -= rec.w[k] * (at(x, face.node[k]) - at(x_prev, face.node[k]));
    slip -= slip.dot(best_n) * best_n;
    Vec3 ft = next.last_face >= 0 ? Vec3(next.tangential - next.tangential.dot(best_n) * best_n) : Vec3::Zero();
    ft -= k1 * slip;  // k_t = k_n
    const double limit = p_.friction * fn;
    const double mag = ft.norm();
    if (mag > limit) ft *= (mag > 0.0 ? limit / mag : 0.0);  // sliding
    next.tangential = ft;
    next.last_face = rec.face;
    rec.force = fn * best_n + ft;
    rec.gap = best;
    records_[s] = rec;
  }
  // 2. Gather: the slave's own force, then the reactions onto master-face nodes, in slave order.
  long active = 0;
  double deepest = 0.0;
  for (long s = 0; s < ns; ++s) {
    const Record& rec = records_[s];
    if (rec.face < 0) continue;
    ++active;
    const int node = slaves_[s];
    for (int d = 0; d < 3; ++d) f[3 * node + d] += rec.force[d];
    const Face& face = faces_[rec.face];
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) f[3 * face.node[k] + d] -= rec.w[k] * rec.force[d];
    // penetration of this contact, from the normal force
    const Vec3 a = at(x, face.node[0]), b = at(x, face.node[1]), c = at(x, face.node[2]);
    Vec3 n = (b - a).cross(c - a);
    n.normalize();
    deepest = std::max(deepest, -(at(x, node) - a).dot(n));
  }
  active_ = active;
  max_gap_ = deepest;
}

}  // namespace sphfdem
