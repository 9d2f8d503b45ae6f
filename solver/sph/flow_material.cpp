#include "sph/flow_material.hpp"

#include "sph/granular_flow.hpp"
#include "sph/viscoplastic_flow.hpp"

namespace sphfdem {

void FlowMaterial::declare_state(ParticleArrays& P) const {
  for (const MaterialFieldSpec& spec : state_fields()) P.add_material_field(spec);
}

std::unique_ptr<FlowMaterial> make_flow_material(const MaterialParams& m) {
  if (m.rheology == RheologyModel::drucker_prager) return std::make_unique<GranularFlow>(m);
  return std::make_unique<ViscoplasticFlow>(m);
}

}  // namespace sphfdem
