#pragma once
// The granular material of issue 17 as a flow material: the Drucker-Prager soil of Bui et al.
// 2008 (sph/drucker_prager.hpp) with its stress tensor as particle state, in the SPH operator:
//  - the momentum equation takes the divergence of the full stress, Bui 2008 Eq. 25:
//      dv_i/dt = sum_j m_j (sigma_i / rho_i^2 + sigma_j / rho_j^2 + Pi_ij I + (R_i + R_j) f_ij^n) grad_i W_ij,
//    its isotropic part through the pressure term the fluid uses, with p = -tr(sigma) / 3 (not an
//    EOS), the deviator s = sigma + p I as a tensor term (sph/momentum.cpp), R the artificial
//    stress and f_ij = W(r_ij) / W(dp);
//  - the stress advances with the rates of the velocity-gradient pass (corrected, Bonet & Lok):
//    its elastic rate (Jaumann) goes into the particle field stress_rate_* at each evaluation of
//    the rates, the kicks add it like the density's rate and return the stress to the cone;
//  - walls (Adami et al. 2012 for the pressure, as the fluid's) take the Shepard mean of the
//    nearby soil's deviator, so that a wall carries the soil's shear and normal stresses and not
//    its pressure alone;
//  - the signal speed is the P-wave speed sqrt((K + 4 G / 3) / rho0) (scene_reader.cpp derives
//    sound_speed from E and nu), so the CFL step bounds the elastic waves.
// The plastic work accumulates per particle (field plastic_work, J/m^3) and in the budget.
#include <memory>
#include <vector>

#include "sph/drucker_prager.hpp"
#include "sph/flow_material.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/rate_terms.hpp"
#include "sph/viscoplastic_flow.hpp"

namespace sphfdem {

class GranularFlow final : public FlowMaterial {
 public:
  explicit GranularFlow(const MaterialParams& m);
  FlowModel model() const override { return FlowModel::granular; }
  const FluidEos& eos() const override { return passes_.eos(); }
  bool viscous() const override { return false; }
  std::vector<MaterialFieldSpec> state_fields() const override;
  double stable_step(const FlowStepInputs&) const override;

  // The inviscid material the shared neighbour passes are compiled for (no viscous term).
  const ViscoplasticFlow& passes() const { return passes_; }
  const DruckerPrager& law() const { return law_; }
  double artificial_stress() const { return epsilon_; }
  double artificial_stress_exponent() const { return exponent_; }
  double stress_diffusion() const { return zeta_; }
  // soil_density = "constant": the density is not evolved (its rate is zeroed).
  bool constant_density() const { return constant_density_; }

  // The material fields, in P.material's order (declare_state adds them first).
  static constexpr std::size_t stress = 0;        // 6: sigma xx, yy, zz, xy, xz, yz [Pa]
  static constexpr std::size_t stress_rate = 6;   // 6: its elastic rate at the last rates [Pa/s]
  static constexpr std::size_t plastic_work = 12; // accumulated dissipation [J/m^3]

  // p = -tr(sigma) / 3 of the fluid.
  static void pressures(ParticleArrays& P);
  // After the velocity-gradient pass (grad_v in work): every fluid particle's elastic stress
  // rate, and the momentum pass's per-particle terms: s / rho^2 for fluid and walls
  // (work.stress_term, 6 each) and the artificial stress (work.artificial, 6 per fluid particle).
  void stress_rates(ParticleArrays& P, RateWork& work) const;
  // The kicks' part: sigma += dt rate, then the return; adds the step's plastic work [J] to
  // *dissipated (per particle volume m / rho). Returns how many particles yielded.
  std::size_t advance_stress(ParticleArrays& P, double dt, double* dissipated) const;

 private:
  ViscoplasticFlow passes_;
  DruckerPrager law_;
  double epsilon_, exponent_, zeta_;
  bool constant_density_;
};

// [material] stress_diffusion > 0: adds to every soil particle's stress rate (the field
// stress_rate_*, after stress_rates) the delta-SPH diffusion of Molteni & Colagrossi 2009
// applied to each component of the stress, as Feng et al. 2021 (Comput. Geotech. 138:104356)
// do to keep the stress field free of short-wave noise:
//   d sigma_i / dt += zeta h c0 sum_j 2 (sigma_j - sigma_i) (x_ji . grad_i W_ij) / r_ij^2 V_j
//                  = -2 zeta h c0 sum_j (sigma_j - sigma_i) F_ij V_j,  F = (dW/dr) / r < 0,
// over the soil's own neighbours (walls take no part). The sum is antisymmetric, so it moves
// stress between particles without creating any; a linear stress field is left alone wherever
// the support is full. Each particle gathers its own sum: the same on any thread count.
template <class K>
void add_stress_diffusion(ParticleArrays& P, const NeighbourGrid& fluid_grid, const K& kernel, double zeta_h_c0,
                          const double* volume);

// A pair's deviatoric term (T_i + T_j + (R_i + R_j) f^n) . x (Bui 2008 Eq. 25), T = s / rho^2
// (work.stress_term), R the artificial stress (ri nullptr: none; rj nullptr: a wall, which has
// none of its own), fn = (W_ij / W(dp))^n. The one form of momentum.cpp's and wall_reactions.cpp's
// pair loops.
inline void soil_pair_traction(const double* ti, const double* tj, const double* ri, const double* rj, double fn,
                               double dx, double dy, double dz, double out[3]) {
  double t[6];
  for (int a = 0; a < 6; ++a) t[a] = ti[a] + tj[a];
  if (ri) {
    if (rj)
      for (int a = 0; a < 6; ++a) t[a] += (ri[a] + rj[a]) * fn;
    else
      for (int a = 0; a < 6; ++a) t[a] += ri[a] * fn;
  }
  out[0] = t[0] * dx + t[3] * dy + t[4] * dz;
  out[1] = t[3] * dx + t[1] * dy + t[5] * dz;
  out[2] = t[4] * dx + t[5] * dy + t[2] * dz;
}

// A symmetric tensor t (xx, yy, zz, xy, xz, yz) mirrored in the plane of unit normal n:
// R t R, R = I - 2 n n^T. Normal and in-plane components are kept, the shear across the plane
// changes sign. A zero n leaves t as it is.
void reflect_in_plane(const double* n, double* t);

// The walls' deviator: the Shepard mean of the fluid's within a support (zero where none is),
// into work.wall_deviator (6 per wall); a Coulomb wall (work.wall_mu >= 0, sph/wall_friction.hpp)
// takes its mirror image in the wall's plane (work.wall_normal), so that it carries no shear.
template <class K>
void extrapolate_wall_deviator(const ParticleArrays& P, const NeighbourGrid& fluid_grid, const K& kernel,
                               RateWork& work);

}  // namespace sphfdem
