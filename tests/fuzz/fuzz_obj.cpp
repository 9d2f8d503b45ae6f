// Fuzz harness of the Wavefront OBJ reader (solver/geometry/triangle_mesh.cpp).
#include <cstdint>

#include "fuzz_support.hpp"
#include "mesh_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static sphfdem::fuzz::InputFile file(".obj");
  const auto& path = file.write(data, size);
  sphfdem::fuzz::expect_input_errors_only([&] { sphfdem::fuzz::check_mesh(sphfdem::read_surface(path)); });
  return 0;
}
