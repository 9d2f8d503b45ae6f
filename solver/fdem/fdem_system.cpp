#include "fdem/fdem_system.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"

namespace sphfdem {

namespace {

// Below this many elements a loop runs on one thread (a parallel region costs more).
constexpr long parallel_threshold = 2048;

// Node -> (element * per + local) incidence in ascending element order: the fixed gather order.
void incidence(std::size_t nodes, const int* conn, std::size_t elements, int per, std::vector<int>& offset,
               std::vector<int>& entry) {
  offset.assign(nodes + 1, 0);
  for (std::size_t e = 0; e < elements; ++e)
    for (int k = 0; k < per; ++k) ++offset[conn[e * per + k] + 1];
  for (std::size_t i = 0; i < nodes; ++i) offset[i + 1] += offset[i];
  entry.assign(static_cast<std::size_t>(offset[nodes]), 0);
  std::vector<int> fill(offset.begin(), offset.end() - 1);
  for (std::size_t e = 0; e < elements; ++e)
    for (int k = 0; k < per; ++k) entry[fill[conn[e * per + k]]++] = static_cast<int>(e * per + k);
}

Vec3 node_position(const BlockMesh& m, std::span<const double> u, int n) {
  return m.nodes[n] + Vec3(u[3 * n], u[3 * n + 1], u[3 * n + 2]);
}

// An interface element's three node pairs in its current frame: the unit normal of the current
// mid-surface (zero for a crushed element: then all is shear), and per pair the normal opening
// (b - a).n and the shear vector, the rest of b - a.
struct PairSeparations {
  Vec3 normal = Vec3::Zero();
  double opening[3] = {0, 0, 0};
  Vec3 shear[3];
};

PairSeparations pair_separations(const BlockMesh& m, std::span<const double> u, const std::array<int, 6>& c) {
  Vec3 xa[3], xb[3], mid[3];
  for (int k = 0; k < 3; ++k) {
    xa[k] = node_position(m, u, c[k]);
    xb[k] = node_position(m, u, c[k + 3]);
    mid[k] = 0.5 * (xa[k] + xb[k]);
  }
  PairSeparations s;
  const Vec3 n = (mid[1] - mid[0]).cross(mid[2] - mid[0]);
  const double len = n.norm();
  s.normal = len > 0.0 ? Vec3(n / len) : Vec3::Zero();
  for (int k = 0; k < 3; ++k) {
    const Vec3 gap = xb[k] - xa[k];
    s.opening[k] = gap.dot(s.normal);
    s.shear[k] = gap - s.opening[k] * s.normal;
  }
  return s;
}

}  // namespace

FdemSystem::FdemSystem(BlockMesh mesh, FdemParams params) : mesh_(std::move(mesh)), p_(std::move(params)) {
  check_block_mesh(mesh_);
  const std::size_t nn = mesh_.nodes.size(), nt = mesh_.tetrahedra.size(), nc = mesh_.interfaces.size();
  SPHFDEM_VERIFY(p_.fixed_nodes.empty() || p_.fixed_nodes.size() == nn, "fixed_nodes has the wrong size");
  ref_.resize(nt);
  mass_.assign(nn, 0.0);
  for (std::size_t e = 0; e < nt; ++e) {
    const auto& t = mesh_.tetrahedra[e];
    ref_[e] = tet_reference(mesh_.nodes[t[0]], mesh_.nodes[t[1]], mesh_.nodes[t[2]], mesh_.nodes[t[3]]);
    for (int k = 0; k < 4; ++k) mass_[t[k]] += 0.25 * p_.rock.density * ref_[e].volume;  // lumped (row sum)
  }
  std::vector<double> element_step(nt, INFINITY);
#pragma omp parallel for schedule(static) if (nt >= 2048)
  for (long e = 0; e < static_cast<long>(nt); ++e) element_step[e] = tet_critical_step(ref_[e], p_.rock);
  for (double s : element_step) tet_step_ = std::min(tet_step_, s);
  inverse_mass_.assign(3 * nn, 0.0);
  for (std::size_t i = 0; i < nn; ++i) {
    SPHFDEM_VERIFY(mass_[i] > 0.0, "node " << i << " belongs to no tetrahedron");
    const bool fixed = !p_.fixed_nodes.empty() && p_.fixed_nodes[i];
    for (int d = 0; d < 3; ++d) inverse_mass_[3 * i + d] = fixed ? 0.0 : 1.0 / mass_[i];
  }
  area_.resize(nc);
  for (std::size_t e = 0; e < nc; ++e) {
    const auto& f = mesh_.interfaces[e];
    area_[e] = 0.5 * (mesh_.nodes[f[1]] - mesh_.nodes[f[0]]).cross(mesh_.nodes[f[2]] - mesh_.nodes[f[0]]).norm();
  }
  incidence(nn, mesh_.tetrahedra.empty() ? nullptr : mesh_.tetrahedra[0].data(), nt, 4, tet_offset_, tet_entry_);
  incidence(nn, mesh_.interfaces.empty() ? nullptr : mesh_.interfaces[0].data(), nc, 6, coh_offset_, coh_entry_);
  tet_force_.assign(12 * nt, 0.0);
  coh_force_.assign(18 * nc, 0.0);
  tet_inverted_.assign(nt, 0);
  if (p_.contact) {
    double mean_height = 0.0;
    for (const auto& r : ref_) mean_height += r.min_height;
    mean_height /= static_cast<double>(std::max<std::size_t>(1, nt));
    // The contact window: a tenth of the mean smallest altitude (not of the smallest one, which a
    // single sliver would make tiny for the whole mesh). Penetrations stay far below it.
    BlockContactParams cp;
    cp.normal_stiffness = p_.contact_stiffness > 0.0 ? p_.contact_stiffness : p_.rock.youngs_modulus / mean_height;
    cp.friction = p_.friction;
    cp.restitution = p_.restitution;
    cp.thickness = 0.1 * mean_height;
    contact_ = std::make_unique<BlockContact>(mesh_, cp);
  }
  reset_history();
  // Probe: the highest free node's vertical displacement.
  std::size_t top = 0;
  for (std::size_t i = 0; i < nn; ++i)
    if (mesh_.nodes[i].z() > mesh_.nodes[top].z()) top = i;
  probe_dof_ = 3 * top + 2;
}

void FdemSystem::reset_history() {
  const std::size_t nc = mesh_.interfaces.size();
  state_.assign(3 * nc, CohesiveState{});
  prev_normal_.assign(3 * nc, 0.0);
  prev_shear_sq_.assign(3 * nc, 0.0);
  state_trial_ = state_;
  normal_trial_ = prev_normal_;
  shear_sq_trial_ = prev_shear_sq_;
  removed_.assign(nc, 0);
  failed_trial_.assign(nc, 0);
  trial_ = false;
  health_.clear();
  if (contact_) {
    contact_ = std::make_unique<BlockContact>(mesh_, contact_->params());
    x_prev_.clear();
  }
}

void FdemSystem::save_state(StateArchive& a, const std::string& prefix) const {
  a.put_raw(prefix + "cohesive", state_);
  a.put_raw(prefix + "cohesive_trial", state_trial_);
  a.put(prefix + "prev_normal", std::span<const double>(prev_normal_));
  a.put(prefix + "prev_shear_sq", std::span<const double>(prev_shear_sq_));
  a.put(prefix + "normal_trial", std::span<const double>(normal_trial_));
  a.put(prefix + "shear_sq_trial", std::span<const double>(shear_sq_trial_));
  a.put_raw(prefix + "removed", removed_);
  a.put_raw(prefix + "failed_trial", failed_trial_);
  a.put(prefix + "x", std::span<const double>(x_));
  a.put(prefix + "x_prev", std::span<const double>(x_prev_));
  a.put_integer(prefix + "trial", trial_ ? 1 : 0);
  a.put_text(prefix + "health", health_);
  if (contact_) contact_->save_state(a, prefix + "contact.");
}

void FdemSystem::restore_state(const StateArchive& a, const std::string& prefix) {
  const std::size_t nc = mesh_.interfaces.size();
  a.raw_into(prefix + "cohesive", state_);
  a.raw_into(prefix + "cohesive_trial", state_trial_);
  a.raw_into(prefix + "removed", removed_);
  a.raw_into(prefix + "failed_trial", failed_trial_);
  SPHFDEM_REQUIRE(input, state_.size() == 3 * nc && state_trial_.size() == 3 * nc && removed_.size() == nc &&
                             failed_trial_.size() == nc,
                  a.source << ": a structure of " << removed_.size() << " interface elements; this scene builds " << nc);
  a.doubles_into(prefix + "prev_normal", prev_normal_);
  a.doubles_into(prefix + "prev_shear_sq", prev_shear_sq_);
  a.doubles_into(prefix + "normal_trial", normal_trial_);
  a.doubles_into(prefix + "shear_sq_trial", shear_sq_trial_);
  a.doubles_into(prefix + "x", x_, true);
  a.doubles_into(prefix + "x_prev", x_prev_, true);
  trial_ = a.integer(prefix + "trial") != 0;
  health_ = a.text(prefix + "health");
  SPHFDEM_REQUIRE(input, (contact_ != nullptr) == a.has(prefix + "contact.history"),
                  a.source << ": the checkpoint's structure " << (contact_ ? "has no" : "has") << " block contact");
  if (contact_) {
    // A fresh contact with the failed interfaces' faces and bonds released (release_interface
    // commutes, so their order does not matter), then its friction history.
    contact_ = std::make_unique<BlockContact>(mesh_, contact_->params());
    for (std::size_t e = 0; e < nc; ++e)
      if (removed_[e]) contact_->release_interface(e);
    contact_->restore_state(a, prefix + "contact.");
  }
}

std::string FdemSystem::dof_name(std::size_t dof) const {
  const std::size_t n = dof / 3;
  static const char axis[] = {'x', 'y', 'z'};
  char b[160];
  std::snprintf(b, sizeof b, "node %zu (block %d, at %.4g %.4g %.4g m), %c", n, mesh_.node_block[n],
                mesh_.nodes[n].x(), mesh_.nodes[n].y(), mesh_.nodes[n].z(), axis[dof % 3]);
  return b;
}

void FdemSystem::forces(std::span<const double> u, std::span<double> f) {
  const long nt = static_cast<long>(mesh_.tetrahedra.size());
  const long nc = static_cast<long>(mesh_.interfaces.size());
  const long nn = static_cast<long>(mesh_.nodes.size());
  const CohesiveProperties& coh = p_.cohesive;
  long first_inverted = -1;
#pragma omp parallel if (nt + nc >= parallel_threshold)
  {
    // 1. Elastic forces per tetrahedron.
#pragma omp for schedule(static)
    for (long e = 0; e < nt; ++e) {
      const auto& t = mesh_.tetrahedra[e];
      Vec3 x[4];
      for (int k = 0; k < 4; ++k) x[k] = node_position(mesh_, u, t[k]);
      TetResponse r;
      tet_response(ref_[e], p_.rock, x, r);
      tet_inverted_[e] = r.inverted ? 1 : 0;
      double* out = &tet_force_[12 * e];
      for (int k = 0; k < 4; ++k)
        for (int d = 0; d < 3; ++d) out[3 * k + d] = r.force[k][d];
    }
    // 2. Cohesive forces per interface element, nodal (Newton-Cotes) integration: one point per
    //    node pair, weight A/3. Nodal integration keeps the traction of each node pair its own,
    //    which avoids the oscillations Gauss points give in stiff interfaces (Schellekens & de
    //    Borst 1993). The normal is that of the current mid-surface.
#pragma omp for schedule(static)
    for (long e = 0; e < nc; ++e) {
      double* out = &coh_force_[18 * e];
      failed_trial_[e] = 0;
      if (removed_[e]) {
        std::fill(out, out + 18, 0.0);
        continue;
      }
      const PairSeparations sep = pair_separations(mesh_, u, mesh_.interfaces[e]);
      const Vec3& n = sep.normal;
      const double w = area_[e] / 3.0;
      bool all_failed = true;
      for (int k = 0; k < 3; ++k) {
        const std::size_t q = 3 * static_cast<std::size_t>(e) + k;
        const double dn = sep.opening[k];
        const Vec3& ds = sep.shear[k];
        const double ds2 = ds.squaredNorm();
        state_trial_[q] = state_[q];
        const CohesiveTraction t = update_cohesive(coh, state_trial_[q], dn, ds, prev_normal_[q], prev_shear_sq_[q]);
        normal_trial_[q] = dn;
        shear_sq_trial_[q] = ds2;
        if (state_trial_[q].damage < 1.0) all_failed = false;
        const Vec3 traction = t.normal * n + t.shear;
        for (int d = 0; d < 3; ++d) {
          out[3 * k + d] = w * traction[d];         // on the a side: pulled towards b
          out[9 + 3 * k + d] = -w * traction[d];    // on the b side: pulled towards a
        }
      }
      if (all_failed) failed_trial_[e] = 1;  // removed at the commit; this step's forces are those at D = 1
    }
    // 3. Gather per node in a fixed order, plus gravity.
#pragma omp for schedule(static)
    for (long i = 0; i < nn; ++i) {
      double s[3] = {0.0, 0.0, 0.0};
      for (int j = tet_offset_[i]; j < tet_offset_[i + 1]; ++j) {
        const double* src = &tet_force_[3 * static_cast<std::size_t>(tet_entry_[j])];
        s[0] += src[0];
        s[1] += src[1];
        s[2] += src[2];
      }
      for (int j = coh_offset_[i]; j < coh_offset_[i + 1]; ++j) {
        const double* src = &coh_force_[3 * static_cast<std::size_t>(coh_entry_[j])];
        s[0] += src[0];
        s[1] += src[1];
        s[2] += src[2];
      }
      for (int d = 0; d < 3; ++d) f[3 * i + d] = s[d] + mass_[i] * p_.gravity[d];
    }
  }
  for (long e = 0; e < nt && first_inverted < 0; ++e)
    if (tet_inverted_[e]) first_inverted = e;
  // 4. Contact between free faces: the outer faces and those of removed interfaces.
  if (contact_) {
    x_.resize(3 * nn);
    for (long i = 0; i < nn; ++i)
      for (int d = 0; d < 3; ++d) x_[3 * i + d] = mesh_.nodes[i][d] + u[3 * i + d];
    contact_->add_forces(x_.data(), x_prev_.size() == x_.size() ? x_prev_.data() : x_.data(), f.data());
  }
  trial_ = true;
  if (first_inverted >= 0 && health_.empty()) {
    const auto& t = mesh_.tetrahedra[first_inverted];
    const Vec3 x0 = node_position(mesh_, u, t[0]);
    char b[256];
    std::snprintf(b, sizeof b, "tetrahedron %ld (block %d) inverted (det F <= 0) near %.6g %.6g %.6g m",
                  first_inverted, mesh_.tet_block[first_inverted], x0.x(), x0.y(), x0.z());
    health_ = b;
  }
}

void FdemSystem::commit_history() {
  if (!trial_) return;
  trial_ = false;
  // Removed elements kept their committed state through the evaluation: copy, not swap, for them.
  const std::size_t nc = mesh_.interfaces.size();
  for (std::size_t e = 0; e < nc; ++e) {
    if (removed_[e]) continue;
    for (std::size_t q = 3 * e; q < 3 * e + 3; ++q) {
      state_[q] = state_trial_[q];
      prev_normal_[q] = normal_trial_[q];
      prev_shear_sq_[q] = shear_sq_trial_[q];
    }
    if (failed_trial_[e]) {
      removed_[e] = 1;
      if (contact_) contact_->release_interface(e);
    }
  }
  if (contact_) {
    contact_->commit_history();
    x_prev_.swap(x_);
  }
}

std::vector<std::array<int, 3>> FdemSystem::free_faces() const {
  std::vector<std::array<int, 3>> faces = mesh_.outer_faces;
  for (std::size_t e = 0; e < mesh_.interfaces.size(); ++e) {
    if (!removed_[e]) continue;
    const auto& c = mesh_.interfaces[e];
    faces.push_back({c[0], c[1], c[2]});  // (a1 - a0) x (a2 - a0) points out of block a
    faces.push_back({c[3], c[5], c[4]});  // reversed: out of block b
  }
  return faces;
}

long FdemSystem::removed_interfaces() const {
  long n = 0;
  for (char r : removed_) n += r ? 1 : 0;
  return n;
}

double FdemSystem::eq32_step() const {
  double dt = INFINITY;
  const double c = std::sqrt(p_.rock.p_wave_modulus() / p_.rock.density);
  for (const auto& r : ref_) dt = std::min(dt, r.min_height / c);
  return dt;
}

double FdemSystem::cohesive_step() const {
  // Each node pair of an interface element is a spring K A/3 (nodal integration). A node can
  // sit in pairs with several partners (block corners), on either side. Gershgorin's bound on
  // M^-1/2 K M^-1/2, row i: sum over its springs of k (1/m_i + 1/sqrt(m_i m_j)), bounds
  // omega_max^2 of the springs from above; for one pair of equal masses it is exact.
  std::vector<double> row(mesh_.nodes.size(), 0.0);
  for (std::size_t e = 0; e < mesh_.interfaces.size(); ++e) {
    const double k = p_.cohesive.stiffness * area_[e] / 3.0;
    for (int q = 0; q < 3; ++q) {
      const int a = mesh_.interfaces[e][q], b = mesh_.interfaces[e][q + 3];
      const double ia = inverse_mass_[3 * a], ib = inverse_mass_[3 * b], cross = std::sqrt(ia * ib);
      row[a] += k * (ia + cross);
      row[b] += k * (ib + cross);
    }
  }
  double worst = 0.0;
  for (double r : row) worst = std::max(worst, r);
  return worst > 0.0 ? 2.0 / std::sqrt(worst) : INFINITY;
}

double FdemSystem::contact_step() const {
  if (!contact_) return INFINITY;
  const double w2 = contact_->max_stiffness_over_mass(mass_);
  return w2 > 0.0 ? 2.0 / std::sqrt(w2) : INFINITY;
}

double FdemSystem::stable_step() const {
  const double t = tetrahedra_step(), c = cohesive_step(), k = contact_step();
  double inv2 = 1.0 / (t * t);
  if (std::isfinite(c)) inv2 += 1.0 / (c * c);
  if (std::isfinite(k)) inv2 += 1.0 / (k * k);
  return 1.0 / std::sqrt(inv2);
}

double FdemSystem::strain_energy(std::span<const double> u) const {
  std::vector<double> e(mesh_.tetrahedra.size() + mesh_.interfaces.size(), 0.0);
  for (std::size_t i = 0; i < mesh_.tetrahedra.size(); ++i) {
    const auto& t = mesh_.tetrahedra[i];
    Vec3 x[4];
    for (int k = 0; k < 4; ++k) x[k] = node_position(mesh_, u, t[k]);
    TetResponse r;
    tet_response(ref_[i], p_.rock, x, r);
    e[i] = r.energy;
  }
  for (std::size_t c = 0; c < mesh_.interfaces.size(); ++c) {
    if (removed_[c]) continue;
    const PairSeparations sep = pair_separations(mesh_, u, mesh_.interfaces[c]);
    double s = 0.0;
    for (int k = 0; k < 3; ++k)
      s += cohesive_elastic_energy(p_.cohesive, state_[3 * c + k], sep.opening[k], sep.shear[k].squaredNorm());
    e[mesh_.tetrahedra.size() + c] = s * area_[c] / 3.0;
  }
  return pairwise_sum(e);
}

double FdemSystem::gravity_energy(std::span<const double> u) const {
  std::vector<double> e(mesh_.nodes.size());
  for (std::size_t i = 0; i < e.size(); ++i)
    e[i] = -mass_[i] * (p_.gravity.x() * u[3 * i] + p_.gravity.y() * u[3 * i + 1] + p_.gravity.z() * u[3 * i + 2]);
  return pairwise_sum(e);
}

double FdemSystem::element_damage(std::size_t e) const {
  return (state_[3 * e].damage + state_[3 * e + 1].damage + state_[3 * e + 2].damage) / 3.0;
}

double FdemSystem::element_mode_mix(std::size_t e) const {
  double total = 0.0, normal = 0.0;
  for (int k = 0; k < 3; ++k) {
    total += state_[3 * e + k].dissipated();
    normal += state_[3 * e + k].dissipated_normal;
  }
  if (!(total > 0.0)) return -1.0;  // intact
  return 1.0 - normal / total;      // Eq. 33
}

DamageStatistics FdemSystem::damage_statistics() const {
  DamageStatistics s;
  const std::size_t nc = mesh_.interfaces.size();
  s.elements = static_cast<long>(nc);
  std::vector<double> area, energy, opening;
  long failed_opening = 0;
  for (std::size_t e = 0; e < nc; ++e) {
    const double d = element_damage(e);
    s.max_damage = std::max(s.max_damage, d);
    if (d > 0.0) ++s.damaged;
    double total = 0.0, normal = 0.0;
    for (int k = 0; k < 3; ++k) {
      total += state_[3 * e + k].dissipated();
      normal += state_[3 * e + k].dissipated_normal;
    }
    energy.push_back(total * area_[e] / 3.0);
    opening.push_back(normal * area_[e] / 3.0);
    if (removed_[e]) {
      ++s.failed;
      area.push_back(area_[e]);
      if (element_mode_mix(e) < 0.5) ++failed_opening;
    }
  }
  s.failed_area = pairwise_sum(area);
  s.fracture_energy = pairwise_sum(energy);
  s.opening_energy = pairwise_sum(opening);
  s.failed_opening_share = s.failed > 0 ? static_cast<double>(failed_opening) / static_cast<double>(s.failed) : 0.0;
  return s;
}

std::vector<std::string> FdemSystem::extra_series_columns() const {
  return {"gravity_potential [J]", "damaged_interfaces [1]", "failed_interfaces [1]", "failed_area [m^2]",
          "fracture_energy [J]", "opening_energy [J]", "failed_opening_share [1]", "max_damage [1]"};
}

std::vector<double> FdemSystem::extra_series_values(std::span<const double> u) const {
  const DamageStatistics s = damage_statistics();
  return {gravity_energy(u),     static_cast<double>(s.damaged), static_cast<double>(s.failed), s.failed_area,
          s.fracture_energy,     s.opening_energy,               s.failed_opening_share,       s.max_damage};
}

MeshFields FdemSystem::mesh_fields(std::span<const double> u, std::span<const double> v) const {
  MeshFields m;
  const std::size_t nn = mesh_.nodes.size(), nt = mesh_.tetrahedra.size();
  m.topology = "Tetrahedron";
  m.nodes_per_cell = 4;
  m.positions.resize(3 * nn);
  for (std::size_t i = 0; i < nn; ++i)
    for (int d = 0; d < 3; ++d) m.positions[3 * i + d] = mesh_.nodes[i][d] + u[3 * i + d];
  m.cells.resize(4 * nt);
  std::vector<double> vm(nt), sp(nt), block(nt);
  for (std::size_t e = 0; e < nt; ++e) {
    const auto& t = mesh_.tetrahedra[e];
    Vec3 x[4];
    for (int k = 0; k < 4; ++k) {
      m.cells[4 * e + k] = t[k];
      x[k] = node_position(mesh_, u, t[k]);
    }
    TetResponse r;
    tet_response(ref_[e], p_.rock, x, r, true);
    vm[e] = von_mises(r.stress);
    sp[e] = max_principal(r.stress);
    block[e] = mesh_.tet_block[e];
  }
  m.node_vectors.push_back({"displacement", std::vector<double>(u.begin(), u.end())});
  m.node_vectors.push_back({"velocity", std::vector<double>(v.begin(), v.end())});
  m.element_fields.push_back({"von_mises_stress", std::move(vm)});
  m.element_fields.push_back({"max_principal_stress", std::move(sp)});
  m.element_fields.push_back({"block", std::move(block)});
  return m;
}

std::vector<std::pair<std::string, MeshFields>> FdemSystem::extra_meshes(std::span<const double> u,
                                                                        std::span<const double>) const {
  // The interfaces as triangles on their mid-surface, with SDEG and MMIXDME per element.
  MeshFields m;
  const std::size_t nc = mesh_.interfaces.size();
  if (nc == 0) return {};
  m.topology = "Triangle";
  m.nodes_per_cell = 3;
  m.positions.resize(9 * nc);
  m.cells.resize(3 * nc);
  std::vector<double> sdeg(nc), mmix(nc), removed(nc);
  for (std::size_t e = 0; e < nc; ++e) {
    const auto& f = mesh_.interfaces[e];
    for (int k = 0; k < 3; ++k) {
      const Vec3 mid = 0.5 * (node_position(mesh_, u, f[k]) + node_position(mesh_, u, f[k + 3]));
      for (int d = 0; d < 3; ++d) m.positions[9 * e + 3 * k + d] = mid[d];
      m.cells[3 * e + k] = static_cast<long>(3 * e + k);
    }
    sdeg[e] = element_damage(e);
    mmix[e] = element_mode_mix(e);
    removed[e] = removed_[e] ? 1.0 : 0.0;
  }
  m.element_fields.push_back({"SDEG", std::move(sdeg)});
  m.element_fields.push_back({"MMIXDME", std::move(mmix)});
  m.element_fields.push_back({"removed", std::move(removed)});
  return {{"interfaces", std::move(m)}};
}

}  // namespace sphfdem
