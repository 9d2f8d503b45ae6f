#pragma once
// The viscoplastic flow of Bao et al. 2023 (Section 3.1): a barotropic or Mie-Grueneisen EOS
// (Eq. 13-20, sph/fluid_eos.hpp) and a viscosity that follows the shear rate (Eq. 21: Bingham,
// Herschel-Bulkley or Newtonian, sph/rheology.hpp). Its pair term is Morris et al. 1997's
// laminar viscosity with the particles' (or the pair's) viscosity; its stable step the viscous
// diffusion bound dt <= f h^2 rho / mu (Morris et al. 1997). It owns no state
// beyond the common fields (viscosity and shear rate are common: any viscous law has them).
#include <algorithm>

#include "sph/flow_material.hpp"
#include "sph/rheology.hpp"

namespace sphfdem {

class ViscoplasticFlow final : public FlowMaterial {
 public:
  explicit ViscoplasticFlow(const MaterialParams& m);
  FlowModel model() const override { return FlowModel::viscoplastic; }
  const FluidEos& eos() const override { return eos_; }
  bool viscous() const override { return viscous_; }
  double stable_step(const FlowStepInputs& in) const override;

  // The pair terms' coefficients, inline for the neighbour passes.
  double viscosity(double shear_rate, double pressure) const { return rheology_.viscosity(shear_rate, pressure); }
  double tangent_viscosity(double shear_rate, double pressure) const {
    return rheology_.tangent_viscosity(shear_rate, pressure);
  }
  const Rheology& rheology() const { return rheology_; }
  // Twice the viscosity of a fluid pair in Morris' term [Pa s], from the particles' own: their
  // harmonic mean, not the arithmetic one. The stress is continuous between i and j, so the
  // velocity jump across the pair is the stress times the mean of 1/mu (resistances in
  // series). Where Eq. 21's viscosity falls from eta0 to a few k within one dp, at a yield
  // surface with eta0 = 1000 k, the arithmetic mean let the plug's viscosity stiffen its
  // yielded neighbours: the plug ran 20 % slow. Equal viscosities (a Newtonian fluid) take the
  // plain sum, bit for bit.
  static double pair_viscosity2(double mui, double muj) { return mui == muj ? mui + muj : 4.0 * mui * muj / (mui + muj); }
  // The same at the pair's own shear rate and mean pressure ([sph] pair_viscosity =
  // "pair_shear_rate", sph/pair_shear_rate.hpp). With bound, raises it to the larger of the
  // secant and the tangent viscosity, which bounds the explicit viscous step (momentum.cpp).
  double pair_viscosity2_at_rate(double rate, double pressure, double* bound) const {
    const double mu = viscosity(rate, pressure);
    if (bound) *bound = std::max(*bound, std::max(mu, tangent_viscosity(rate, pressure)));
    return mu + mu;
  }

 private:
  FluidEos eos_;
  Rheology rheology_;
  bool viscous_;
};

}  // namespace sphfdem
