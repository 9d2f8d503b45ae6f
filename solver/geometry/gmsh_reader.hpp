#pragma once
// Reads an FDEM structure from a Gmsh mesh (MSH 4.1, ASCII; https://gmsh.info/doc/texinfo/
// gmsh.html#MSH-file-format): the 4-node tetrahedra of every volume entity, each physical
// volume one block. Nodes that Gmsh shares between two physical volumes are split, one copy per
// block, so the blocks' common faces become cohesive interfaces. Malformed input is an
// Error(input) naming the file, the line and what was expected.
#include <filesystem>

#include "geometry/block_mesh.hpp"

namespace sphfdem {

BlockMesh read_gmsh_blocks(const std::filesystem::path& file);

}  // namespace sphfdem
