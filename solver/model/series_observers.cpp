#include "model/series_observers.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace sphfdem {

namespace {

// time, step, the flow's kinetic energy, speeds, viscous power and E_V (the paper's viscous
// dissipation, Fig. 12a, by the trapezoidal rule on the viscous power), particle count, volumes.
class FlowObserver final : public SeriesObserver {
 public:
  explicit FlowObserver(const SphSystem& sph) : sph_(sph), power_before_(sph.viscous_power()) {}
  void columns(std::vector<std::string>& c) const override {
    for (const char* name : {"time [s]", "dt [s]", "kinetic_energy [J]", "max_speed [m/s]", "mean_speed [m/s]",
                             "mean_vx [m/s]", "viscous_power [W]", "viscous_dissipation [J]", "fluid_particles",
                             "isolated_particles", "inflow_volume [m^3]",
                             "released_volume [m^3]", "removed_particles", "removed_mass [kg]"})
      c.push_back(name);
    if (sph_.sleeping_deposits()) c.push_back("sleeping_particles");
  }
  void values(const SeriesRow& r, std::vector<double>& v) override {
    const SphDiagnostics& d = r.flow;
    v.insert(v.end(), {r.t, r.dt, d.kinetic_energy, d.max_speed, d.mean_speed, d.mean_vx, d.viscous_power, dissipated_,
                       static_cast<double>(sph_.particles().fluid), static_cast<double>(d.isolated),
                       sph_.inflow_volume(r.t), sph_.released_volume(),
                       static_cast<double>(sph_.removed_particles()), sph_.removed_mass()});
    if (sph_.sleeping_deposits()) v.push_back(static_cast<double>(d.asleep));
  }
  void after_step(double dt) override {
    const double power = sph_.viscous_power();
    dissipated_ += 0.5 * dt * (power_before_ + power);
    power_before_ = power;
  }
  double dissipated() const { return dissipated_; }
  void save_state(StateArchive& a, const std::string& prefix) const override {
    a.put_real(prefix + "power_before", power_before_);
    a.put_real(prefix + "dissipated", dissipated_);
  }
  void restore_state(const StateArchive& a, const std::string& prefix) override {
    power_before_ = a.real(prefix + "power_before");
    dissipated_ = a.real(prefix + "dissipated");
  }

 private:
  const SphSystem& sph_;
  double power_before_ = 0.0, dissipated_ = 0.0;
};

bool is_surface(const ParticleSurfaceContact* contact, const std::string& name) {
  if (contact)
    for (std::size_t k = 0; k < contact->surfaces(); ++k)
      if (contact->surface(k).name == name) return true;
  return false;
}

// The force the flow exerts on each contact surface (the impact force), with the reactions of
// the wall particles a surface's structure carries; the contacts; and E_f, the frictional work.
class SurfaceObserver final : public SeriesObserver {
 public:
  explicit SurfaceObserver(const SphSystem& sph)
      : sph_(sph), contact_(*sph.surface_contact()), impulse_(contact_.surfaces(), Vec3::Zero()) {
    for (std::size_t k = 0; k < contact_.surfaces(); ++k) normal_before_.push_back(contact_.surface_normal_force(k));
  }
  void columns(std::vector<std::string>& c) const override {
    for (std::size_t k = 0; k < contact_.surfaces(); ++k)
      for (const char* axis : {"x", "y", "z"}) c.push_back("force_" + contact_.surface(k).name + "_" + axis + " [N]");
    for (std::size_t k = 0; k < contact_.surfaces(); ++k)
      for (const char* axis : {"x", "y", "z"}) c.push_back("impulse_" + contact_.surface(k).name + "_" + axis + " [N s]");
    c.push_back("surface_contacts");
    c.push_back("frictional_work [J]");
  }
  void values(const SeriesRow&, std::vector<double>& v) override {
    for (std::size_t k = 0; k < contact_.surfaces(); ++k) {
      Vec3 f = contact_.surface_force(k);
      for (std::size_t g = 0; g < sph_.wall_groups(); ++g)
        if (sph_.wall_group_name(g) == contact_.surface(k).name) f += sph_.wall_group_force(g);
      v.insert(v.end(), {f.x(), f.y(), f.z()});
    }
    // The contact's impulse on each surface since the start, summed over every step: its change
    // over a window is the window's mean force times its length, exactly, where the rows'
    // instantaneous forces sample a ringing contact (penalty and friction; wall particles of
    // the same name are not in it).
    for (const Vec3& j : impulse_) v.insert(v.end(), {j.x(), j.y(), j.z()});
    v.push_back(static_cast<double>(contact_.contacts()));
    v.push_back(contact_.frictional_work());
  }
  void after_step(double dt) override {
    for (std::size_t k = 0; k < contact_.surfaces(); ++k) {
      const Vec3 now = contact_.surface_normal_force(k);
      impulse_[k] += 0.5 * dt * (normal_before_[k] + now) + contact_.surface_friction_impulse(k);
      normal_before_[k] = now;
    }
  }
  void save_state(StateArchive& a, const std::string& prefix) const override {
    a.put_raw(prefix + "impulse", impulse_);
    a.put_raw(prefix + "normal_before", normal_before_);
  }
  void restore_state(const StateArchive& a, const std::string& prefix) override {
    a.raw_into(prefix + "impulse", impulse_);
    a.raw_into(prefix + "normal_before", normal_before_);
    SPHFDEM_REQUIRE(input, impulse_.size() == contact_.surfaces() && normal_before_.size() == contact_.surfaces(),
                    a.source << ": " << impulse_.size() << " contact surfaces; this scene has " << contact_.surfaces());
  }

 private:
  const SphSystem& sph_;
  const ParticleSurfaceContact& contact_;
  std::vector<Vec3> impulse_, normal_before_;
};

// Wall boxes that report it: the flow's force on their particles. A wall group named as a
// contact surface (the structure's boundary particles) adds to that surface's columns instead.
class WallGroupObserver final : public SeriesObserver {
 public:
  explicit WallGroupObserver(const SphSystem& sph) : sph_(sph) {}
  void columns(std::vector<std::string>& c) const override {
    for (std::size_t g = 0; g < sph_.wall_groups(); ++g)
      if (!is_surface(sph_.surface_contact(), sph_.wall_group_name(g)))
        for (const char* axis : {"x", "y", "z"}) c.push_back("force_" + sph_.wall_group_name(g) + "_" + axis + " [N]");
  }
  void values(const SeriesRow&, std::vector<double>& v) override {
    for (std::size_t g = 0; g < sph_.wall_groups(); ++g)
      if (!is_surface(sph_.surface_contact(), sph_.wall_group_name(g))) {
        const Vec3 f = sph_.wall_group_force(g);
        v.insert(v.end(), {f.x(), f.y(), f.z()});
      }
  }

 private:
  const SphSystem& sph_;
};

// The blocks' energies, failed interfaces and the substeps of the last step.
class StructureObserver final : public SeriesObserver {
 public:
  explicit StructureObserver(const CoupledStepper& stepper) : stepper_(stepper) {}
  void columns(std::vector<std::string>& c) const override {
    for (const char* name : {"structure_kinetic [J]", "structure_strain [J]", "structure_potential [J]",
                             "fracture_energy [J]", "failed_interfaces", "substeps"})
      c.push_back(name);
  }
  void values(const SeriesRow& r, std::vector<double>& v) override {
    const auto& se = r.structure;
    v.insert(v.end(), {se[0], se[1], se[2], se[3], static_cast<double>(stepper_.structure()->removed_interfaces()),
                       static_cast<double>(stepper_.substeps())});
  }

 private:
  const CoupledStepper& stepper_;
};

// The energy budget: the state terms, then the dissipations and works integrated over the steps
// (powers at the rates, by the trapezoidal rule). Imbalance: the change of the mechanical energy
// plus everything taken out of it, less the work put in. Scale: the sum of every term's change,
// the energy that moved.
class BudgetObserver final : public SeriesObserver {
 public:
  explicit BudgetObserver(SphSystem& sph) : sph_(sph), power_before_(sph.energy(false)) {}
  void columns(std::vector<std::string>& c) const override {
    for (const char* name : {"fluid_kinetic [J]", "fluid_potential [J]", "fluid_internal [J]", "contact_springs [J]",
                             "viscous_dissipation_discrete [J]", "artificial_viscosity_dissipation [J]",
                             "density_diffusion_work [J]", "boundary_work [J]", "dashpot_dissipation [J]",
                             "inflow_work [J]", "outflow_energy [J]"})
      c.push_back(name);
    // A soil's plastic work and the dynamic relaxation's damping: only where the scene has them.
    if (sph_.soil()) c.push_back("plastic_dissipation [J]");
    if (sph_.velocity_damping() > 0.0) c.push_back("damping_dissipation [J]");
    if (sph_.wall_friction()) c.push_back("wall_friction_work [J]");
    if (sph_.periodic_body_force()) c.push_back("periodic_wrap_energy [J]");
    if (sph_.sleeping_deposits()) c.push_back("sleep_dissipation [J]");
    c.push_back("energy_imbalance [J]");
    c.push_back("energy_scale [J]");
  }
  void values(const SeriesRow& r, std::vector<double>& v) override {
    const SphEnergy E = sph_.energy();
    const std::vector<double> terms = budget_terms(E, r.structure);
    if (state0_.empty()) state0_ = terms;
    SPHFDEM_REQUIRE(input, state0_.size() == terms.size(),
                    "the energy budget's start (" << state0_.size() << " terms, from a checkpoint) does not match this build's "
                    << terms.size() << " terms: restart with the build that wrote the checkpoint");
    double imbalance = 0.0, moved = 0.0;
    for (std::size_t k = 0; k < terms.size(); ++k) {
      imbalance += terms[k] - state0_[k];
      moved += std::fabs(terms[k] - state0_[k]);
    }
    scale_ = std::max(scale_, moved);
    v.insert(v.end(), {E.kinetic, E.potential, E.internal, E.contact_springs, -viscous_, -artificial_, diffusion_,
                       boundary_, dashpot_, sph_.inflow_work(), sph_.removed_energy()});
    if (sph_.soil()) v.push_back(sph_.plastic_dissipation());
    if (sph_.velocity_damping() > 0.0) v.push_back(damping_);
    if (sph_.wall_friction()) v.push_back(sph_.wall_frictional_work());
    if (sph_.periodic_body_force()) v.push_back(sph_.periodic_wrap_energy());
    if (sph_.sleeping_deposits()) v.push_back(sph_.sleep_dissipation());
    v.insert(v.end(), {imbalance, scale_});
  }
  void after_step(double dt) override {
    const SphEnergy E = sph_.energy(false);
    const SphEnergy& b = power_before_;
    viscous_ += 0.5 * dt * (b.viscous_power + E.viscous_power) + sph_.take_implicit_viscous_work();
    artificial_ += 0.5 * dt * (b.artificial_power + E.artificial_power);
    diffusion_ += 0.5 * dt * (b.diffusion_power + E.diffusion_power);
    boundary_ += 0.5 * dt * (b.boundary_power + E.boundary_power);
    dashpot_ += 0.5 * dt * (b.dashpot_power + E.dashpot_power);
    damping_ += 0.5 * dt * (b.damping_power + E.damping_power);
    power_before_ = E;
  }
  void save_state(StateArchive& a, const std::string& prefix) const override {
    const SphEnergy& b = power_before_;
    a.put(prefix + "power_before",
          std::vector<double>{b.kinetic, b.potential, b.internal, b.contact_springs, b.viscous_power, b.artificial_power,
                              b.diffusion_power, b.boundary_power, b.dashpot_power, b.damping_power});
    a.put(prefix + "integrals", std::vector<double>{viscous_, artificial_, diffusion_, boundary_, dashpot_, scale_, damping_});
    a.put(prefix + "state0", std::span<const double>(state0_));
  }
  void restore_state(const StateArchive& a, const std::string& prefix) override {
    const std::vector<double> b = a.doubles(prefix + "power_before"), i = a.doubles(prefix + "integrals");
    SPHFDEM_REQUIRE(input, b.size() == 10 && i.size() == 7, a.source << ": the energy budget's record has another layout");
    power_before_ = {b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9]};
    viscous_ = i[0], artificial_ = i[1], diffusion_ = i[2], boundary_ = i[3], dashpot_ = i[4], scale_ = i[5];
    damping_ = i[6];
    state0_ = a.doubles(prefix + "state0");
  }

 private:
  // Terms of the budget that change the mechanical energy, in the order of the columns.
  std::vector<double> budget_terms(const SphEnergy& E, const std::array<double, 4>& se) const {
    const double friction = sph_.surface_contact() ? sph_.surface_contact()->frictional_work() : 0.0;
    std::vector<double> t{E.kinetic, E.potential, E.internal, E.contact_springs, se[0], se[1], se[2], se[3],
                          -viscous_, -artificial_, -diffusion_, -boundary_, dashpot_, friction, -sph_.inflow_work(),
                          sph_.removed_energy(), sph_.plastic_dissipation(), damping_, sph_.wall_frictional_work(),
                          sph_.periodic_wrap_energy()};
    if (sph_.sleeping_deposits()) t.push_back(sph_.sleep_dissipation());  // a term only where it can be nonzero
    return t;
  }
  SphSystem& sph_;
  SphEnergy power_before_;
  double viscous_ = 0, artificial_ = 0, diffusion_ = 0, boundary_ = 0, dashpot_ = 0, scale_ = 0, damping_ = 0;
  std::vector<double> state0_;
};

}  // namespace

std::vector<std::unique_ptr<SeriesObserver>> sph_series_observers(SphSystem& sph, const CoupledStepper& stepper) {
  std::vector<std::unique_ptr<SeriesObserver>> o;
  o.push_back(std::make_unique<FlowObserver>(sph));
  if (sph.surface_contact()) o.push_back(std::make_unique<SurfaceObserver>(sph));
  o.push_back(std::make_unique<WallGroupObserver>(sph));
  if (stepper.structure()) o.push_back(std::make_unique<StructureObserver>(stepper));
  if (sph.surface_contact() || sph.wall_friction()) o.push_back(std::make_unique<BudgetObserver>(sph));
  return o;
}

double viscous_dissipation(const std::vector<std::unique_ptr<SeriesObserver>>& observers) {
  return dynamic_cast<const FlowObserver&>(*observers.at(0)).dissipated();
}

}  // namespace sphfdem
