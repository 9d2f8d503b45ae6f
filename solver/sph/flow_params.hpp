#pragma once
// The flow's parameters as a scene states them ([material], [sph], [domain], [[fluid_box]],
// [[wall_box]], [[inflow]]): plain data, declared with type, unit, range and doc in
// scene/scene.cpp. They live here, beside the physics that reads them, so that solver/sph needs
// nothing from solver/scene.
#include <string>

#include "core/types.hpp"
#include "sph/kernel.hpp"

namespace sphfdem {

// The scene's choices, as the reader decides them once (scene/scene.cpp names them).
enum class EosModel { us_up, tait };
enum class RheologyModel { newtonian, bingham, drucker_prager };
enum class ConeMatch { plane_strain, outer_cone, inner_cone };  // sph/drucker_prager.hpp
enum class SoilDensity { constant, continuity };                // sph/granular_flow.hpp
enum class WallSlip { no_slip, coulomb };                       // sph/wall_friction.hpp
enum class DensityDiffusionForm { fourtakas, molteni };
enum class ViscosityIntegration { explicit_kicks, implicit_euler };
enum class PairViscosity { harmonic, pair_shear_rate };

struct MaterialParams {
  EosModel eos = EosModel::us_up;
  double reference_density = 0.0;
  double sound_speed = 0.0;
  double us_up_slope = 0.0;
  double gruneisen_gamma0 = 0.0;
  double tait_gamma = 7.0;
  double background_pressure = 0.0;
  RheologyModel rheology = RheologyModel::newtonian;
  double dynamic_viscosity = 0.0;
  double yield_stress = 0.0;
  double eta0 = 0.0;
  double consistency = 0.0;
  double flow_index = 1.0;
  double friction_angle = 0.0;  // [deg]
  // rheology = drucker_prager (sph/granular_flow.hpp)
  double youngs_modulus = 0.0;   // [Pa]
  double poisson_ratio = 0.3;    // [1]
  double cohesion = 0.0;         // [Pa]
  double dilatancy_angle = 0.0;  // [deg]
  ConeMatch cone_match = ConeMatch::plane_strain;
  SoilDensity soil_density = SoilDensity::constant;
  double artificial_stress = 0.5;           // epsilon of Gray et al. 2001 [1]; 0: none
  double artificial_stress_exponent = 2.55; // n [1]
  double stress_diffusion = 0.0;            // zeta of the stress's diffusion [1]; 0: none (granular_flow.hpp)
};

struct SphParams {
  double dp = 0.0;
  double h_over_dp = 0.0;
  KernelType kernel = KernelType::wendland_c2;
  double cfl = 0.0;
  double force_factor = 0.0;
  double viscous_factor = 0.0;
  double artificial_viscosity = 0.0;
  double density_diffusion = 0.0;
  DensityDiffusionForm density_diffusion_form = DensityDiffusionForm::fourtakas;
  Real3 body_acceleration{};
  long reorder_interval = 0;
  double density_min_ratio = 0.0;
  double density_max_ratio = 0.0;
  bool kernel_correction = true;
  double contact_thickness_ratio = 0.5;
  bool hydrostatic_start = false;
  bool wall_tension = false;  // walls may take pressures below the background
  ViscosityIntegration viscosity_integration = ViscosityIntegration::explicit_kicks;  // sph/implicit_viscosity.hpp
  double implicit_tolerance = 1e-10;                // relative residual of the implicit solve [1]
  long implicit_max_iterations = 2000;
  PairViscosity pair_viscosity = PairViscosity::harmonic;  // see sph/pair_shear_rate.hpp
  double velocity_damping = 0.0;  // [1/s]
  // Sleeping deposits (SphSystem::update_sleep): off while sleep_speed is 0.
  double sleep_speed = 0.0;        // [m/s]
  double sleep_time = 0.0;         // [s]
  double sleep_wake_layers = 0.0;  // [1]
};

struct DomainParams {
  Real3 min{}, max{};
  Bool3 periodic{};
};

// A box filled with particles on a lattice of spacing dp (fluid or fixed wall).
struct BoxParams {
  std::string name;
  Real3 min{}, max{};
  Real3 velocity{};
  bool report_force = false;  // [[wall_box]]: the flow's force on it goes to the series
  WallSlip slip = WallSlip::no_slip;  // [[wall_box]]: no-slip (Adami), or free slip with Coulomb friction (a soil)
  double friction = 0.0;              // [[wall_box]] with slip = "coulomb": mu [1]
  double start_time = 0.0;            // [[wall_box]]: at rest before this time, then at `velocity` [s]
};

// [[inflow]]: particles released through a rectangle following a hydrograph.
struct InflowParams {
  std::string name;
  Real3 center{}, normal{}, tangent{};
  double width = 0.0, height = 0.0, speed = 0.0;
  std::string hydrograph;
  double triangular_volume = 0.0, triangular_duration = 0.0, triangular_peak_time = 0.0;
};

}  // namespace sphfdem
