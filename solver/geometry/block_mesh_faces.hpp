#pragma once
// Internal to the block-mesh builders: finding the interfaces between blocks by matching
// coincident block faces. Builders must give shared corners identical coordinates (bits).
#include <array>

#include "geometry/block_mesh.hpp"

namespace sphfdem::detail {

using FaceKey = std::array<double, 9>;
FaceKey face_key(const Vec3& a, const Vec3& b, const Vec3& c);

// Fills mesh.interfaces, interface_blocks and outer_faces from nodes, blocks and tetrahedra.
void find_interfaces(BlockMesh& mesh);

}  // namespace sphfdem::detail
