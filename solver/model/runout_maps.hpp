#pragma once
// Run-out maps on the terrain's own grid, the outputs a debris-flow hazard map is drawn from
// (the intensity maps of RAMMS or r.avaflow): the largest flow depth, speed and impact pressure
// rho v^2 at each DEM cell over the run, and the deposit's thickness at the end. Written as
// GeoTIFFs in the DEM's CRS (maps/*.tif), so that a GIS lays them over the input.
//
// The depth at a cell is the flow's volume above it over the cell's area: each particle's volume
// m / rho shared among the four nearest cell centres by its bilinear weights (cloud in cell),
// which keeps the volume exactly. A particle's speed and pressure go to its nearest cell.
// Updated after every step, serially in particle order (no thread-count dependence).
#include <filesystem>
#include <string>
#include <vector>

#include "geometry/height_field.hpp"
#include "model/series_observers.hpp"
#include "sph/sph_system.hpp"

namespace sphfdem {

class RunoutMaps final : public SeriesObserver {
 public:
  RunoutMaps(const SphSystem& sph, const HeightField& grid, std::string crs_wkt);
  void columns(std::vector<std::string>&) const override {}
  void values(const SeriesRow&, std::vector<double>&) override {}
  void after_step(double dt) override;
  // The maxima so far; the depth field is recomputed from the particles at every use.
  void save_state(StateArchive& archive, const std::string& prefix) const override;
  void restore_state(const StateArchive& archive, const std::string& prefix) override;
  // Writes maps/flow_depth_max.tif, speed_max.tif, impact_pressure_max.tif and
  // deposit_thickness.tif under out_dir (the deposit from the current state); returns their
  // record for run.json.
  nlohmann::json write(const std::filesystem::path& out_dir);

 private:
  // The current depth field (volume per cell area) into depth_.
  void deposit_depth();
  const SphSystem& sph_;
  HeightField grid_;  // geometry and heights (nodata cells stay nodata in the maps)
  std::string crs_wkt_;
  std::vector<double> depth_, depth_max_, speed_max_, pressure_max_;
  std::vector<std::size_t> touched_;  // cells depth_ holds a non-zero share in
};

}  // namespace sphfdem
