// Fuzz harness of the DEM raster reader on GeoTIFFs (.tif); see dem_harness.hpp.
#include "dem_harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sphfdem::fuzz::fuzz_dem(data, size, ".tif");
}
