#pragma once
// Voronoi rock blocks for an FDEM structure (the paper's check dam, Section 4.2.2): seeded
// random points in a box, optional Lloyd relaxation, each point's Voronoi cell clipped to the
// box is one block. The cells come from CGAL's 3D Delaunay triangulation of the points and
// their mirror images across the six box faces, which makes the box faces exact cell faces
// (a point inside the box is never nearer a mirror image than the image's original). A face
// between two cells is the ring of circumcentres around their Delaunay edge; it is computed
// once and used by both cells, so the two sides of every interface carry identical triangles.
// Each cell is meshed into tetrahedra joining its centre to the triangles of its faces; each face
// is cut either as a fan about its corner average or as a triangulation of its corner polygon,
// whichever has the larger smallest tetrahedron altitude on both sides (the altitude sets a
// tetrahedron's critical step; the fan alone left needles on thin faces).
// CGAL stays in this one translation unit: it is slow to compile.
#include <array>

#include "core/types.hpp"
#include "geometry/block_mesh.hpp"

namespace sphfdem {

struct VoronoiBlockParams {
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  // the box [m]
  double block_size = 0.0;  // target block size: one seed per block_size^3 [m]
  long seed = 1;            // GSL mt19937 seed
  int lloyd_iterations = 10;
  // Corners of a cell closer than this fraction of block_size are merged, so that short
  // Voronoi edges do not leave needle tetrahedra that would dictate a tiny time step; no edge
  // of the mesh is then shorter than this distance (save between corners on two different box
  // faces, which are never merged, so that the box stays filled).
  double merge_fraction = 0.1;
  // A face keeps the fan about its centre (the finer cut: one node more, which keeps the blocks'
  // bending stiffness near that of a finer mesh) unless the fan's worst tetrahedron altitude is
  // below this fraction of block_size and a polygon triangulation does better.
  double fan_altitude = 0.08;
};

BlockMesh voronoi_blocks(const VoronoiBlockParams& p);

}  // namespace sphfdem
