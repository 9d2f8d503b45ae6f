#include "geometry/height_field.hpp"

#include <cmath>
#include <utility>
#include <string>

#include "core/error.hpp"
#include "geometry/triangle_mesh.hpp"

namespace sphfdem {

namespace {

// dz/dx and dz/dy at node (i, j): central differences, one-sided at the grid's edges and next
// to nodata, zero where the node has no neighbour with data along an axis.
std::pair<double, double> node_slope(const HeightField& f, long i, long j) {
  const double here = f.height_at_node(i, j);
  auto slope = [&](long di, long dj, double h) {
    const bool lo_ok = (di ? i - 1 >= 0 : j - 1 >= 0), hi_ok = (di ? i + 1 < f.nx : j + 1 < f.ny);
    const double lo = lo_ok ? f.height_at_node(i - di, j - dj) : NAN, hi = hi_ok ? f.height_at_node(i + di, j + dj) : NAN;
    const bool l = std::isfinite(lo), u = std::isfinite(hi);
    if (l && u) return (hi - lo) / (2.0 * h);
    if (u) return (hi - here) / h;
    if (l) return (here - lo) / h;
    return 0.0;
  };
  return {slope(1, 0, f.dx), slope(0, 1, f.dy)};
}

}  // namespace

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
  // The normal from the nodes' slopes (central differences), interpolated bilinearly: it is
  // continuous across the cells, where the bilinear surface's own normal jumps at every cell
  // edge. The contact's depth, (z_p - z) n_z below a stiff penalty, must not jump: a jump of
  // n_z from 0.87 to 0.95 at 1.2 m above a 5 m DEM moved the depth by 0.1 m in one step and
  // threw particles off the G62 terrain at 150 m/s. On a plane both normals are the plane's.
  Vec3 n = Vec3::Zero();
  const double w[4] = {(1.0 - s) * (1.0 - t), s * (1.0 - t), (1.0 - s) * t, s * t};
  const long ci[4] = {i, i + 1, i, i + 1}, cj[4] = {j, j, j + 1, j + 1};
  for (int k = 0; k < 4; ++k) {
    const auto [gx, gy] = node_slope(f, ci[k], cj[k]);
    n += w[k] * Vec3(-gx, -gy, 1.0);
  }
  out.normal = n.normalized();
  return true;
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
