#include "sph/sph_system.hpp"

#include "core/threads.hpp"

#include "sph/momentum.hpp"
#include "sph/viscoplastic_flow.hpp"
#include "sph/particle_eos.hpp"
#include "sph/velocity_gradient.hpp"
#include "sph/wall_extrapolation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/erase_flagged.hpp"
#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"

namespace sphfdem {

SphSystem::SphSystem(SphSetup setup)
    : params_(setup.sph),
      material_(setup.material),
      domain_(setup.domain),
      flow_(make_flow_material(setup.material)),
      kernel_type_(setup.sph.kernel),
      h_(setup.sph.h_over_dp * setup.sph.dp),
      energy_(flow_->eos().depends_on_energy()),
      body_(setup.sph.body_acceleration),
      grid_(setup.domain.min, setup.domain.max, setup.domain.periodic, 2.0 * setup.sph.h_over_dp * setup.sph.dp),
      fluid_grid_(setup.domain.min, setup.domain.max, setup.domain.periodic, 2.0 * setup.sph.h_over_dp * setup.sph.dp),
      wall_grid_(setup.domain.min, setup.domain.max, setup.domain.periodic, 2.0 * setup.sph.h_over_dp * setup.sph.dp),
      lone_grid_(setup.domain.min, setup.domain.max, setup.domain.periodic, 2.0 * setup.sph.h_over_dp * setup.sph.dp) {
  implicit_ = params_.viscosity_integration == ViscosityIntegration::implicit_euler;
  // A Newtonian viscosity is the same for every pair: only Eq. 21 needs the pair's shear rate.
  pair_rate_ = params_.pair_viscosity == PairViscosity::pair_shear_rate && material_.rheology == RheologyModel::bingham;
  p_ = std::move(setup.particles);
  flow_->declare_state(p_);
  if (flow_->model() == FlowModel::granular) granular_ = static_cast<const GranularFlow*>(flow_.get());
  // Coulomb walls (sph/wall_friction.hpp): their fields only when the scene has some.
  coulomb_walls_ = std::move(setup.coulomb_walls);
  delayed_walls_ = std::move(setup.delayed_walls);
  if (granular_ && !setup.geostatic_depth.empty()) set_geostatic_stress(setup.geostatic_depth);
  walls_started_.assign(delayed_walls_.size(), 0);
  SPHFDEM_REQUIRE(input, coulomb_walls_.empty() || granular_,
                  "Coulomb walls take a soil's normal reaction: they need rheology = \"drucker_prager\"");
  if (!coulomb_walls_.empty()) {
    const std::vector<MaterialFieldSpec> specs = wall_friction_field_specs();
    friction_field_ = p_.add_material_field(specs[0]);
    for (std::size_t k = 1; k < specs.size(); ++k) p_.add_material_field(specs[k]);
  }
  // Sleeping deposits: their fields only when the scene asks for them.
  sleep_ = params_.sleep_speed > 0.0;
  if (sleep_) {
    SPHFDEM_REQUIRE(input, !granular_ && !implicit_ && !energy_,
                    "sleeping deposits ([sph] sleep_speed > 0) need a viscoplastic flow, explicit viscosity and an "
                    "EOS of the density alone");
    SPHFDEM_REQUIRE(input, !pair_rate_,
                    "sleeping deposits ([sph] sleep_speed > 0) with pair_viscosity = \"pair_shear_rate\": a sleeper's "
                    "velocity gradient is not kept yet");
    asleep_field_ = p_.add_material_field({"asleep", "1", field_snapshot | field_checkpoint, 0.0});
    calm_field_ = p_.add_material_field({"calm_time", "s", field_checkpoint, 0.0});
    if (tensor_correction()) {  // the viscous term's tensor is a work array: a sleeper keeps its own
      frozen_tensor_field_ = p_.add_material_field({"frozen_tensor_0", "1", field_checkpoint, 1.0});
      for (int k = 1; k < 6; ++k)
        p_.add_material_field({"frozen_tensor_" + std::to_string(k), "1", field_checkpoint, k < 3 ? 1.0 : 0.0});
    }
  }
  groups_ = std::move(setup.wall_groups);
  next_id_ = static_cast<std::int64_t>(p_.size());
  inflows_ = std::move(setup.inflows);
  released_.assign(inflows_.size(), 0);
  p_.reserve(setup.capacity);  // no allocation inside the step loop when particles are released
  // Rigid surfaces: only when the scene has some (skip what a scene does not need).
  if (!setup.surfaces.empty())
    contact_ = std::make_unique<ParticleSurfaceContact>(std::move(setup.surfaces), params_.contact_thickness_ratio * params_.dp);
}

double default_contact_stiffness(const FluidEos& eos, double dp) {
  const double c0 = eos.reference_sound_speed();
  return 100.0 * eos.reference_density() * c0 * c0 * dp;
}

double SphSystem::default_contact_stiffness() const { return sphfdem::default_contact_stiffness(eos(), params_.dp); }

void SphSystem::attach_structure(const std::string& name, std::vector<std::array<int, 3>> faces,
                                 std::size_t nodes, double friction, double stiffness, double damping) {
  const double dp = params_.dp;
  if (!contact_)
    contact_ = std::make_unique<ParticleSurfaceContact>(std::vector<ContactSurface>{},
                                                        params_.contact_thickness_ratio * dp);
  ContactSurface c;
  c.name = name;
  c.friction = friction;
  c.damping = damping;
  c.stiffness = stiffness > 0.0 ? stiffness : default_contact_stiffness();
  contact_->add_deformable(std::move(c), std::move(faces), nodes);
}

void SphSystem::add_carried_walls(const std::string& name, const std::vector<Vec3>& positions) {
  SPHFDEM_REQUIRE(internal, carried_end_ == carried_begin_, "add_carried_walls: one structure only");
  const double rho0 = eos().reference_density(), dp = params_.dp;
  p_.reserve(p_.x.capacity() + positions.size());
  carried_begin_ = next_id_;
  for (const Vec3& r : positions) p_.add_wall(r, rho0, rho0 * dp * dp * dp, next_id_++);
  carried_end_ = next_id_;
  groups_.push_back({name, carried_begin_, carried_end_, Vec3::Zero()});
}

void SphSystem::move_carried_walls(const std::vector<double>& state) {
  ParticleArrays& P = p_;
  SPHFDEM_REQUIRE(internal, state.size() == 6 * carried_walls(), "move_carried_walls: wrong size");
  for (std::size_t w = P.fluid; w < P.size(); ++w) {
    const std::int64_t k = P.id[w] - carried_begin_;
    if (k < 0 || P.id[w] >= carried_end_) continue;
    const double* s = state.data() + 6 * k;
    P.x[w] = s[0], P.y[w] = s[1], P.z[w] = s[2];
    P.wx[w] = s[3], P.wy[w] = s[4], P.wz[w] = s[5];
  }
}

void SphSystem::carried_wall_reactions(std::vector<double>& force) const {
  const ParticleArrays& P = p_;
  force.assign(3 * carried_walls(), 0.0);
  if (wall_force_.size() != 3 * P.wall) return;  // no rates yet
  for (std::size_t w = P.fluid; w < P.size(); ++w) {
    const std::int64_t k = P.id[w] - carried_begin_;
    if (k < 0 || P.id[w] >= carried_end_) continue;
    for (int d = 0; d < 3; ++d) force[3 * k + d] = wall_force_[3 * (w - P.fluid) + d];
  }
}

SphEnergy SphSystem::energy(bool states) const {
  const ParticleArrays& P = p_;
  const std::size_t nf = P.fluid;
  SphEnergy E;
  if (states) {
    std::vector<double>&ke = diag_[1], &pe = diag_[2], &u = diag_[3];
    ke.resize(nf), pe.resize(nf), u.resize(nf);
    for (std::size_t i = 0; i < nf; ++i) {
      ke[i] = kinetic_energy(i);
      pe[i] = potential_energy(i);
      u[i] = granular_ ? soil_elastic_energy(i) : stored_energy(i);
    }
    E.kinetic = pairwise_sum(ke);
    E.potential = pairwise_sum(pe);
    E.internal = pairwise_sum(u);
    if (contact_) E.contact_springs = contact_->spring_energy();
  }
  if (contact_) E.dashpot_power = contact_->dashpot_power();
  if (budget_ && work_.power_visc.size() == nf) {
    E.viscous_power = pairwise_sum(work_.power_visc);
    E.artificial_power = energy_ ? 0.0 : pairwise_sum(work_.power_av);  // an energy EOS heats e with it
    E.diffusion_power = energy_ ? 0.0 : pairwise_sum(work_.power_delta);
    E.boundary_power = pairwise_sum(work_.power_wall);
  }
  if (budget_ && params_.velocity_damping > 0.0) {
    std::vector<double>& d = diag_[4];
    d.resize(nf);
    for (std::size_t i = 0; i < nf; ++i)
      d[i] = P.mass[i] * params_.velocity_damping * (P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i] + P.vz[i] * P.vz[i]);
    E.damping_power = pairwise_sum(d);
  }
  return E;
}

std::size_t SphSystem::emit(double t) {
  std::size_t added = 0;
  const double rho0 = eos().reference_density(), m = rho0 * params_.dp * params_.dp * params_.dp;
  for (std::size_t k = 0; k < inflows_.size(); ++k) {
    const std::size_t due = inflows_[k].due(t);
    // A released particle is guided (moves at the release velocity) until it has travelled one
    // kernel support: the fluid just past the plane then always has fluid behind it, as it
    // would upstream of a real inlet, and the jet does not tear at its tail.
    const double guide = 2.0 * h_ / inflows_[k].params().speed;
    for (; released_[k] < due; ++released_[k], ++added) {
      const double t_release = inflows_[k].release_time(released_[k], t);
      const auto state = inflows_[k].particle(released_[k], t);
      p_.add_fluid(state, rho0, m, next_id_++, t_release + guide);
      if (budget_)
        inflow_work_ += m * (0.5 * (state[3] * state[3] + state[4] * state[4] + state[5] * state[5]) -
                             (body_[0] * state[0] + body_[1] * state[1] + body_[2] * state[2]));
    }
  }
  return added;
}

void SphSystem::save_state(StateArchive& a, const std::string& prefix) const {
  p_.save_state(a, prefix + "particles.");
  std::vector<std::int64_t> released(released_.begin(), released_.end());
  a.put(prefix + "released", std::span<const std::int64_t>(released));
  a.put_integer(prefix + "next_id", next_id_);
  a.put_integer(prefix + "removed", static_cast<std::int64_t>(removed_));
  a.put_real(prefix + "removed_mass", removed_mass_);
  a.put_real(prefix + "removed_energy", removed_energy_);
  a.put_real(prefix + "inflow_work", inflow_work_);
  a.put_real(prefix + "implicit_work", implicit_work_);
  a.put_integer(prefix + "implicit_iterations_max", implicit_iterations_max_);
  a.put_integer(prefix + "pair_evaluations", pairs_);
  a.put_real(prefix + "max_mu", max_mu_);
  a.put_real(prefix + "plastic_dissipated", plastic_dissipated_);  // a soil's (granular_flow.hpp)
  if (!coulomb_walls_.empty()) a.put_real(prefix + "wall_frictional_work", wall_frictional_work_);
  a.put_real(prefix + "periodic_wrap_energy", wrap_energy_);
  if (sleep_) a.put_real(prefix + "sleep_dissipated", sleep_dissipated_);
  a.put(prefix + "wall_force", std::span<const double>(wall_force_));
  a.put_raw(prefix + "wall_group", wall_group_);
  std::vector<double> group_force;
  for (const auto& g : groups_) group_force.insert(group_force.end(), {g.force.x(), g.force.y(), g.force.z()});
  a.put(prefix + "group_force", std::span<const double>(group_force));
  a.put(prefix + "power_visc", std::span<const double>(work_.power_visc));
  a.put(prefix + "power_av", std::span<const double>(work_.power_av));
  a.put(prefix + "power_delta", std::span<const double>(work_.power_delta));
  a.put(prefix + "power_wall", std::span<const double>(work_.power_wall));
  if (contact_) contact_->save_state(a, prefix + "contact.");
}

void SphSystem::restore_state(const StateArchive& a, const std::string& prefix) {
  p_.restore_state(a, prefix + "particles.");
  const std::vector<std::int64_t> released = a.integers(prefix + "released");
  SPHFDEM_REQUIRE(input, released.size() == inflows_.size(),
                  a.source << ": " << released.size() << " inflows; this scene has " << inflows_.size());
  for (std::size_t k = 0; k < released.size(); ++k) released_[k] = static_cast<std::size_t>(released[k]);
  next_id_ = a.integer(prefix + "next_id");
  removed_ = static_cast<std::size_t>(a.integer(prefix + "removed"));
  removed_mass_ = a.real(prefix + "removed_mass");
  removed_energy_ = a.real(prefix + "removed_energy");
  inflow_work_ = a.real(prefix + "inflow_work");
  implicit_work_ = a.real(prefix + "implicit_work");
  implicit_iterations_max_ = static_cast<int>(a.integer(prefix + "implicit_iterations_max"));
  pairs_ = a.integer(prefix + "pair_evaluations");
  max_mu_ = a.real(prefix + "max_mu");
  plastic_dissipated_ = a.real(prefix + "plastic_dissipated");
  if (!coulomb_walls_.empty()) wall_frictional_work_ = a.real(prefix + "wall_frictional_work");
  wrap_energy_ = a.real(prefix + "periodic_wrap_energy");
  if (sleep_) sleep_dissipated_ = a.real(prefix + "sleep_dissipated");
  a.doubles_into(prefix + "wall_force", wall_force_, true);
  a.raw_into(prefix + "wall_group", wall_group_);
  const std::vector<double> group_force = a.doubles(prefix + "group_force");
  SPHFDEM_REQUIRE(input, group_force.size() == 3 * groups_.size(),
                  a.source << ": " << group_force.size() / 3 << " wall groups; this scene has " << groups_.size());
  for (std::size_t g = 0; g < groups_.size(); ++g)
    groups_[g].force = Vec3(group_force[3 * g], group_force[3 * g + 1], group_force[3 * g + 2]);
  a.doubles_into(prefix + "power_visc", work_.power_visc, true);
  a.doubles_into(prefix + "power_av", work_.power_av, true);
  a.doubles_into(prefix + "power_delta", work_.power_delta, true);
  a.doubles_into(prefix + "power_wall", work_.power_wall, true);
  SPHFDEM_REQUIRE(input, (contact_ != nullptr) == a.has(prefix + "contact.records"),
                  a.source << ": the checkpoint's flow " << (contact_ ? "has no" : "has a") << " surface contact");
  if (contact_) contact_->restore_state(a, prefix + "contact.");
  start_valid_ = false;
}

double SphSystem::inflow_volume(double t) const {
  double v = 0.0;
  for (const auto& f : inflows_) v += f.hydrograph().volume(t);
  return v;
}

double SphSystem::released_volume() const {
  double n = 0.0;
  for (std::size_t r : released_) n += static_cast<double>(r);
  return n * params_.dp * params_.dp * params_.dp;
}

void SphSystem::compute_rates() {
  // The one dispatch on the material and the kernel: the passes below are compiled for each.
  switch (flow_->model()) {
    case FlowModel::viscoplastic: {
      const auto& material = static_cast<const ViscoplasticFlow&>(*flow_);
      if (kernel_type_ == KernelType::cubic_spline) rates(CubicSplineKernel(h_), material);
      else rates(WendlandC2Kernel(h_), material);
      break;
    }
    case FlowModel::granular: {
      const ViscoplasticFlow& material = granular_->passes();
      if (kernel_type_ == KernelType::cubic_spline) rates(CubicSplineKernel(h_), material);
      else rates(WendlandC2Kernel(h_), material);
      break;
    }
  }
  if (contact_) {
    ParticleArrays& P = p_;
    contact_->normal_forces(P.fluid, P.x.data(), P.y.data(), P.z.data(), P.vx.data(), P.vy.data(), P.vz.data(),
                            P.mass.data(), P.ax.data(), P.ay.data(), P.az.data());
  }
  if (sleep_) freeze_sleepers();
}

void SphSystem::mark_sleepers() {
  ParticleArrays& P = p_;
  const std::size_t nf = P.fluid;
  const double* flag = P.material[asleep_field_].values.data();
  work_.asleep.resize(nf), work_.idle.resize(nf), work_.awake.resize(nf);
  std::uint8_t* asleep = work_.asleep.data();
  std::uint8_t* idle = work_.idle.data();
  std::uint8_t* awake = work_.awake.data();
  std::size_t awake_count = 0;
  for (std::size_t i = 0; i < nf; ++i) asleep[i] = flag[i] != 0.0, awake[i] = flag[i] == 0.0, awake_count += awake[i];
  // A sleeper with no awake particle in its stencil is idle: none within its support, so no
  // pair of it matters to anyone this step (the stencil holds the support). With nobody awake,
  // every sleeper is idle without asking the grid (a deposit asleep all over).
  if (awake_count == 0) {
    std::copy(asleep, asleep + nf, idle);
    return;
  }
  fluid_grid_.remark(awake);
  const long n = static_cast<long>(nf);
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) idle[i] = asleep[i] && !fluid_grid_.marked_near(x[i], y[i], z[i]);
}

void SphSystem::restore_frozen_corrections() {
  // The viscous term's correction tensor is a work array, filled by the gradient pass for the
  // awake only: a sleeper's is the one kept when it fell asleep.
  ParticleArrays& P = p_;
  const long nf = static_cast<long>(P.fluid);
  const std::uint8_t* asleep = work_.asleep.data();
  double* a = work_.lap_tensor.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i)
    if (asleep[i])
      for (int k = 0; k < 6; ++k) a[6 * i + k] = P.material[frozen_tensor_field_ + static_cast<std::size_t>(k)].values[i];
}

void SphSystem::freeze_sleepers() {
  ParticleArrays& P = p_;
  const long nf = static_cast<long>(P.fluid);
  const std::uint8_t* asleep = work_.asleep.data();
  const bool powers = budget_ && work_.power_visc.size() == P.fluid;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) {
    if (!asleep[i]) continue;
    P.ax[i] = P.ay[i] = P.az[i] = 0.0;
    P.drho[i] = 0.0;
    // What the pairs wrote to a sleeper's powers is its own share (its density's diffusion,
    // terms on its zero velocity): it does not change, so neither does its energy.
    if (powers) work_.power_visc[i] = work_.power_av[i] = work_.power_delta[i] = work_.power_wall[i] = 0.0;
  }
}

std::size_t SphSystem::update_sleep(double dt, double t) {
  if (!sleep_) return 0;
  ParticleArrays& P = p_;
  const std::size_t nf = P.fluid;
  if (work_.idle.size() != nf) return 0;  // no rates yet
  double* asleep = P.material[asleep_field_].values.data();
  double* calm = P.material[calm_field_].values.data();
  const double vs2 = params_.sleep_speed * params_.sleep_speed;
  const double rho0 = eos().reference_density();
  const double gn = std::sqrt(body_[0] * body_[0] + body_[1] * body_[1] + body_[2] * body_[2]);
  const double wake_dp = params_.sleep_wake_layers * rho0 * gn * params_.dp;
  const Real3 g = body_;
  const bool guided = !inflows_.empty();
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  const std::uint8_t* idle = work_.idle.data();
  // Is particle i's neighbourhood quiet: every awake neighbour within the support slower than
  // sleep_speed, and none loading it? The grid of the step's rates holds these positions:
  // the drift came before the rates, and the kicks after them move no particle.
  auto quiet = [&](std::size_t i) {
    bool q = true;
    fluid_grid_.for_each_neighbour(x[i], y[i], z[i], x, y, z, [&](std::uint32_t j, double dx, double dy, double dz, double) {
      if (!q || j == i || asleep[j] != 0.0) return;
      const double v2 = P.vx[j] * P.vx[j] + P.vy[j] * P.vy[j] + P.vz[j] * P.vz[j];
      // (dx, dy, dz) = x_i - x_j: the sleeper's pressure carried to j is p_i - rho0 g.(x_i - x_j)
      const double carried = P.p[i] - rho0 * (g[0] * dx + g[1] * dy + g[2] * dz);
      q = v2 < vs2 && std::fabs(P.p[j] - carried) <= wake_dp;
    });
    return q;
  };
  sleep_next_.resize(nf);
  std::uint8_t* next = sleep_next_.data();
  const long n = static_cast<long>(nf);
#pragma omp parallel for schedule(dynamic, 1024)
  for (long i = 0; i < n; ++i) {
    const bool was = asleep[i] != 0.0;
    next[i] = was;
    if (!was) {
      const double v2 = P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i] + P.vz[i] * P.vz[i];
      const bool held = guided && t < P.guided_until[i];  // an inflow's particle is placed, not at rest
      calm[i] = !held && v2 < vs2 ? calm[i] + dt : 0.0;
      if (calm[i] >= params_.sleep_time) {
        next[i] = quiet(static_cast<std::size_t>(i));
        // Not quiet around: look again after half the sleep time, not at every step (the look
        // is a neighbour visit, a tenth of a step's cost when most particles are calm).
        if (!next[i]) calm[i] = 0.5 * params_.sleep_time;
      }
    } else if (!idle[i]) {
      next[i] = quiet(static_cast<std::size_t>(i));  // an idle sleeper has no awake neighbour to wake it
    }
  }
  // Applied after every decision is made: the decisions read the state before the update only.
  sleep_ke_.assign(nf, 0.0);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < nf; ++i) {
    const bool was = asleep[i] != 0.0;
    if (next[i] == was) continue;
    ++changed;
    asleep[i] = next[i] ? 1.0 : 0.0;
    calm[i] = 0.0;
    if (next[i]) {
      sleep_ke_[i] = kinetic_energy(i);
      P.vx[i] = P.vy[i] = P.vz[i] = 0.0;
      P.ax[i] = P.ay[i] = P.az[i] = 0.0;  // the next step's first kick keeps it at rest
      P.drho[i] = 0.0;
      P.shear_rate[i] = 0.0;  // it does not shear (E_V); its viscosity stays for its neighbours
      // Its kernel corrections stay as they are now (gradient_scale and laplacian_scale are its
      // own fields; the tensor is kept here, from the rates of this step).
      if (tensor_correction()) {
        for (int k = 0; k < 6; ++k)
          P.material[frozen_tensor_field_ + static_cast<std::size_t>(k)].values[i] = work_.lap_tensor[6 * i + static_cast<std::size_t>(k)];
      }
    }
  }
  if (changed > 0) sleep_dissipated_ += pairwise_sum(sleep_ke_);
  return changed;
}

RateTerms SphSystem::rate_terms() const {
  RateTerms t;
  t.h = h_;
  t.eta2 = 0.01 * h_ * h_;
  t.alpha = params_.artificial_viscosity;
  // A soil of constant density has no density to diffuse (the reader refuses the key beside it).
  const bool fixed_density = granular_ && granular_->constant_density();
  t.delta_term = fixed_density ? 0.0 : params_.density_diffusion * h_ * eos().reference_sound_speed();
  // Fourtakas et al. 2019 (Comput. Fluids 190:346): the diffusion acts on rho_j - rho_i less its
  // hydrostatic part, linearised: rho0 g.(x_j - x_i) / c0^2 = -k_h g.x_ij.
  t.k_h = params_.density_diffusion_form == DensityDiffusionForm::fourtakas
              ? eos().reference_density() / (eos().reference_sound_speed() * eos().reference_sound_speed())
              : 0.0;
  t.g = body_;
  t.rho0 = eos().reference_density();
  t.background_pressure = material_.background_pressure;
  t.wall_tension = params_.wall_tension;
  t.correct = params_.kernel_correction;
  t.viscous = viscous_material();
  // An inviscid material without kernel correction needs no velocity gradient: continuity then
  // runs inside the momentum pass, one neighbour traversal per step, not two.
  t.stress = granular_ != nullptr;
  t.wall_friction = !coulomb_walls_.empty();
  t.friction_field = friction_field_;
  t.damping = params_.velocity_damping;
  t.fused = !t.correct && !t.viscous && !t.stress;
  if (granular_ && granular_->artificial_stress() > 0.0) {
    t.artificial_stress_exponent = granular_->artificial_stress_exponent();
    t.w_dp = kernel_type_ == KernelType::cubic_spline ? CubicSplineKernel(h_).w(params_.dp) : WendlandC2Kernel(h_).w(params_.dp);
  }
  t.tensor = tensor_correction();
  t.implicit = implicit_ && t.viscous;
  t.pair_rate = pair_rate_;
  t.budget = budget_;
  t.energy = energy_;
  t.carried_begin = carried_begin_;
  t.carried_end = carried_end_;
  return t;
}

// The rates in the order of their dependencies: pressures, neighbours, walls, the velocity
// gradient and continuity, momentum, the walls' reactions.
template <class K>
void SphSystem::rates(const K& kernel, const ViscoplasticFlow& material) {
  ParticleArrays& P = p_;
  const RateTerms terms = rate_terms();
  // 1. Fluid pressures from the EOS.
  fluid_pressures(P, eos());
  if (granular_) GranularFlow::pressures(P);  // a soil's pressure is its stress's, -tr(sigma) / 3
  // 2. Neighbour grids: over the fluid (the walls' sums, the pair passes' fluid pairs and their
  // order) and over the walls (the pair passes' wall pairs).
  // Walls with no fluid near are skipped through occupied_near; the marks are for sleeping
  // deposits (mark_sleepers). The walls' grid is built again only when a wall moved.
  fluid_grid_.build(P.x.data(), P.y.data(), P.z.data(), P.fluid);
  pair_schedule_.build(fluid_grid_, P.fluid);
  if (sleep_) mark_sleepers();
  if (P.wall > 0) wall_grid_.build_if_moved(P.x.data() + P.fluid, P.y.data() + P.fluid, P.z.data() + P.fluid, P.wall);
  // 3. Walls (Adami et al. 2012). With implicit viscosity the viscous rates see the step's start
  // velocity (see predict), and the walls mirror that one for them as well.
  const bool start = start_valid_;
  if (start) {
    // Particles released since mark_step_start (emit puts them after the recorded fluid, and moves
    // walls to the end) start at their release velocity.
    for (int k = 0; k < 3; ++k) {
      start_v_[k].resize(P.size());
      const std::vector<double>& v = k == 0 ? P.vx : (k == 1 ? P.vy : P.vz);
      for (std::size_t i = start_fluid_; i < P.fluid; ++i) start_v_[k][i] = v[i];
    }
  }
  const MirroredVelocity mirrored{start_v_[0].data(), start_v_[1].data(), start_v_[2].data()};
  if (terms.wall_friction) {
    coulomb_wall_coefficients(P, coulomb_walls_, work_.wall_mu);
    work_.wall_normal.assign(3 * P.wall, 0.0);
  }
  extrapolate_walls(P, fluid_grid_, kernel, terms, eos(), start ? &mirrored : nullptr,
                    terms.wall_friction ? work_.wall_mu.data() : nullptr, work_.wall_normal.data());
  if (granular_) extrapolate_wall_deviator(P, fluid_grid_, kernel, work_);
  {
    const long n = static_cast<long>(P.size());
    work_.volume.resize(P.size());
    double* volume = work_.volume.data();
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; ++i) volume[i] = P.mass[i] / P.rho[i];
  }
  const ViscousVelocity viscous_velocity = start ? ViscousVelocity{start_v_[0].data(), start_v_[1].data(), start_v_[2].data()}
                                                 : ViscousVelocity{P.vx.data(), P.vy.data(), P.vz.data()};
  if (terms.budget) {
    for (auto* v : {&work_.power_visc, &work_.power_av, &work_.power_delta, &work_.power_wall}) v->assign(P.fluid, 0.0);
  }
  // 4. Fluid: continuity, the velocity gradient and its correction, shear rate and viscosity.
  const PairGrids pair_grids{fluid_grid_, P.wall > 0 ? &wall_grid_ : nullptr, pair_schedule_};
  long long pairs = velocity_gradient_and_continuity(P, pair_grids, kernel, terms, material, viscous_velocity, work_);
  if (sleep_ && terms.tensor) restore_frozen_corrections();
  if (granular_) {
    granular_->stress_rates(P, work_);
    if (granular_->stress_diffusion() > 0.0)
      add_stress_diffusion(P, fluid_grid_, kernel, granular_->stress_diffusion() * h_ * eos().reference_sound_speed(),
                           work_.volume.data());
  }
  // 5. Fluid: momentum and, for an energy-dependent EOS, internal energy.
  sound_speeds_and_pressure_terms(P, eos(), work_.sound, work_.prho2);
  const MomentumResult m = momentum(P, pair_grids, kernel, terms, material, viscous_velocity, work_);
  pairs += m.pairs;
  pairs_ += pairs;
  // 6. The flow's force on the walls that report it.
  wall_reactions(P, fluid_grid_, kernel, terms, work_, groups_, wall_force_, wall_group_);

  const long nf = static_cast<long>(P.fluid);
  double mu_max = 0.0;
#pragma omp parallel for schedule(static) reduction(max : mu_max)
  for (long i = 0; i < nf; ++i) mu_max = std::max(mu_max, P.mu[i]);
  max_mu_ = std::max(mu_max, m.pair_mu_max);
}

double SphSystem::stable_step() const {
  const ParticleArrays& P = p_;
  const long nf = static_cast<long>(P.fluid);
  double signal = 0.0, accel = 0.0, rho_min = INFINITY;
#pragma omp parallel for schedule(static) reduction(max : signal, accel) reduction(min : rho_min)
  for (long i = 0; i < nf; ++i) {
    const double v = std::sqrt(P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i] + P.vz[i] * P.vz[i]);
    double c = eos().reference_sound_speed();
    try {
      if (eos().admissible(P.rho[i])) c = eos().sound_speed(P.rho[i], P.e[i]);
    } catch (const Error&) {
    }
    signal = std::max(signal, c + v);
    accel = std::max(accel, std::sqrt(P.ax[i] * P.ax[i] + P.ay[i] * P.ay[i] + P.az[i] * P.az[i]));
    rho_min = std::min(rho_min, P.rho[i]);
  }
  // Released particles arrive at the inflow speed into a fluid with sound speed c0: bound the
  // step by that even while no particle has been released yet.
  for (const auto& f : inflows_) signal = std::max(signal, eos().reference_sound_speed() + f.params().speed);
  double dt = params_.cfl * h_ / signal;
  if (accel > 0.0) dt = std::min(dt, params_.force_factor * std::sqrt(h_ / accel));
  dt = std::min(dt, flow_->stable_step({h_, rho_min, max_mu_, params_.viscous_factor, implicit_}));
  if (contact_) {
    // A particle on a contact spring: half its critical step 2 sqrt(m / k_p).
    const double m = eos().reference_density() * params_.dp * params_.dp * params_.dp;
    dt = std::min(dt, 1.0 / std::sqrt(contact_->max_stiffness_over(m)));
  }
  return dt;
}

// The walls' Shepard weights over the fluid (the no-slip mirror of step 3 of the rates), for
// the implicit viscous step. Serial, walls in index order.
template <class K>
void SphSystem::mirror_weights(const K& kernel) {
  const ParticleArrays& P = p_;
  const long nf = static_cast<long>(P.fluid), n = static_cast<long>(P.size());
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  ViscousCoupling& c = work_.coupling;
  c.wall_start.assign(1, 0);
  c.wall_col.clear();
  c.wall_weight.clear();
  for (long w = nf; w < n; ++w) {
    const std::size_t first = c.wall_col.size();
    double sum = 0.0;
    if (fluid_grid_.occupied_near(x[w], y[w], z[w])) {
      fluid_grid_.for_each_neighbour(x[w], y[w], z[w], x, y, z, [&](std::uint32_t j, double, double, double, double r2) {
        const double wgt = kernel.w(std::sqrt(r2));
        c.wall_col.push_back(j);
        c.wall_weight.push_back(wgt);
        sum += wgt;
      });
    }
    if (sum > 0.0) {
      for (std::size_t q = first; q < c.wall_col.size(); ++q) c.wall_weight[q] /= sum;
    } else {
      c.wall_col.resize(first), c.wall_weight.resize(first);
    }
    c.wall_start.push_back(c.wall_col.size());
  }
}

std::string SphSystem::implicit_viscous_step(double dt, double t) {
  ParticleArrays& P = p_;
  if (!implicit_ || !viscous_material()) return {};
  if (kernel_type_ == KernelType::cubic_spline) mirror_weights(CubicSplineKernel(h_));
  else mirror_weights(WendlandC2Kernel(h_));
  const long nf = static_cast<long>(P.fluid);
  held_.assign(P.fluid, 0);
  if (!inflows_.empty())
    for (long i = 0; i < nf; ++i) held_[i] = t < P.guided_until[i] ? 1 : 0;
  // The coupling's wall indices count from the fluid of the last rates: no particle may have
  // been released since (the run loop releases before the rates).
  SPHFDEM_VERIFY(work_.coupling.start.size() == P.fluid + 1, "implicit viscous step without rates of the current fluid");
  double* const v[3] = {P.vx.data(), P.vy.data(), P.vz.data()};
  const double* const w[3] = {P.wx.data(), P.wy.data(), P.wz.data()};
  auto kinetic = [&] {
    std::vector<double>& ke = scratch_;
    ke.resize(P.fluid);
    for (long i = 0; i < nf; ++i)
      ke[i] = 0.5 * P.mass[i] * (P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i] + P.vz[i] * P.vz[i]);
    return pairwise_sum(ke);
  };
  const double before = budget_ ? kinetic() : 0.0;
  const ImplicitViscosityStats st =
      solve_implicit_viscosity(work_.coupling, P.fluid, dt, held_, v, w, params_.implicit_tolerance,
                                  static_cast<int>(params_.implicit_max_iterations));
  if (budget_) implicit_work_ += kinetic() - before;
  implicit_iterations_max_ = std::max(implicit_iterations_max_, st.iterations);
  if (st.converged) return {};
  std::ostringstream os;
  os << "the implicit viscous solve did not converge at t = " << t << " s: relative residual " << st.error
     << " after " << st.iterations << " iterations ([sph] implicit_tolerance = " << params_.implicit_tolerance
     << ", implicit_max_iterations = " << params_.implicit_max_iterations << ")";
  return os.str();
}

void SphSystem::kick(double dt, double t) {
  ParticleArrays& P = p_;
  const long nf = static_cast<long>(P.fluid);
  const bool energy = energy_;
  const bool guided = !inflows_.empty();
  const bool tally = guided && budget_;
  if (tally) guide_work_.assign(static_cast<std::size_t>(nf), 0.0);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) {
    if (guided && t < P.guided_until[i]) {
      if (tally) {  // what holding the release velocity adds against the forces' kick
        const double fx = P.vx[i] + dt * P.ax[i], fy = P.vy[i] + dt * P.ay[i], fz = P.vz[i] + dt * P.az[i];
        guide_work_[i] = 0.5 * P.mass[i] *
                         (P.wx[i] * P.wx[i] + P.wy[i] * P.wy[i] + P.wz[i] * P.wz[i] - fx * fx - fy * fy - fz * fz);
      }
      P.vx[i] = P.wx[i], P.vy[i] = P.wy[i], P.vz[i] = P.wz[i];
    } else {
      P.vx[i] += dt * P.ax[i];
      P.vy[i] += dt * P.ay[i];
      P.vz[i] += dt * P.az[i];
    }
    P.rho[i] += dt * P.drho[i];
    if (energy) P.e[i] += dt * P.de[i];
  }
  if (tally) inflow_work_ += pairwise_sum(guide_work_);
  // A soil's stress advances with the same kicks as its density, then returns to the cone.
  if (granular_) granular_->advance_stress(P, dt, &plastic_dissipated_);
  // Coulomb walls' friction, from the last rates' normal reactions (sph/wall_friction.hpp).
  if (!coulomb_walls_.empty())
    wall_frictional_work_ += apply_wall_friction(P, friction_field_, dt, guided ? P.guided_until.data() : nullptr, t,
                                                 friction_scratch_);
  if (contact_)
    contact_->friction(P.fluid, dt, P.mass.data(), P.vx.data(), P.vy.data(), P.vz.data(),
                       guided ? P.guided_until.data() : nullptr, t);
}

void SphSystem::predict(double dt, double t) {
  ParticleArrays& P = p_;
  const long nf = static_cast<long>(P.fluid);
  const bool guided = !inflows_.empty();
  const bool energy = energy_;  // e is only kept, and moved, when the EOS depends on it
  for (std::size_t k = 0; k < (energy ? 5u : 4u); ++k) mid_[k].resize(P.fluid);
  // With implicit viscosity the accelerations leave the viscous term out, so v + dt/2 a is not
  // the end-of-step velocity: it carries the body force's kick that the viscous solve will
  // take back. Shear rates from it, and the walls' mirror of it, would be wrong by dt g / dp
  // (26 % of the plug speed in the Bingham channel). The viscous rates (the velocity gradient,
  // Eq. 21, a pair's shear rate) therefore see the step's start velocity, which the last solve
  // balanced. Everything else sees the predicted velocity, as in an explicit run:
  // the whole rates at the start velocity were a first-order scheme for the pressure and the
  // artificial viscosity, and a weakly viscous flow sliding down a surface gained energy (its
  // kinetic energy doubled in 0.3 s; test ImplicitViscosity.AWeaklyViscousSlideMatchesTheExplicitRun).
  // The start velocity itself is recorded by mark_step_start, before the first kick.
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i) {
    mid_[0][i] = P.vx[i], mid_[1][i] = P.vy[i], mid_[2][i] = P.vz[i], mid_[3][i] = P.rho[i];
    if (!(guided && t < P.guided_until[i])) {
      P.vx[i] += dt * P.ax[i];
      P.vy[i] += dt * P.ay[i];
      P.vz[i] += dt * P.az[i];
    }
    P.rho[i] += dt * P.drho[i];
    if (energy) mid_[4][i] = P.e[i], P.e[i] += dt * P.de[i];
  }
  // Friction belongs to the kick that predict stands in for: without it a
  // particle the friction holds would be predicted to move at dt a, and the rates (the stress a
  // soil advances with) would see the stuck particles creep with their neighbours. A block held
  // below its friction angle crept at 0.4 mm/s that way (tests/test_wall_friction.cpp). Its work
  // is not booked: unpredict restores the velocities, and the kick that follows books its own.
  if (!coulomb_walls_.empty())
    (void)apply_wall_friction(P, friction_field_, dt, guided ? P.guided_until.data() : nullptr, t, friction_scratch_);
  // The same for the surfaces' friction (Eq. 9).
  if (contact_)
    contact_->predict_friction(P.fluid, dt, P.mass.data(), P.vx.data(), P.vy.data(), P.vz.data(),
                               guided ? P.guided_until.data() : nullptr, t);
}

void SphSystem::mark_step_start() {
  // Taken before the step's first kick: v - dt/2 a after it is not the start velocity where the
  // kick's friction stopped a particle, or where a particle's guidance ended.
  if (contact_) contact_->begin_step();  // the reported friction is this step's kicks'
  start_valid_ = implicit_ && viscous_material();
  if (!start_valid_) return;
  const ParticleArrays& P = p_;
  for (auto& v : start_v_) v.resize(P.size());
  std::copy(P.vx.begin(), P.vx.begin() + static_cast<long>(P.fluid), start_v_[0].begin());
  std::copy(P.vy.begin(), P.vy.begin() + static_cast<long>(P.fluid), start_v_[1].begin());
  std::copy(P.vz.begin(), P.vz.begin() + static_cast<long>(P.fluid), start_v_[2].begin());
  start_fluid_ = P.fluid;
}

void SphSystem::unpredict() {
  // Particles released since predict() sit after the predicted ones and were not predicted.
  ParticleArrays& P = p_;
  const long n = static_cast<long>(mid_[0].size());
  const bool energy = energy_;
#pragma omp parallel for schedule(static)
  for (long i = 0; i < n; ++i) {
    P.vx[i] = mid_[0][i], P.vy[i] = mid_[1][i], P.vz[i] = mid_[2][i], P.rho[i] = mid_[3][i];
    if (energy) P.e[i] = mid_[4][i];
  }
  start_valid_ = false;
}

void SphSystem::set_geostatic_stress(const std::vector<double>& depth) {
  ParticleArrays& P = p_;
  const double gn = std::sqrt(body_[0] * body_[0] + body_[1] * body_[1] + body_[2] * body_[2]);
  if (!(gn > 0.0)) return;
  const double u[3] = {body_[0] / gn, body_[1] / gn, body_[2] / gn};
  const double k0 = material_.poisson_ratio / (1.0 - material_.poisson_ratio);
  const double rho0 = eos().reference_density();
  const int pairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (std::size_t i = 0; i < P.fluid && i < depth.size(); ++i) {
    const double sv = -rho0 * gn * depth[i];  // compression negative
    double sigma[6];
    for (int a = 0; a < 6; ++a) {
      const int r = pairs[a][0], c = pairs[a][1];
      sigma[a] = sv * (k0 * ((r == c ? 1.0 : 0.0) - u[r] * u[c]) + u[r] * u[c]);
    }
    (void)granular_->law().return_to_cone(sigma);
    for (int a = 0; a < 6; ++a) P.material[GranularFlow::stress + a].values[i] = sigma[a];
  }
}

void SphSystem::start_walls(double t) {
  ParticleArrays& P = p_;
  for (std::size_t k = 0; k < delayed_walls_.size(); ++k) {
    const SphSetup::DelayedWalls& d = delayed_walls_[k];
    if (walls_started_[k] || t < d.start_time) continue;
    walls_started_[k] = 1;
    for (std::size_t w = P.fluid; w < P.size(); ++w)
      if (P.id[w] >= d.id_begin && P.id[w] < d.id_end) P.wx[w] = d.velocity[0], P.wy[w] = d.velocity[1], P.wz[w] = d.velocity[2];
  }
}

void SphSystem::drift(double dt) {
  ParticleArrays& P = p_;
  const long nf = static_cast<long>(P.fluid), n = static_cast<long>(P.size());
  const Real3 lo = domain_.min, hi = domain_.max;
  const Bool3 per = domain_.periodic;
  double* pos[3] = {P.x.data(), P.y.data(), P.z.data()};
  const double* vel[3] = {P.vx.data(), P.vy.data(), P.vz.data()};
  // x + dt v along axis a, wrapped back into the domain on a periodic axis.
  auto moved = [&](int a, double x, double v) {
    double y = x + dt * v;
    if (per[a]) {
      const double len = hi[a] - lo[a];
      if (y >= hi[a]) y -= len;
      else if (y < lo[a]) y += len;
    }
    return y;
  };
  // A particle wrapped along a periodic axis that the body force has a component on jumps in
  // potential energy by m g_a L: the budget books that jump (periodic_wrap_energy), so that its
  // potential stays continuous.
  bool book_wrap = false;
  for (int a = 0; a < 3; ++a) book_wrap = book_wrap || (budget_ && per[a] && body_[a] != 0.0);
  if (book_wrap) wrap_scratch_.assign(static_cast<std::size_t>(nf), 0.0);
  double* wrap = wrap_scratch_.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < nf; ++i)
    for (int a = 0; a < 3; ++a) {
      const double y = moved(a, pos[a][i], vel[a][i]);
      if (book_wrap && per[a]) wrap[i] += P.mass[i] * body_[a] * (y - (pos[a][i] + dt * vel[a][i]));
      pos[a][i] = y;
    }
  if (book_wrap) wrap_energy_ += pairwise_sum(wrap_scratch_);
  // Wall particles move with their prescribed velocity (a piston, a moving plate); walls at
  // rest stay exactly where they are.
  const double* wv[3] = {P.wx.data(), P.wy.data(), P.wz.data()};
#pragma omp parallel for schedule(static) if (n - nf > parallel_loop_min)
  for (long i = nf; i < n; ++i) {
    if (P.id[i] >= carried_begin_ && P.id[i] < carried_end_) continue;  // their structure moves them
    for (int a = 0; a < 3; ++a)
      if (wv[a][i] != 0.0) pos[a][i] = moved(a, pos[a][i], wv[a][i]);
  }
}

std::size_t SphSystem::remove_outside() {
  ParticleArrays& P = p_;
  const std::size_t nf = P.fluid;
  const Real3 lo = domain_.min, hi = domain_.max;
  const Bool3 per = domain_.periodic;
  if (per[0] && per[1] && per[2]) return 0;  // no closed side to leave through
  const double* pos[3] = {P.x.data(), P.y.data(), P.z.data()};
  auto outside = [&](std::size_t i) {
    bool o = false;
    for (int a = 0; a < 3; ++a) o = o || (!per[a] && (pos[a][i] < lo[a] || pos[a][i] > hi[a]));
    return o;
  };
  // A read-only scan first: most steps nothing leaves, and then nothing is written. In parallel,
  // for the first one that left (the smallest index, whatever the thread count).
  long first_out = static_cast<long>(nf);
#pragma omp parallel for schedule(static) reduction(min : first_out) if (nf > parallel_loop_min)
  for (long i = 0; i < static_cast<long>(nf); ++i)
    if (outside(static_cast<std::size_t>(i))) first_out = std::min(first_out, i);
  const std::size_t first = static_cast<std::size_t>(first_out);
  if (first == nf) return 0;
  std::size_t out = 0;
  gone_.assign(nf, 0);
  for (std::size_t i = first; i < nf; ++i) {
    if (!outside(i)) continue;
    gone_[i] = 1;
    ++out;
    // Booked in particle order (a fixed order, whatever the thread count), as energy() sums them.
    removed_mass_ += P.mass[i];
    removed_energy_ += kinetic_energy(i) + potential_energy(i) + stored_energy(i);
  }
  // The per-fluid arrays that outlive the rates follow the particles: the contact records
  // (friction of the next kicks) and the budget's powers (integrated after the step).
  if (contact_) contact_->remove_particles(gone_);
  for (auto* v : {&work_.power_visc, &work_.power_av, &work_.power_delta, &work_.power_wall})
    if (v->size() == nf) erase_flagged(*v, gone_);
  P.remove_fluid(gone_);
  removed_ += out;
  return out;
}

void SphSystem::reorder() {
  // Permute into cell order within the fluid and the wall blocks; ids travel along.
  grid_.build(p_.x.data(), p_.y.data(), p_.z.data(), p_.size());
  std::vector<std::uint32_t>& order = reorder_;  // reused: no allocation in the step loop
  order.clear();
  for (std::uint32_t q : grid_.sorted())
    if (q < p_.fluid) order.push_back(q);
  for (std::uint32_t q : grid_.sorted())
    if (q >= p_.fluid) order.push_back(q);
  p_.permute(order, scratch_, scratch_id_);
  if (contact_) contact_->permute(order, p_.fluid);
}

std::size_t SphSystem::first_bad_particle() const {
  const ParticleArrays& P = p_;
  const double lo = params_.density_min_ratio * eos().reference_density();
  const double hi = params_.density_max_ratio * eos().reference_density();
  // Checked every step: in parallel, for the smallest bad index (the same on any thread count).
  const long nf = static_cast<long>(P.fluid);
  long first = nf;
#pragma omp parallel for schedule(static) reduction(min : first) if (nf > parallel_loop_min)
  for (long i = 0; i < nf; ++i) {
    const bool finite = std::isfinite(P.x[i]) && std::isfinite(P.y[i]) && std::isfinite(P.z[i]) &&
                        std::isfinite(P.vx[i]) && std::isfinite(P.vy[i]) && std::isfinite(P.vz[i]) &&
                        std::isfinite(P.rho[i]) && std::isfinite(P.p[i]);
    if (!finite || P.rho[i] < lo || P.rho[i] > hi || !eos().admissible(P.rho[i])) first = std::min(first, i);
  }
  return first < nf ? static_cast<std::size_t>(first) : P.size();
}

std::string SphSystem::describe(std::size_t i) const {
  const ParticleArrays& P = p_;
  char b[512];
  std::snprintf(b, sizeof b,
                "particle %lld at (%.6g, %.6g, %.6g) m: velocity (%.6g, %.6g, %.6g) m/s, density %.6g kg/m^3 "
                "(allowed %.6g to %.6g by [sph] density_min_ratio/density_max_ratio), pressure %.6g Pa",
                static_cast<long long>(P.id[i]), P.x[i], P.y[i], P.z[i], P.vx[i], P.vy[i], P.vz[i], P.rho[i],
                params_.density_min_ratio * eos().reference_density(),
                params_.density_max_ratio * eos().reference_density(), P.p[i]);
  return b;
}

double SphSystem::viscous_power() const {
  // Called every step for E_V: inviscid flows skip it, and the buffer is reused.
  const ParticleArrays& P = p_;
  const std::size_t nf = P.fluid;
  if (max_mu_ == 0.0) return 0.0;
  std::vector<double>& power = diag_[0];
  power.resize(nf);
  for (std::size_t i = 0; i < nf; ++i) power[i] = P.mass[i] / P.rho[i] * P.mu[i] * P.shear_rate[i] * P.shear_rate[i];
  return pairwise_sum(power);
}

SphDiagnostics SphSystem::diagnostics() const {
  const ParticleArrays& P = p_;
  const std::size_t nf = P.fluid;
  std::vector<double>&ke = diag_[1], &mom = diag_[2], &mass = diag_[3], &speed = diag_[4];
  ke.resize(nf), mom.resize(nf), mass.resize(nf), speed.resize(nf);
  double vmax = 0.0;
  for (std::size_t i = 0; i < nf; ++i) {
    const double v2 = P.vx[i] * P.vx[i] + P.vy[i] * P.vy[i] + P.vz[i] * P.vz[i];
    ke[i] = 0.5 * P.mass[i] * v2;
    mom[i] = P.mass[i] * P.vx[i];
    mass[i] = P.mass[i];
    speed[i] = P.mass[i] * std::sqrt(v2);
    vmax = std::max(vmax, std::sqrt(v2));
  }
  SphDiagnostics d;
  if (sleep_)
    for (std::size_t i = 0; i < nf; ++i) d.asleep += P.material[asleep_field_].values[i] != 0.0 ? 1 : 0;
  d.kinetic_energy = pairwise_sum(ke);
  d.viscous_power = viscous_power();
  const double total_mass = pairwise_sum(mass);
  d.mean_vx = total_mass > 0.0 ? pairwise_sum(mom) / total_mass : 0.0;
  d.mean_speed = total_mass > 0.0 ? pairwise_sum(speed) / total_mass : 0.0;
  d.max_speed = vmax;
  // Spray: particles with no other fluid particle within the support. Their density follows the
  // continuity equation (no kernel sum to empty), so they stay in the density band; counted here.
  // (An integer count: the same on any thread count.)
  lone_grid_.build(P.x.data(), P.y.data(), P.z.data(), nf);
  const double* x = P.x.data();
  const double* y = P.y.data();
  const double* z = P.z.data();
  const long n = static_cast<long>(nf);
  long isolated = 0;
#pragma omp parallel for schedule(static) reduction(+ : isolated)
  for (long i = 0; i < n; ++i)
    isolated += lone_grid_.has_other_within(static_cast<std::uint32_t>(i), x[i], y[i], z[i], x, y, z) ? 0 : 1;
  d.isolated += static_cast<decltype(d.isolated)>(isolated);
  return d;
}

MeshFields SphSystem::mesh_fields() const {
  const ParticleArrays& P = p_;
  const std::size_t n = P.size();
  MeshFields m;
  m.topology = "Polyvertex";
  m.nodes_per_cell = 1;
  m.cells.resize(n);
  std::vector<double> kind(n), id(n);
  for (std::size_t i = 0; i < n; ++i) {
    kind[i] = i < P.fluid ? 0.0 : (P.id[i] >= carried_begin_ && P.id[i] < carried_end_) ? 2.0 : 1.0;
    id[i] = static_cast<double>(P.id[i]);
    m.cells[i] = static_cast<long>(i);
  }
  // The fields the list marks for snapshots: position as the points, vectors from their
  // components, scalars as they are.
  for (const auto& f : particle_fields()) {
    if (!(f.use & field_snapshot) || (f.energy_eos_only && !energy_)) continue;
    const std::vector<double>& v = P.*f.member;
    if (f.component < 0) {
      m.node_fields.push_back({f.name, v});
      continue;
    }
    std::vector<double>* target = nullptr;
    if (std::string(f.name) == "position") {
      target = &m.positions;
    } else {
      if (f.component == 0) m.node_vectors.push_back({f.name, std::vector<double>(3 * n)});
      target = &m.node_vectors.back().second;
    }
    target->resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) (*target)[3 * i + f.component] = v[i];
  }
  for (const auto& f : P.material)  // the flow material's own fields, as scalars
    if (f.spec.use & field_snapshot) m.node_fields.push_back({f.spec.name, f.values});
  m.node_fields.push_back({"wall", std::move(kind)});
  m.node_fields.push_back({"id", std::move(id)});
  return m;
}

}  // namespace sphfdem
