#pragma once
// The mesh of an FDEM structure (Bao et al. 2023, Fig. 6): rock blocks of 4-node tetrahedra,
// each block with its own nodes, and zero-thickness 6-node interface elements on the faces
// shared by two blocks. The two triangles of an interface element coincide in the reference
// configuration: nodes a0 a1 a2 on one block, b0 b1 b2 (in the same order) on the other,
// ordered so that (a1 - a0) x (a2 - a0) points from block a into block b.
#include <array>
#include <string>
#include <vector>

#include "core/types.hpp"

namespace sphfdem {

struct BlockMesh {
  std::vector<Vec3> nodes;                      // reference positions [m]
  std::vector<int> node_block;                  // block of each node
  std::vector<std::array<int, 4>> tetrahedra;   // positive volume: (x1-x0).((x2-x0)x(x3-x0)) > 0
  std::vector<int> tet_block;
  std::vector<std::array<int, 6>> interfaces;   // a0 a1 a2 b0 b1 b2
  std::vector<std::array<int, 2>> interface_blocks;  // (block a, block b)
  std::vector<std::array<int, 3>> outer_faces;  // boundary triangles, outward normal
  int blocks = 0;
  double box_volume = 0.0;                      // volume of the shape meshed, when known [m^3]
  std::string source;                           // how it was built, for the log
};

// Checks the invariants above (indices in range, positive volumes, coincident interface
// triangles with consistent orientation); throws Error(internal) naming the first violation.
void check_block_mesh(const BlockMesh& mesh);

// Worst aspect ratio over the tetrahedra: longest edge / (2 sqrt(6) inradius), 1 for a
// regular tetrahedron.
double worst_aspect_ratio(const BlockMesh& mesh);
double mesh_volume(const BlockMesh& mesh);  // sum of the tetrahedra's volumes [m^3]
double tetrahedron_aspect_ratio(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
double tetrahedron_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// A box split into n[0] x n[1] x n[2] cube blocks, each cube into 6 tetrahedra (Kuhn
// subdivision, so neighbouring cubes' faces carry the same triangles); interfaces between all
// neighbouring cubes. The simplest structure: for patch tests, stacked blocks and the single
// cohesive element.
// Two meshes side by side as one (blocks of b renumbered after a's); faces that coincide
// become interfaces, so blocks that touch are bonded and blocks apart are not.
BlockMesh merge_block_meshes(const BlockMesh& a, const BlockMesh& b);

BlockMesh box_blocks(const Vec3& lo, const Vec3& hi, const std::array<int, 3>& n);

}  // namespace sphfdem
