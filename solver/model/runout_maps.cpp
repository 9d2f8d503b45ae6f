#include "model/runout_maps.hpp"

#include <algorithm>
#include <cmath>

#include "io/dem_raster.hpp"

namespace sphfdem {

RunoutMaps::RunoutMaps(const SphSystem& sph, const HeightField& grid, std::string crs_wkt)
    : sph_(sph), grid_(grid), crs_wkt_(std::move(crs_wkt)) {
  const std::size_t n = grid_.z.size();
  depth_.assign(n, 0.0), depth_max_.assign(n, 0.0), speed_max_.assign(n, 0.0), pressure_max_.assign(n, 0.0);
}

void RunoutMaps::save_state(StateArchive& a, const std::string& prefix) const {
  a.put(prefix + "depth_max", std::span<const double>(depth_max_));
  a.put(prefix + "speed_max", std::span<const double>(speed_max_));
  a.put(prefix + "pressure_max", std::span<const double>(pressure_max_));
}

void RunoutMaps::restore_state(const StateArchive& a, const std::string& prefix) {
  a.doubles_into(prefix + "depth_max", depth_max_);
  a.doubles_into(prefix + "speed_max", speed_max_);
  a.doubles_into(prefix + "pressure_max", pressure_max_);
}

void RunoutMaps::deposit_depth() {
  // Clears only the cells the last call touched: the grid has 1e5 cells, the flow covers few.
  for (const std::size_t c : touched_) depth_[c] = 0.0;
  touched_.clear();
  const ParticleArrays& P = sph_.particles();
  const double area = grid_.dx * grid_.dy;
  auto add = [&](std::size_t c, double v) {
    if (depth_[c] == 0.0) touched_.push_back(c);
    depth_[c] += v;
  };
  for (std::size_t i = 0; i < P.fluid; ++i) {
    const double u = (P.x[i] - grid_.x0) / grid_.dx, v = (P.y[i] - grid_.y0) / grid_.dy;
    if (!(u >= 0.0 && v >= 0.0 && u <= grid_.nx - 1 && v <= grid_.ny - 1)) continue;
    const long a = std::min(static_cast<long>(u), grid_.nx - 2), b = std::min(static_cast<long>(v), grid_.ny - 2);
    const double s = u - a, t = v - b, volume = P.mass[i] / P.rho[i] / area;
    const std::size_t c = static_cast<std::size_t>(b * grid_.nx + a), n = static_cast<std::size_t>(grid_.nx);
    add(c, (1.0 - s) * (1.0 - t) * volume);
    add(c + 1, s * (1.0 - t) * volume);
    add(c + n, (1.0 - s) * t * volume);
    add(c + n + 1, s * t * volume);
  }
}

void RunoutMaps::after_step(double) {
  deposit_depth();
  for (const std::size_t c : touched_) depth_max_[c] = std::max(depth_max_[c], depth_[c]);
  const ParticleArrays& P = sph_.particles();
  for (std::size_t i = 0; i < P.fluid; ++i) {
    const long a = std::lround((P.x[i] - grid_.x0) / grid_.dx), b = std::lround((P.y[i] - grid_.y0) / grid_.dy);
    if (a < 0 || b < 0 || a >= grid_.nx || b >= grid_.ny) continue;
    const std::size_t c = static_cast<std::size_t>(b * grid_.nx + a);
    const double v2 = P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i] + P.vz[i] * P.vz[i];
    speed_max_[c] = std::max(speed_max_[c], std::sqrt(v2));
    pressure_max_[c] = std::max(pressure_max_[c], P.rho[i] * v2);
  }
}

nlohmann::json RunoutMaps::write(const std::filesystem::path& out_dir) {
  deposit_depth();
  DemRaster r;
  r.x0 = grid_.x0, r.y0 = grid_.y0, r.dx = grid_.dx, r.dy = grid_.dy, r.nx = grid_.nx, r.ny = grid_.ny;
  r.crs_wkt = crs_wkt_;
  nlohmann::json record = nlohmann::json::object();
  auto put = [&](const char* name, const std::vector<double>& field, const char* unit) {
    r.z = field;
    for (std::size_t c = 0; c < r.z.size(); ++c)
      if (!std::isfinite(grid_.z[c])) r.z[c] = NAN;  // off the terrain
    const std::filesystem::path file = out_dir / "maps" / (std::string(name) + ".tif");
    write_raster(file, r, "GTiff");
    double largest = 0.0;
    for (double v : r.z)
      if (std::isfinite(v)) largest = std::max(largest, v);
    record[name] = {{"file", "maps/" + std::string(name) + ".tif"}, {"unit", unit}, {"max", largest}};
  };
  put("flow_depth_max", depth_max_, "m");
  put("speed_max", speed_max_, "m/s");
  put("impact_pressure_max", pressure_max_, "Pa");
  put("deposit_thickness", depth_, "m");
  return record;
}

}  // namespace sphfdem
