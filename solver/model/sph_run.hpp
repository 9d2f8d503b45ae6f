#pragma once
// The time loop of an SPH scene (kick-drift-kick, Eq. 30-31, with an adaptive step).
#include "model/model.hpp"

namespace sphfdem {

RunSummary run_sph_scene(const Scene& scene, const RunOptions& options);

}  // namespace sphfdem
