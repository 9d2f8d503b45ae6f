#include "geometry/height_field.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "geometry/triangle_mesh.hpp"

namespace sphfdem {

bool terrain_below(const HeightField& f, double x, double y, TerrainPoint& out) {
  const double u = (x - f.x0) / f.dx, v = (y - f.y0) / f.dy;
  if (!(u >= 0.0 && v >= 0.0)) return false;  // also NaN
  long i = static_cast<long>(u), j = static_cast<long>(v);
  if (i >= f.nx - 1) {  // the east edge itself belongs to the last cell
    if (u > static_cast<double>(f.nx - 1)) return false;
    i = f.nx - 2;
  }
  if (j >= f.ny - 1) {
    if (v > static_cast<double>(f.ny - 1)) return false;
    j = f.ny - 2;
  }
  if (i < 0 || j < 0) return false;  // a single row or column has no cells
  const double s = u - static_cast<double>(i), t = v - static_cast<double>(j);
  const double z00 = f.height_at_node(i, j), z10 = f.height_at_node(i + 1, j);
  const double z01 = f.height_at_node(i, j + 1), z11 = f.height_at_node(i + 1, j + 1);
  if (!(std::isfinite(z00) && std::isfinite(z10) && std::isfinite(z01) && std::isfinite(z11))) return false;
  out.z = (1.0 - t) * ((1.0 - s) * z00 + s * z10) + t * ((1.0 - s) * z01 + s * z11);
  const double dzdx = ((1.0 - t) * (z10 - z00) + t * (z11 - z01)) / f.dx;
  const double dzdy = ((1.0 - s) * (z01 - z00) + s * (z11 - z10)) / f.dy;
  out.normal = Vec3(-dzdx, -dzdy, 1.0).normalized();
  return true;
}

double steepest_penalty_factor(const HeightField& f) {
  double worst = 1.0;
  for (long j = 0; j + 1 < f.ny; ++j)
    for (long i = 0; i + 1 < f.nx; ++i) {
      const double z00 = f.height_at_node(i, j), z10 = f.height_at_node(i + 1, j);
      const double z01 = f.height_at_node(i, j + 1), z11 = f.height_at_node(i + 1, j + 1);
      if (!(std::isfinite(z00) && std::isfinite(z10) && std::isfinite(z01) && std::isfinite(z11))) continue;
      const double gx[2] = {(z10 - z00) / f.dx, (z11 - z01) / f.dx}, gy[2] = {(z01 - z00) / f.dy, (z11 - z10) / f.dy};
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) worst = std::max(worst, 1.0 + gx[b] * gx[b] + gy[a] * gy[a]);
    }
  return worst;
}

void check_height_field(const HeightField& f, const std::string& what) {
  SPHFDEM_REQUIRE(input, f.dx > 0.0 && f.dy > 0.0 && std::isfinite(f.dx) && std::isfinite(f.dy),
                  what << "cell size " << f.dx << " x " << f.dy << " m; allowed: > 0");
  SPHFDEM_REQUIRE(input, f.nx >= 2 && f.ny >= 2,
                  what << f.nx << " x " << f.ny << " cells; allowed: at least 2 x 2 (one cell between centres)");
  SPHFDEM_REQUIRE(input, f.z.size() == static_cast<std::size_t>(f.nx * f.ny), what << "height count does not match the grid");
  bool any = false;
  for (double h : f.z) any = any || std::isfinite(h);
  SPHFDEM_REQUIRE(input, any, what << "every cell is nodata");
}

TriangleMesh height_field_mesh(const HeightField& f) {
  TriangleMesh m;
  std::vector<int> index(f.z.size(), -1);
  for (long j = 0; j < f.ny; ++j)
    for (long i = 0; i < f.nx; ++i) {
      const double h = f.height_at_node(i, j);
      if (!std::isfinite(h)) continue;
      index[static_cast<std::size_t>(j * f.nx + i)] = static_cast<int>(m.vertices.size());
      m.vertices.emplace_back(f.x0 + static_cast<double>(i) * f.dx, f.y0 + static_cast<double>(j) * f.dy, h);
    }
  for (long j = 0; j + 1 < f.ny; ++j)
    for (long i = 0; i + 1 < f.nx; ++i) {
      const int a = index[static_cast<std::size_t>(j * f.nx + i)], b = index[static_cast<std::size_t>(j * f.nx + i + 1)];
      const int c = index[static_cast<std::size_t>((j + 1) * f.nx + i + 1)], d = index[static_cast<std::size_t>((j + 1) * f.nx + i)];
      if (a < 0 || b < 0 || c < 0 || d < 0) continue;
      m.triangles.push_back({a, b, c});  // counter-clockwise seen from above: normal up
      m.triangles.push_back({a, c, d});
    }
  return m;
}

}  // namespace sphfdem
