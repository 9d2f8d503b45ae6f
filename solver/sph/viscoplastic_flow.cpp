#include "sph/viscoplastic_flow.hpp"

#include <algorithm>
#include <cmath>

namespace sphfdem {

ViscoplasticFlow::ViscoplasticFlow(const MaterialParams& m)
    : eos_(m), rheology_(m), viscous_(rheology_.is_bingham() || m.dynamic_viscosity > 0.0) {}

double ViscoplasticFlow::stable_step(const FlowStepInputs& in) const {
  if (!(in.max_viscosity > 0.0) || in.implicit_viscosity) return INFINITY;
  return in.viscous_factor * in.h * in.h * in.min_density / in.max_viscosity;
}

}  // namespace sphfdem
