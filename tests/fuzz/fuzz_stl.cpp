// Fuzz harness of the STL reader (solver/geometry/triangle_mesh.cpp), ASCII and binary: the
// reader picks binary when the size is 84 + 50 n with n the header's count, ASCII otherwise.
#include <cstdint>

#include "fuzz_support.hpp"
#include "mesh_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static sphfdem::fuzz::InputFile file(".stl");
  const auto& path = file.write(data, size);
  sphfdem::fuzz::expect_input_errors_only([&] { sphfdem::fuzz::check_mesh(sphfdem::read_surface(path)); });
  return 0;
}
