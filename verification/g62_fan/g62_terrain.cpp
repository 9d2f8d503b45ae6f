#include "g62_fan/g62_terrain.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace sphfdem::verification {

namespace {
constexpr double pi = 3.14159265358979323846;
}

Thalweg g62_thalweg(const G62TerrainParams& p) {
  SPHFDEM_REQUIRE(input, p.gully_length > 0 && p.bend_radius > 0 && p.cell > 0 && p.channel_gradient > 0,
                  "g62 terrain: gully_length, bend_radius, cell and channel_gradient must be positive");
  const double turn = p.bend_angle_deg * pi / 180.0, arc = p.bend_radius * turn;
  SPHFDEM_REQUIRE(input,
                  p.bend1_s - 0.5 * arc > 0 && p.bend1_s + 0.5 * arc < p.bend2_s - 0.5 * arc &&
                      p.bend2_s + 0.5 * arc < p.gully_length,
                  "g62 terrain: the bends (arc " << arc << " m each at s = " << p.bend1_s << " and " << p.bend2_s
                                                 << " m) must lie apart and inside the gully");
  // Curvature +1/R (turning left) along the first bend's arc, -1/R along the second's: the
  // gully leaves in its first heading, shifted sideways.
  auto curvature = [&](double s) {
    if (std::fabs(s - p.bend1_s) < 0.5 * arc) return 1.0 / p.bend_radius;
    if (std::fabs(s - p.bend2_s) < 0.5 * arc) return -1.0 / p.bend_radius;
    return 0.0;
  };
  Thalweg t;
  const double ds = 1.0;
  const long n = static_cast<long>(std::llround((p.gully_length + p.upstream_extension) / ds));
  double x = -p.upstream_extension, y = 0.0, heading = 0.0;
  for (long k = 0; k <= n; ++k) {
    const double s = -p.upstream_extension + k * ds;
    t.x.push_back(x), t.y.push_back(y), t.s.push_back(s);
    t.z.push_back(p.mouth_elevation + p.channel_gradient * (p.gully_length - s));
    // Midpoint rule for the heading over the next metre.
    const double mid = heading + 0.5 * ds * curvature(s + 0.25 * ds);
    x += ds * std::cos(mid), y += ds * std::sin(mid);
    heading += ds * curvature(s + 0.5 * ds);
  }
  t.exit_dx = std::cos(heading), t.exit_dy = std::sin(heading);
  return t;
}

DemRaster g62_terrain(const G62TerrainParams& p) {
  const Thalweg t = g62_thalweg(p);
  const double slope = std::tan(p.side_slope_deg * pi / 180.0);
  const double mx = t.x.back(), my = t.y.back();
  const double ex = t.exit_dx, ey = t.exit_dy, lx = -ey, ly = ex;  // exit heading, its left
  const double far_edge = p.river_distance + 0.5 * p.river_width + p.margin;
  // The raster's extent: the thalweg with its flanks, and the valley ahead of the mouth.
  double x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  auto include = [&](double x, double y) {
    x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x), y_lo = std::min(y_lo, y), y_hi = std::max(y_hi, y);
  };
  for (std::size_t k = 0; k < t.x.size(); ++k)
    include(t.x[k] - p.margin, t.y[k] - p.margin), include(t.x[k] + p.margin, t.y[k] + p.margin);
  for (double a : {0.0, far_edge})
    for (double b : {-p.valley_half_length, p.valley_half_length}) include(mx + a * ex + b * lx, my + a * ey + b * ly);
  DemRaster r;
  r.dx = r.dy = p.cell;
  r.x0 = std::floor(x_lo / p.cell) * p.cell + 0.5 * p.cell;
  r.y0 = std::floor(y_lo / p.cell) * p.cell + 0.5 * p.cell;
  r.nx = static_cast<long>(std::ceil((x_hi - r.x0) / p.cell)) + 1;
  r.ny = static_cast<long>(std::ceil((y_hi - r.y0) / p.cell)) + 1;
  r.z.assign(static_cast<std::size_t>(r.nx * r.ny), 0.0);
  r.driver = "generated";
  r.crs_name = "G62 stand-in, local metres";
  r.crs_wkt =
      "LOCAL_CS[\"G62 stand-in (Bao et al. 2023), local metres\",LOCAL_DATUM[\"none\",32767],"
      "UNIT[\"metre\",1],AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH]]";
  // The gully at a point: the lower envelope of cones standing on the thalweg's bed,
  // z = min_k (z_k + c |p - t_k|). It is continuous (no cliffs where the nearest thalweg point
  // jumps between two reaches of a bend) and, on a straight reach of bed gradient g, its flanks
  // rise across the gully at sqrt(c^2 - g^2): c is chosen so that this is the paper's 30°.
  const double cone = std::sqrt(slope * slope + p.channel_gradient * p.channel_gradient);
  auto gully = [&](double x, double y) {
    double z = INFINITY;
    for (std::size_t k = 0; k < t.x.size(); ++k)
      z = std::min(z, t.z[k] + cone * std::hypot(x - t.x[k], y - t.y[k]));
    return z;
  };
  auto valley = [&](double a, double b) {  // a ahead of the mountain front, b to the exit's left
    double z = p.mouth_elevation - p.valley_slope * a - p.river_gradient * b;
    const double c = std::fabs(a - p.river_distance) / (0.5 * p.river_width);
    if (c < 1.0) z -= p.river_depth * (1.0 - c * c);  // a parabolic channel
    if (a > p.river_distance + 0.5 * p.river_width) z += p.far_bank_slope * (a - p.river_distance - 0.5 * p.river_width);
    return z;
  };
  for (long j = 0; j < r.ny; ++j) {
    for (long i = 0; i < r.nx; ++i) {
      const double x = r.x0 + i * p.cell, y = r.y0 + j * p.cell;
      const double a = (x - mx) * ex + (y - my) * ey, b = (x - mx) * lx + (y - my) * ly;
      // Behind the mountain front (a < 0) the massif rises from the valley floor at the flanks'
      // slope and the gully is cut into it (the lower of the two); ahead of it, the valley.
      const double z = a < 0.0 ? std::min(gully(x, y), valley(0.0, b) - a * slope) : valley(a, b);
      r.z[static_cast<std::size_t>(j * r.nx + i)] = z;
    }
  }
  r.raster_nx = r.nx, r.raster_ny = r.ny;
  return r;
}

std::string describe(const G62TerrainParams& p) {
  std::ostringstream os;
  os << "gully_length = " << p.gully_length << "  # m, paper Section 2.2\n"
     << "channel_gradient = " << p.channel_gradient << "  # 1, paper Section 2.2 (\"340%\" read as per mille)\n"
     << "side_slope_deg = " << p.side_slope_deg << "  # deg, paper Section 2.2\n"
     << "mouth_elevation = " << p.mouth_elevation << "  # m, paper Section 2.2\n"
     << "cell = " << p.cell << "  # m, paper Section 4.1 (5 m DEM)\n"
     << "bend_angle_deg = " << p.bend_angle_deg << "  # deg, chosen\n"
     << "bend1_s = " << p.bend1_s << "  # m, chosen (middle reach)\n"
     << "bend2_s = " << p.bend2_s << "  # m, chosen (lower reach)\n"
     << "bend_radius = " << p.bend_radius << "  # m, chosen; sensitivity 200\n"
     << "valley_slope = " << p.valley_slope << "  # 1, chosen; sensitivity 0.10\n"
     << "river_distance = " << p.river_distance << "  # m, chosen (the fan reaches the river: paper Fig. 3c)\n"
     << "river_width = " << p.river_width << "  # m, chosen\n"
     << "river_depth = " << p.river_depth << "  # m, chosen\n"
     << "river_gradient = " << p.river_gradient << "  # 1, chosen\n"
     << "far_bank_slope = " << p.far_bank_slope << "  # 1, chosen\n"
     << "upstream_extension = " << p.upstream_extension << "  # m, chosen\n"
     << "valley_half_length = " << p.valley_half_length << "  # m, chosen\n"
     << "margin = " << p.margin << "  # m, chosen\n";
  return os.str();
}

}  // namespace sphfdem::verification
