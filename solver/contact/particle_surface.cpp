#include "contact/particle_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "contact/coulomb_friction.hpp"
#include "core/erase_flagged.hpp"
#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"

namespace sphfdem {

ParticleSurfaceContact::ParticleSurfaceContact(std::vector<ContactSurface> surfaces, double thickness)
    : surfaces_(std::move(surfaces)), thickness_(thickness) {
  SPHFDEM_VERIFY(thickness_ > 0.0, "contact thickness must be positive");
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  penalty_factor_.assign(surfaces_.size(), 1.0);
  for (std::size_t s = 0; s < surfaces_.size(); ++s) {
    if (surfaces_[s].height.nx > 0) {
      height_surfaces_.push_back(static_cast<int>(s));
      penalty_factor_[s] = steepest_penalty_factor(surfaces_[s].height);
      continue;
    }
    const TriangleMesh& m = surfaces_[s].mesh;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const auto& f = m.triangles[t];
      triangles_.push_back({m.vertices[f[0]], m.vertices[f[1]], m.vertices[f[2]], m.normal(t), static_cast<int>(s)});
      for (int k = 0; k < 3; ++k) lo = lo.cwiseMin(m.vertices[f[k]]), hi = hi.cwiseMax(m.vertices[f[k]]);
    }
  }
  SPHFDEM_REQUIRE(input, surfaces_.size() <= 15,
                  surfaces_.size() << " [[surface]] sections; allowed: at most 15 (merge meshes into one file)");
  if (triangles_.empty()) return;  // a deformable surface alone
  // A static grid over the surfaces, grown by the thickness; each triangle is binned into every
  // cell its (grown) bounding box overlaps, so a particle looks only in its own cell. Cells are
  // at least two thicknesses wide, and there are at most about 2e6 of them.
  const Vec3 extent = hi - lo + Vec3::Constant(2.0 * thickness_);
  const double cell = std::max(2.0 * thickness_, std::cbrt(extent.prod() / 2e6));
  std::array<long, 3> dims{};
  for (int d = 0; d < 3; ++d) dims[d] = std::max(1L, static_cast<long>(std::ceil(extent[d] / cell)));
  bins_.reset(lo - Vec3::Constant(thickness_), cell, dims);
  bins_.fill(triangles_.size(), thickness_, [&](std::size_t i, Vec3& tlo, Vec3& thi) {
    const Triangle& t = triangles_[i];
    tlo = t.a.cwiseMin(t.b).cwiseMin(t.c);
    thi = t.a.cwiseMax(t.b).cwiseMax(t.c);
    return true;
  });
}

void ParticleSurfaceContact::add_deformable(ContactSurface surface, std::vector<std::array<int, 3>> faces,
                                            std::size_t nodes) {
  SPHFDEM_VERIFY(deformable_ < 0, "one deformable surface only");
  surfaces_.push_back(std::move(surface));
  penalty_factor_.push_back(1.0);
  deformable_ = static_cast<int>(surfaces_.size()) - 1;
  node_velocity_.assign(3 * nodes, 0.0);
  node_stiffness_.assign(nodes, 0.0);
  set_deformable_faces(std::move(faces));
}

void ParticleSurfaceContact::set_deformable_faces(std::vector<std::array<int, 3>> faces) {
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k)
      SPHFDEM_VERIFY(f[k] >= 0 && static_cast<std::size_t>(f[k]) < node_stiffness_.size(), "face node out of range");
  faces_ = std::move(faces);
  moving_.assign(faces_.size(), Triangle{});
}

void ParticleSurfaceContact::update_deformable(const double* x, const double* v) {
  if (deformable_ < 0) return;
  std::copy(v, v + node_velocity_.size(), node_velocity_.begin());
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t t = 0; t < faces_.size(); ++t) {
    const auto& f = faces_[t];
    Triangle& tr = moving_[t];
    tr.a = Vec3(x[3 * f[0]], x[3 * f[0] + 1], x[3 * f[0] + 2]);
    tr.b = Vec3(x[3 * f[1]], x[3 * f[1] + 1], x[3 * f[1] + 2]);
    tr.c = Vec3(x[3 * f[2]], x[3 * f[2] + 1], x[3 * f[2] + 2]);
    const Vec3 n = (tr.b - tr.a).cross(tr.c - tr.a);
    const double len = n.norm();
    tr.n = len > 0.0 ? Vec3(n / len) : Vec3::UnitZ();
    tr.surface = deformable_;
    lo = lo.cwiseMin(tr.a).cwiseMin(tr.b).cwiseMin(tr.c);
    hi = hi.cwiseMax(tr.a).cwiseMax(tr.b).cwiseMax(tr.c);
  }
  if (faces_.empty()) return;
  // Rebuilt every step (the structure moves); cells as for the rigid grid, at most about 2e5.
  const Vec3 extent = hi - lo + Vec3::Constant(2.0 * thickness_);
  const double cell = std::max(2.0 * thickness_, std::cbrt(extent.prod() / 2e5));
  std::array<long, 3> dims{};
  for (int d = 0; d < 3; ++d) dims[d] = std::max(1L, static_cast<long>(std::ceil(extent[d] / cell)));
  moving_bins_.reset(lo - Vec3::Constant(thickness_), cell, dims);
  moving_bins_.fill(moving_.size(), thickness_, [&](std::size_t i, Vec3& tlo, Vec3& thi) {
    const Triangle& t = moving_[i];
    tlo = t.a.cwiseMin(t.b).cwiseMin(t.c);
    thi = t.a.cwiseMax(t.b).cwiseMax(t.c);
    return true;
  });
}

void ParticleSurfaceContact::normal_forces(std::size_t n, const double* x, const double* y, const double* z,
                                           const double* vx, const double* vy, const double* vz, const double* mass,
                                           double* ax, double* ay, double* az) {
  records_.resize(n);
  const long count = static_cast<long>(n);
  const bool rigid = !triangles_.empty(), moving = deformable_ >= 0 && !faces_.empty();
  double steepest = 1.0;  // the largest 1 / n_z^2 under a particle near a height field
#pragma omp parallel for schedule(static) reduction(max : steepest)
  for (long i = 0; i < count; ++i) {
    Record rec;  // friction forces are set by the kicks that follow
    const Vec3 p(x[i], y[i], z[i]);
    // Nearest point of each surface within the thickness (ties: the lower triangle index).
    double best[max_contacts], depth[max_contacts];
    Vec3 direction[max_contacts];
    int slot_of_surface[16];
    for (int k = 0; k < 16; ++k) slot_of_surface[k] = -1;
    auto scan = [&](const BoxBins& bins, const std::vector<Triangle>& tris, bool deformable) {
      const long c = bins.cell_of(p, false);
      if (c < 0) return;
      const auto [first, last] = bins.items(c);
      for (const int* q = first; q != last; ++q) {
        const Triangle& t = tris[*q];
        double w[3];
        closest_point_on_triangle(p, t.a, t.b, t.c, w);
        const Vec3 d = p - (w[0] * t.a + w[1] * t.b + w[2] * t.c);
        const double dist = d.norm();
        if (dist >= thickness_) continue;
        int slot = slot_of_surface[t.surface];
        if (slot < 0) {
          if (rec.count == max_contacts) continue;
          slot = rec.count++;
          slot_of_surface[t.surface] = slot;
          rec.surface[slot] = t.surface;
          best[slot] = INFINITY;
        }
        if (dist >= best[slot]) continue;
        best[slot] = dist;
        if (deformable) {
          rec.face[slot] = *q;
          for (int k = 0; k < 3; ++k) rec.weight[slot][k] = w[k];
        }
        const double side = d.dot(t.n);
        // In front, or on either side of a plate: pushed away from the nearest surface point.
        if (side >= 0.0 || (surfaces_[t.surface].two_sided && dist > 0.0)) {
          direction[slot] = dist > 0.0 ? Vec3(d / dist) : t.n;
          depth[slot] = thickness_ - dist;
        } else {  // behind the face (came through within a step): push back out along its normal
          direction[slot] = t.n;
          depth[slot] = thickness_ + dist;
        }
      }
    };
    if (rigid) scan(bins_, triangles_, false);
    if (moving) scan(moving_bins_, moving_, true);
    // Height fields: the penalty acts on the vertical gap g = z_p - z(x, y) to the bilinear
    // surface, with the potential k (t - g)^2 / 2 for g < t (t the thickness). Its force is
    // -grad of that potential, k (t - g) (-dz/dx, -dz/dy, 1) = k (t - g) / n_z along the surface's
    // normal n: conservative, so the penalty neither makes nor loses energy as the flow crosses
    // the cells of a curved terrain. (A tangent-plane distance (z_p - z) n_z jumps where n_z
    // jumps at a cell edge, threw particles off the G62 terrain at 150 m/s under the stiff
    // penalty; with a smoothed normal it stops jumping but is not a gradient, and the budget of
    // the G62 run lost 5.5-6 % of the work of gravity.) On a plane both are the same contact.
    double height_scale[max_contacts] = {1, 1, 1, 1};
    for (const int hs : height_surfaces_) {
      TerrainPoint below;
      if (!terrain_below(surfaces_[hs].height, p.x(), p.y(), below)) continue;
      const double gap = p.z() - below.z;
      // The penalty's stiffness along the normal, k / n_z^2, where a particle is or may be next
      // step (within two thicknesses): the stable step's share of the contact.
      if (std::fabs(gap) < 2.0 * thickness_) steepest = std::max(steepest, 1.0 / (below.normal.z() * below.normal.z()));
      // Within the thickness on either side, as for triangles: deeper is not a contact.
      if (!(std::fabs(gap) < thickness_) || rec.count == max_contacts) continue;
      const int slot = rec.count++;
      rec.surface[slot] = hs;
      direction[slot] = below.normal;
      depth[slot] = thickness_ - gap;  // also below the surface: pushed back out
      height_scale[slot] = 1.0 / below.normal.z();
    }
    const double inv_m = 1.0 / mass[i];
    for (int k = 0; k < rec.count; ++k) {
      rec.normal[k] = direction[k];
      rec.depth[k] = depth[k];
      rec.face_velocity[k].setZero();
      if (rec.face[k] >= 0) {
        const auto& f = faces_[rec.face[k]];
        for (int a = 0; a < 3; ++a)
          for (int d = 0; d < 3; ++d) rec.face_velocity[k][d] += rec.weight[k][a] * node_velocity_[3 * f[a] + d];
      }
      const ContactSurface& sf = surfaces_[rec.surface[k]];
      const double spring = sf.stiffness * depth[k] * height_scale[k];  // Eq. 8
      const Vec3 rel = Vec3(vx[i], vy[i], vz[i]) - rec.face_velocity[k];
      const double approach = -rel.dot(direction[k]);
      rec.fn[k] = spring;
      if (sf.damping > 0.0) {
        rec.fn[k] = std::max(0.0, spring + 2.0 * sf.damping * std::sqrt(sf.stiffness * mass[i]) * approach);
        rec.dashpot_power += (rec.fn[k] - spring) * approach;
      }
      rec.friction_force[k].setZero();
      ax[i] += rec.fn[k] * direction[k].x() * inv_m;
      ay[i] += rec.fn[k] * direction[k].y() * inv_m;
      az[i] += rec.fn[k] * direction[k].z() * inv_m;
    }
    records_[i] = rec;
  }
  active_penalty_factor_ = steepest;
}

void ParticleSurfaceContact::friction(std::size_t n, double dt, const double* mass, double* vx, double* vy,
                                      double* vz, const double* guided_until, double t) {
  const long count = static_cast<long>(std::min(n, records_.size()));
  work_.assign(static_cast<std::size_t>(count), 0.0);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < count; ++i) {
    Record& r = records_[i];
    if (guided_until && t < guided_until[i]) continue;
    for (int k = 0; k < r.count; ++k) {
      const double mu = surfaces_[r.surface[k]].friction;
      r.friction_force[k].setZero();
      if (!(mu > 0.0) || !(dt > 0.0)) continue;
      Vec3 vt;
      const Vec3 dv = coulomb_kick(Vec3(vx[i], vy[i], vz[i]) - r.face_velocity[k], r.normal[k],
                                   mu * r.fn[k] * dt / mass[i], &vt);
      if (dv.isZero(0.0)) continue;
      vx[i] += dv.x(), vy[i] += dv.y(), vz[i] += dv.z();
      r.friction_force[k] = mass[i] * dv / dt;
      work_[i] += 0.5 * mass[i] * (vt.squaredNorm() - (vt + dv).squaredNorm());
    }
  }
  frictional_work_ += pairwise_sum(work_);
  // The kick's friction impulse on each surface, m dv = F dt summed in particle order.
  friction_impulse_.resize(surfaces_.size(), Vec3::Zero());
  if (dt > 0.0) friction_time_ += dt;
  for (std::size_t s = 0; s < surfaces_.size(); ++s) {
    if (!(surfaces_[s].friction > 0.0) || !(dt > 0.0)) continue;
    for (auto& v : impulse_terms_) v.assign(static_cast<std::size_t>(count), 0.0);
    for (long i = 0; i < count; ++i) {
      if (guided_until && t < guided_until[i]) continue;  // skipped above: its record is not this kick's
      const Record& r = records_[i];
      for (int k = 0; k < r.count; ++k)
        if (r.surface[k] == static_cast<int>(s))
          for (int d = 0; d < 3; ++d) impulse_terms_[d][i] += dt * r.friction_force[k][d];
    }
    for (int d = 0; d < 3; ++d) friction_impulse_[s][d] += pairwise_sum(impulse_terms_[d]);
  }
}

void ParticleSurfaceContact::predict_friction(std::size_t n, double dt, const double* mass, double* vx, double* vy,
                                              double* vz, const double* guided_until, double t) const {
  if (!(dt > 0.0)) return;
  const long count = static_cast<long>(std::min(n, records_.size()));
#pragma omp parallel for schedule(static)
  for (long i = 0; i < count; ++i) {
    const Record& r = records_[i];
    if (guided_until && t < guided_until[i]) continue;
    for (int k = 0; k < r.count; ++k) {
      const double mu = surfaces_[r.surface[k]].friction;
      if (!(mu > 0.0)) continue;
      const Vec3 dv =
          coulomb_kick(Vec3(vx[i], vy[i], vz[i]) - r.face_velocity[k], r.normal[k], mu * r.fn[k] * dt / mass[i]);
      vx[i] += dv.x(), vy[i] += dv.y(), vz[i] += dv.z();
    }
  }
}

void ParticleSurfaceContact::save_state(StateArchive& a, const std::string& prefix) const {
  a.put_raw(prefix + "records", records_);
  a.put_real(prefix + "frictional_work", frictional_work_);
  a.put_raw(prefix + "friction_impulse", friction_impulse_);
  a.put_real(prefix + "friction_time", friction_time_);
  a.put_real(prefix + "active_penalty_factor", active_penalty_factor_);
  a.put_raw(prefix + "faces", faces_);
  a.put(prefix + "node_velocity", std::span<const double>(node_velocity_));
  a.put(prefix + "node_stiffness", std::span<const double>(node_stiffness_));
}

void ParticleSurfaceContact::restore_state(const StateArchive& a, const std::string& prefix) {
  a.raw_into(prefix + "records", records_);
  frictional_work_ = a.real(prefix + "frictional_work");
  a.raw_into(prefix + "friction_impulse", friction_impulse_);
  friction_time_ = a.real(prefix + "friction_time");
  active_penalty_factor_ = a.real(prefix + "active_penalty_factor");
  std::vector<std::array<int, 3>> faces;
  a.raw_into(prefix + "faces", faces);
  if (deformable_ >= 0) set_deformable_faces(std::move(faces));
  a.doubles_into(prefix + "node_velocity", node_velocity_);
  a.doubles_into(prefix + "node_stiffness", node_stiffness_);
}

void ParticleSurfaceContact::begin_step() {
  friction_impulse_.assign(surfaces_.size(), Vec3::Zero());
  friction_time_ = 0.0;
}

void ParticleSurfaceContact::remove_particles(const std::vector<char>& gone) { erase_flagged(records_, gone); }

void ParticleSurfaceContact::permute(const std::vector<std::uint32_t>& order, std::size_t fluid) {
  if (records_.empty()) return;
  std::vector<Record> next(records_.size());
  for (std::size_t i = 0; i < fluid && i < records_.size(); ++i)
    next[i] = order[i] < records_.size() ? records_[order[i]] : Record{};
  records_.swap(next);
}

Vec3 ParticleSurfaceContact::surface_normal_force(std::size_t s) const {
  // Asked for every surface after every step (the impulse columns): reused buffers, no allocation.
  auto& f = force_terms_;
  for (auto& v : f) v.assign(records_.size(), 0.0);
  for (std::size_t i = 0; i < records_.size(); ++i) {
    const Record& r = records_[i];
    for (int k = 0; k < r.count; ++k) {
      if (r.surface[k] != static_cast<int>(s)) continue;
      for (int d = 0; d < 3; ++d) f[d][i] = -r.fn[k] * r.normal[k][d];  // the particle pushes the surface back
    }
  }
  return Vec3(pairwise_sum(f[0]), pairwise_sum(f[1]), pairwise_sum(f[2]));
}

Vec3 ParticleSurfaceContact::surface_friction_impulse(std::size_t s) const {
  return s < friction_impulse_.size() ? Vec3(-friction_impulse_[s]) : Vec3(Vec3::Zero());
}

Vec3 ParticleSurfaceContact::surface_force(std::size_t s) const {
  Vec3 total = surface_normal_force(s);
  if (friction_time_ > 0.0 && s < friction_impulse_.size()) total -= friction_impulse_[s] / friction_time_;
  return total;
}

double ParticleSurfaceContact::add_node_reactions(double* f, const double* inverse_mass) {
  if (deformable_ < 0) return 0.0;
  std::fill(node_stiffness_.begin(), node_stiffness_.end(), 0.0);
  const double k_p = surfaces_[deformable_].stiffness;
  // Serial, in particle order: the order of the sums is fixed whatever the thread count.
  for (const Record& r : records_) {
    for (int k = 0; k < r.count; ++k) {
      if (r.face[k] < 0) continue;
      const Vec3 on_particle = r.fn[k] * r.normal[k] + r.friction_force[k];
      const auto& face = faces_[r.face[k]];
      for (int a = 0; a < 3; ++a) {
        const double w = r.weight[k][a];
        for (int d = 0; d < 3; ++d) f[3 * face[a] + d] -= w * on_particle[d];
        node_stiffness_[face[a]] += w * k_p;
      }
    }
  }
  double ratio = 0.0;
  for (std::size_t i = 0; i < node_stiffness_.size(); ++i)
    ratio = std::max(ratio, node_stiffness_[i] * inverse_mass[3 * i]);
  return ratio;
}

double ParticleSurfaceContact::spring_energy() const {
  std::vector<double>& e = scratch_;  // reused: the budget asks every step
  e.assign(records_.size(), 0.0);
  for (std::size_t i = 0; i < records_.size(); ++i) {
    const Record& r = records_[i];
    for (int k = 0; k < r.count; ++k) e[i] += 0.5 * surfaces_[r.surface[k]].stiffness * r.depth[k] * r.depth[k];
  }
  return pairwise_sum(e);
}

double ParticleSurfaceContact::dashpot_power() const {
  std::vector<double>& e = scratch_;
  e.resize(records_.size());
  for (std::size_t i = 0; i < records_.size(); ++i) e[i] = records_[i].dashpot_power;
  return pairwise_sum(e);
}

long ParticleSurfaceContact::contacts() const {
  long c = 0;
  for (const auto& r : records_) c += r.count > 0 ? 1 : 0;
  return c;
}

double ParticleSurfaceContact::max_stiffness_over(double mass) const {
  // A height field's vertical-gap penalty is stiffer along the normal by 1 + |grad z|^2 = 1 / n_z^2:
  // by the steepest cell under a particle near it at the last rates (a DEM's steepest cell, a
  // cliff of 80 degrees in the Colima DEM, may lie far from the flow), never more than the
  // terrain's steepest.
  double k = 0.0;
  for (std::size_t s = 0; s < surfaces_.size(); ++s) {
    const double factor = surfaces_[s].height.nx > 0 ? std::min(penalty_factor_[s], active_penalty_factor_) : 1.0;
    k = std::max(k, surfaces_[s].stiffness * factor);
  }
  return k / mass;
}

}  // namespace sphfdem
