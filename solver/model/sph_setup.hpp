#pragma once
// The set-up stage of an SPH scene: reads what the scene names (surface meshes, hydrograph
// tables) and builds the particles, wall groups, contact surfaces and inflows that SphSystem is
// handed (sph/sph_setup.hpp). Input errors surface here, with the scene's file and line.
#include <nlohmann/json.hpp>

#include "scene/scene.hpp"
#include "sph/sph_setup.hpp"

namespace sphfdem {

// record, if given, receives what run.json should say of the files read (the terrain's CRS,
// checksum and grid).
SphSetup sph_setup(const Scene& scene, nlohmann::json* record = nullptr);

}  // namespace sphfdem
