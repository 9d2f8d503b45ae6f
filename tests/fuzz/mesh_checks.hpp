#pragma once
// What a TriangleMesh from read_stl / read_obj promises its users (the surface contact takes it
// on trust): at least one triangle, every index a vertex, finite vertices, and a unit normal
// per triangle (TriangleMesh::normal).
#include <cmath>
#include <string>

#include "fuzz_support.hpp"
#include "geometry/triangle_mesh.hpp"

namespace sphfdem::fuzz {

inline void check_mesh(const TriangleMesh& m) {
  check(!m.triangles.empty(), "a mesh has triangles");
  const long n = static_cast<long>(m.vertices.size());
  for (const auto& v : m.vertices) check(v.allFinite(), "finite vertices");
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    for (int k : m.triangles[t]) check(k >= 0 && k < n, "triangle " + std::to_string(t) + " indexes a vertex");
    const double len = m.normal(t).norm();
    check(std::isfinite(len) && std::fabs(len - 1.0) < 1e-9,
          "triangle " + std::to_string(t) + " has a unit normal (|n| = " + std::to_string(len) + ")");
  }
  check(std::isfinite(m.area()), "a finite area");
}

}  // namespace sphfdem::fuzz
