#pragma once
// A stand-in for the G62 gully's terrain (Bao et al. 2023, Section 2.2 and Fig. 3, 10, 11), whose
// 5 m DEM is not public. Built from the paper's figures only; what the paper does not give is
// chosen once here, before any flow was run, and two of those choices (the valley floor's slope
// and the bends' radius) are varied as a sensitivity, never tuned to the fan. Every parameter and
// its source is in verification/g62_fan/README.md; `sphfdem g62-terrain --help` lists them.
//
// The shape: a thalweg that runs from the inflow point (s = 0) down a V-shaped gully of side
// slope 30° at a constant channel gradient, straight in its upper reach, through two bends of
// opposite hand in its middle and lower reaches, to the mouth at 4246 m; there it leaves a
// mountain front onto a broad valley that falls gently to a small river running across the
// gully's exit direction, with the far bank rising beyond the river.
#include <filesystem>
#include <string>
#include <vector>

#include "io/dem_raster.hpp"

namespace sphfdem::verification {

struct G62TerrainParams {
  // From the paper (Section 2.2).
  double gully_length = 1510.0;      // m, thalweg from the inflow point to the mouth
  double channel_gradient = 0.34;    // 1, printed "340%": only 340 per mille fits a 1.51 km gully
  double side_slope_deg = 30.0;      // deg, the V's flanks
  double mouth_elevation = 4246.0;   // m
  double cell = 5.0;                 // m, the paper's DEM resolution
  // Chosen where the paper is silent (README: why each value).
  double bend_angle_deg = 40.0;      // deg, each bend's turn
  double bend1_s = 900.0;            // m, thalweg distance of the first bend's centre (left turn); the
                                     // upper reach is straight up to its start ("straight and steep upstream")
  double bend2_s = 1250.0;           // m, of the second (right turn, back to the first heading)
  double bend_radius = 100.0;        // m; sensitivity: 200
  double valley_slope = 0.05;        // 1, valley floor from the mountain front to the river; sensitivity: 0.10
  double river_distance = 150.0;     // m, river centreline ahead of the mountain front
  double river_width = 20.0;         // m
  double river_depth = 2.0;          // m
  double river_gradient = 0.01;      // 1, along the river
  double far_bank_slope = 0.2;       // 1, beyond the river
  double upstream_extension = 100.0; // m of gully above the inflow point (inside the raster)
  double valley_half_length = 600.0; // m, valley along the river either side of the mouth
  double margin = 150.0;             // m of flank around the thalweg inside the raster
};

// The thalweg: points every metre from s = -upstream_extension to the mouth, with their
// distance s along it (s = 0 at the inflow point) and bed elevation.
struct Thalweg {
  std::vector<double> x, y, s, z;
  double exit_dx = 1.0, exit_dy = 0.0;  // unit heading at the mouth
  double inflow_dx = 1.0, inflow_dy = 0.0;
};
Thalweg g62_thalweg(const G62TerrainParams& p);

// The raster, in a local metric CRS (written with a LOCAL_CS WKT naming it a stand-in).
DemRaster g62_terrain(const G62TerrainParams& p);

// The parameters as "name = value  # unit, source" lines, for the README, run records and --help.
std::string describe(const G62TerrainParams& p);

}  // namespace sphfdem::verification
