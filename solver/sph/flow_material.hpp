#pragma once
// What the SPH operator needs of the flowing material, behind one interface: its equation of
// state, whether it has a viscous pair term, the per-particle state it owns, and its bound of
// the stable step. The present laws (Newtonian, Bingham and Herschel-Bulkley after Bao et al.
// 2023 Eq. 21) are one implementation, sph/viscoplastic_flow.hpp; an elastoplastic material
// with a stress tensor per particle is another file pair that declares its fields here.
//
// The interface is consulted once per evaluation of the rates, never per pair: SphSystem asks
// model() once and hands the concrete type to the neighbour passes, whose pair terms are
// inlined for it (a virtual call per pair would cost as much as the pair's arithmetic).
#include <memory>
#include <string>
#include <vector>

#include "sph/flow_params.hpp"
#include "sph/fluid_eos.hpp"
#include "sph/particle_arrays.hpp"

namespace sphfdem {

// The implementations, for the one dispatch per rates.
enum class FlowModel { viscoplastic, granular };

// What a material's stable step may depend on, at the last rates.
struct FlowStepInputs {
  double h = 0.0;              // smoothing length [m]
  double min_density = 0.0;    // smallest fluid density [kg/m^3]
  double max_viscosity = 0.0;  // largest viscosity the rates used (particles and pairs) [Pa s]
  double viscous_factor = 0.0; // [sph] viscous_factor [1]
  bool implicit_viscosity = false;  // the viscous term is integrated implicitly: no bound
};

class FlowMaterial {
 public:
  virtual ~FlowMaterial() = default;
  virtual FlowModel model() const = 0;
  virtual const FluidEos& eos() const = 0;
  // Has the material a laminar viscous term (the momentum pass's Morris term)?
  virtual bool viscous() const = 0;
  // The per-particle fields the material owns beyond the common ones; declare_state adds them
  // to the particle arrays (ParticleArrays::material), which then resize, reorder, remove and
  // write them with every other field.
  virtual std::vector<MaterialFieldSpec> state_fields() const { return {}; }
  void declare_state(ParticleArrays& P) const;
  // The material's own bound of the step [s] (infinity if it has none).
  virtual double stable_step(const FlowStepInputs& in) const = 0;
};

// The material a scene's [material] section describes.
std::unique_ptr<FlowMaterial> make_flow_material(const MaterialParams& m);

}  // namespace sphfdem
