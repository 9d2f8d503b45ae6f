// Fuzz harness of the Gmsh reader (solver/geometry/gmsh_reader.cpp, MSH 4.1 ASCII). The reader
// ends with check_block_mesh (positive tetrahedra, interfaces on two blocks), so a mesh it
// returns is one the FDEM system can take; the harness checks what that does not cover.
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "geometry/gmsh_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sphfdem;
  static fuzz::InputFile file(".msh");
  const auto& path = file.write(data, size);
  fuzz::expect_input_errors_only([&] {
    const BlockMesh m = read_gmsh_blocks(path);
    fuzz::check(m.blocks >= 1 && !m.tetrahedra.empty(), "a mesh has blocks and tetrahedra");
    for (const auto& x : m.nodes) fuzz::check(x.allFinite(), "finite nodes");
    for (int b : m.tet_block) fuzz::check(b >= 0 && b < m.blocks, "block ids in [0, blocks)");
    fuzz::check(std::isfinite(m.box_volume) && m.box_volume > 0.0, "a finite, positive volume");
  });
  return 0;
}
