#pragma once
// Coulomb friction over one kick, the paper's Eq. 9 (Bao et al. 2023) with the static limit equal
// to the dynamic one: the tangential velocity relative to the surface is stopped if the kick's
// friction impulse can stop it (stick), otherwise reduced by it (slip). The one form of the
// penalty surfaces' friction (contact/particle_surface.cpp) and of the Coulomb walls of
// particles (sph/wall_friction.cpp).
#include "core/types.hpp"

namespace sphfdem {

// v_rel: the particle's velocity relative to the surface; normal: the surface's unit normal;
// stop: the tangential speed friction can take this kick, mu F_n dt / m [m/s]. Returns the
// change of velocity; *tangential (if given) receives the tangential part of v_rel.
inline Vec3 coulomb_kick(const Vec3& v_rel, const Vec3& normal, double stop, Vec3* tangential = nullptr) {
  const Vec3 vt = v_rel - v_rel.dot(normal) * normal;
  if (tangential) *tangential = vt;
  const double speed = vt.norm();
  if (!(speed > 0.0)) return Vec3::Zero();
  return speed <= stop ? Vec3(-vt) : Vec3(-stop / speed * vt);  // stick : slip
}

}  // namespace sphfdem
