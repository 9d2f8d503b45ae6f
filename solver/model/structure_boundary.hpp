#pragma once
// Boundary particles carried by a structure's tetrahedra: the walls of Adami, Hu & Adams 2012
// (J. Comput. Phys. 231:7057) made to move with FDEM blocks. A fluid particle next to a block's
// face then has a full kernel support, as it has next to a [[wall_box]]; with the penalty
// contact alone (the paper's Eq. 8-9) its support is cut there and the symmetric pressure term
// packs the first layers against the face (measured: hydrostatic_wall README).
//
// Each boundary particle sits at fixed barycentric coordinates of one tetrahedron: its position
// and velocity are those of the tetrahedron's nodes interpolated, and the flow's force on it
// goes back to the same nodes with the same weights (momentum is exchanged exactly).
#include <array>
#include <vector>

#include "core/types.hpp"
#include "geometry/block_mesh.hpp"

namespace sphfdem {

struct CarriedPoint {
  int tet = -1;
  std::array<double, 4> weight{};  // barycentric coordinates in the tetrahedron, sum 1
};

// Lattice sites origin + (i + 1/2) dp inside the mesh's tetrahedra and within `reach` of an
// outer face, in lattice order (z slowest). A site on a face shared by two tetrahedra goes to
// the first in index order.
std::vector<CarriedPoint> carried_boundary_points(const BlockMesh& mesh, double dp, const Vec3& origin, double reach);

// Positions of the points for node positions x (3 per node) [m].
std::vector<Vec3> carried_positions(const BlockMesh& mesh, const std::vector<CarriedPoint>& points, const double* x);

// State for SphSystem::move_carried_walls: position then velocity, 6 per point.
void carried_states(const BlockMesh& mesh, const std::vector<CarriedPoint>& points, const double* x, const double* v,
                    std::vector<double>& state);

// Adds the points' forces (3 per point) to the node forces f (3 per node), point by point in
// order: a fixed order, so the same on any thread count.
void add_carried_forces(const BlockMesh& mesh, const std::vector<CarriedPoint>& points, const std::vector<double>& force,
                        double* f);

}  // namespace sphfdem
