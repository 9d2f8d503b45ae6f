#include "scene/scene.hpp"

#include "scene/scene_bindings.hpp"

namespace sphfdem {

const SectionBinding<RunParams>& run_binding() {
  static const auto binding = [] {
    SectionBinding<RunParams> b("run", "time span, step control and threads of a run");
    b.text("name", &RunParams::name, std::string(), "name of the run in outputs; empty: the scene file's stem")
        .real("end_time", &RunParams::end_time, "s", Range::positive(), std::nullopt,
              "simulated time at which the run ends")
        .real("dt", &RunParams::dt, "s", Range::non_negative(), 0.0,
              "fixed time step; 0: dt_safety times the stable-step estimate (Eq. 32)")
        .real("dt_safety", &RunParams::dt_safety, "1", Range::left_open(0.0, 1.0), 0.9,
              "fraction of the stable-step estimate used when dt = 0")
        .boolean("allow_unstable_dt", &RunParams::allow_unstable_dt, false,
                 "accept a fixed dt above the stable-step estimate (stability studies only)")
        .integer("threads", &RunParams::threads, "1", Range::at_least(0), 0L,
                 "OpenMP threads; 0: all cores; results are bit-identical for any count")
        .integer("max_steps", &RunParams::max_steps, "1", Range::at_least(1), 100000000L,
                 "upper bound on the number of steps, a guard against runaway runs")
        .real("displacement_limit", &RunParams::displacement_limit, "m", Range::positive(), 1.0e3,
              "a displacement larger than this counts as an instability (exit code 3)");
    return b;
  }();
  return binding;
}

const SectionBinding<OutputParams>& output_binding() {
  static const auto binding = [] {
    SectionBinding<OutputParams> b("output", "what is written and how often");
    b.real("series_interval", &OutputParams::series_interval, "s", Range::non_negative(), 0.0,
           "sampling interval of the CSV time series; 0: every step")
        .real("snapshot_interval", &OutputParams::snapshot_interval, "s", Range::non_negative(), 0.0,
              "interval of HDF5/XDMF snapshots; 0: initial and final states only")
        .boolean("snapshots", &OutputParams::snapshots, true, "write HDF5 snapshots with an XDMF index");
    return b;
  }();
  return binding;
}

const SectionBinding<SpringMassParams>& spring_mass_binding() {
  static const auto binding = [] {
    SectionBinding<SpringMassParams> b("spring_mass",
                                       "a point mass on a linear spring to a fixed anchor, along x");
    b.real("mass", &SpringMassParams::mass, "kg", Range::positive(), std::nullopt, "the point mass")
        .real("stiffness", &SpringMassParams::stiffness, "N/m", Range::positive(), std::nullopt,
              "spring stiffness")
        .real("initial_displacement", &SpringMassParams::initial_displacement, "m", Range::any(), 0.01,
              "displacement of the mass at t = 0")
        .real("initial_velocity", &SpringMassParams::initial_velocity, "m/s", Range::any(), 0.0,
              "velocity of the mass at t = 0");
    return b;
  }();
  return binding;
}

const SectionBinding<BarParams>& bar_binding() {
  static const auto binding = [] {
    SectionBinding<BarParams> b("bar",
                                "1D linear-elastic bar of 2-node lumped-mass elements, axial motion");
    b.real("length", &BarParams::length, "m", Range::positive(), std::nullopt, "bar length")
        .real("area", &BarParams::area, "m^2", Range::positive(), 1.0e-4, "cross-section area")
        .real("density", &BarParams::density, "kg/m^3", Range::positive(), std::nullopt, "mass density")
        .real("youngs_modulus", &BarParams::youngs_modulus, "Pa", Range::positive(), std::nullopt,
              "Young's modulus")
        .integer("elements", &BarParams::elements, "1", Range::closed(1, 1e7), std::nullopt,
                 "number of equal elements")
        .choice("fixed_end", &BarParams::fixed_end, {"left", "right", "both", "none"}, std::string("left"),
                "which ends are held fixed")
        .choice("initial_displacement", &BarParams::initial_displacement, {"random", "first_mode", "file"},
                std::string("random"),
                "initial displacement field: seeded random (excites every mode), the first mode, or a file")
        .real("amplitude", &BarParams::amplitude, "m", Range::positive(), 1.0e-3,
              "largest initial displacement for random and first_mode")
        .integer("seed", &BarParams::seed, "1", Range::at_least(0), 1L, "seed of the random initial field")
        .path("initial_file", &BarParams::initial_file,
              "CSV with one displacement (m) per node, left to right; with initial_displacement = \"file\"");
    return b;
  }();
  return binding;
}

const SectionBinding<MaterialParams>& material_binding() {
  static const auto binding = [] {
    SectionBinding<MaterialParams> b("material", "equation of state of the flowing material (Eq. 13-20)");
    b.choice("eos", &MaterialParams::eos, {"us_up"}, std::string("us_up"),
             "equation of state: us_up is the linear Us-Up Mie-Grueneisen form (Eq. 20)")
        .real("reference_density", &MaterialParams::reference_density, "kg/m^3", Range::positive(),
              std::nullopt, "rho0, density at zero pressure")
        .real("sound_speed", &MaterialParams::sound_speed, "m/s", Range::positive(), std::nullopt,
              "c0, bulk sound speed at rest (Eq. 19)")
        .real("us_up_slope", &MaterialParams::us_up_slope, "1", Range::closed(0.0, 10.0), std::nullopt,
              "s, slope of the shock-speed/particle-speed line Us = c0 + s Up (Eq. 19)")
        .real("gruneisen_gamma0", &MaterialParams::gruneisen_gamma0, "1", Range::closed(0.0, 10.0), 0.0,
              "Gamma0, Grueneisen ratio at the reference density (Eq. 15)");
    return b;
  }();
  return binding;
}

std::vector<SectionSchema> scene_schema() {
  return {run_binding().schema(), output_binding().schema(), spring_mass_binding().schema(),
          bar_binding().schema(), material_binding().schema()};
}

std::string Scene::where(const std::string& section_key) const {
  auto it = lines.find(section_key);
  const int line = it != lines.end() ? it->second : 0;
  return file.string() + ":" + std::to_string(line) + ": ";
}

}  // namespace sphfdem
