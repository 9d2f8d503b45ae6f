#pragma once
// A terrain as a height field z(x, y) on a regular grid, the form a DEM raster comes in: nodes
// at the cell centres of the raster, bilinear between them. Contact with it costs O(1) per
// particle (the cell below the particle, no search over triangles), which is what a 1 km^2
// basin at 5 m (~9e4 triangles as a mesh) needs at field scale. Nodata nodes leave holes: a
// point over a cell with a nodata corner is off the terrain.
#include <cstddef>
#include <string>
#include <vector>

#include "core/types.hpp"
#include "geometry/triangle_mesh.hpp"

namespace sphfdem {

struct HeightField {
  double x0 = 0.0, y0 = 0.0;   // the south-west node (a cell centre) [m]
  double dx = 0.0, dy = 0.0;   // node spacing along x (east) and y (north) [m]
  long nx = 0, ny = 0;         // nodes along x and y
  std::vector<double> z;       // nx * ny heights [m], row j = y0 + j dy first; NaN: nodata

  double height_at_node(long i, long j) const { return z[static_cast<std::size_t>(j * nx + i)]; }
  double x_max() const { return x0 + static_cast<double>(nx - 1) * dx; }
  double y_max() const { return y0 + static_cast<double>(ny - 1) * dy; }
};

// The bilinear surface over the cell below a point.
struct TerrainPoint {
  double z = 0.0;             // height [m]
  Vec3 normal = Vec3::UnitZ();  // upward unit normal of the surface, (-dz/dx, -dz/dy, 1) normalised
  // (-dz/dx, -dz/dy, 1) = normal / normal.z is the gradient of the vertical gap z_p - z(x, y)
};

// z and the normal below (x, y); false off the grid or over a cell with a nodata corner.
bool terrain_below(const HeightField& f, double x, double y, TerrainPoint& out);

// The largest 1 + |grad z|^2 of the bilinear surface over its cells (at a corner of a cell):
// the vertical-gap penalty k (t - g) / n_z stiffens along the normal by this factor.
double steepest_penalty_factor(const HeightField& f);

// Checks spacing, sizes and that some node has data; throws Error(input) with `what` first.
void check_height_field(const HeightField& f, const std::string& what);

// Two triangles per cell whose four corners have data, normals up (for snapshots and for the
// STL-against-height-field checks).
TriangleMesh height_field_mesh(const HeightField& f);

}  // namespace sphfdem
