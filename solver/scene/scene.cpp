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
        .boolean("snapshots", &OutputParams::snapshots, true, "write HDF5 snapshots with an XDMF index")
        .real("checkpoint_interval", &OutputParams::checkpoint_interval, "s", Range::non_negative(), 0.0,
              "simulated time between checkpoints, written at the first step end at or past each multiple into "
              "<out>/checkpoints/ (the newest two kept) for `sphfdem run SCENE --restart <out>`; steps are not "
              "clipped onto them, so the results are those of a run without; 0: none by simulated time")
        .real("checkpoint_wall_interval", &OutputParams::checkpoint_wall_interval, "s", Range::non_negative(), 0.0,
              "wall-clock time between checkpoints (as checkpoint_interval); when they are written depends on the "
              "machine, the results do not; 0: none by wall-clock time");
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
        .choice("fixed_end", &BarParams::fixed_end,
                {{"left", BarFixedEnd::left}, {"right", BarFixedEnd::right}, {"both", BarFixedEnd::both}, {"none", BarFixedEnd::none}},
                BarFixedEnd::left,
                "which ends are held fixed")
        .choice("initial_displacement", &BarParams::initial_displacement,
                {{"random", BarInitialDisplacement::random}, {"first_mode", BarInitialDisplacement::first_mode},
                 {"file", BarInitialDisplacement::file}},
                BarInitialDisplacement::random,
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
    b.choice("eos", &MaterialParams::eos, {{"us_up", EosModel::us_up}, {"tait", EosModel::tait}}, EosModel::us_up,
             "equation of state: us_up, the linear Us-Up Mie-Grueneisen form (Eq. 20); tait, weakly compressible water")
        .real("reference_density", &MaterialParams::reference_density, "kg/m^3", Range::positive(),
              std::nullopt, "rho0, density at zero pressure")
        .real("sound_speed", &MaterialParams::sound_speed, "m/s", Range::non_negative(), 0.0,
              "c0, bulk sound speed at rest (Eq. 19); required, except with rheology = drucker_prager, whose "
              "signal speed is the elastic law's P-wave speed sqrt((K + 4 G / 3) / rho0)")
        .real("us_up_slope", &MaterialParams::us_up_slope, "1", Range::closed(0.0, 10.0), 0.0,
              "s, slope of the shock-speed/particle-speed line Us = c0 + s Up (Eq. 19); required with eos = us_up")
        .real("gruneisen_gamma0", &MaterialParams::gruneisen_gamma0, "1", Range::closed(0.0, 10.0), 0.0,
              "Gamma0, Grueneisen ratio at the reference density (Eq. 15)")
        .real("tait_gamma", &MaterialParams::tait_gamma, "1", Range::closed(1.0, 15.0), 7.0,
              "exponent of the Tait EOS p = B ((rho/rho0)^gamma - 1), B = rho0 c0^2 / gamma")
        .real("background_pressure", &MaterialParams::background_pressure, "Pa", Range::any(), 0.0,
              "constant added to the EOS pressure (keeps SPH particles apart in flows with free tension)")
        .choice("rheology", &MaterialParams::rheology,
                {{"newtonian", RheologyModel::newtonian},
                 {"bingham", RheologyModel::bingham},
                 {"drucker_prager", RheologyModel::drucker_prager}},
                RheologyModel::newtonian,
                "shear behaviour: newtonian; bingham = Eq. 21 (Herschel-Bulkley, regularised by eta0); drucker_prager "
                "= an elastic-perfectly plastic soil with a stress tensor per particle (Bui et al. 2008), for sand "
                "that can rest on a slope")
        .real("dynamic_viscosity", &MaterialParams::dynamic_viscosity, "Pa s", Range::non_negative(), 1.0e-3,
              "viscosity of a newtonian material")
        .real("yield_stress", &MaterialParams::yield_stress, "Pa", Range::non_negative(), 0.0,
              "tau0 of Eq. 21")
        .real("eta0", &MaterialParams::eta0, "Pa s", Range::non_negative(), 0.0,
              "eta0 of Eq. 21, the viscosity below the yield stress; required with rheology = bingham")
        .real("consistency", &MaterialParams::consistency, "Pa s^n", Range::non_negative(), 0.0,
              "k of Eq. 21, the consistency above the yield stress; required with rheology = bingham")
        .real("flow_index", &MaterialParams::flow_index, "1", Range::closed(0.1, 3.0), 1.0,
              "n of the Herschel-Bulkley law above the yield stress (Eq. 21 has n = 1)")
        .real("friction_angle", &MaterialParams::friction_angle, "deg", Range::closed(0.0, 60.0), 0.0,
              "with rheology = bingham: yield stress yield_stress + max(p, 0) tan(friction_angle) (Mohr-Coulomb, "
              "as Moriguchi et al. 2009 for dry sand); 0: Eq. 21 as it stands. With rheology = drucker_prager: the "
              "Mohr-Coulomb friction angle phi the cone is matched to")
        .real("youngs_modulus", &MaterialParams::youngs_modulus, "Pa", Range::non_negative(), 0.0,
              "E of the elastic law; required with rheology = drucker_prager")
        .real("poisson_ratio", &MaterialParams::poisson_ratio, "1", Range::closed(0.0, 0.49), 0.3,
              "nu of the elastic law (rheology = drucker_prager)")
        .real("cohesion", &MaterialParams::cohesion, "Pa", Range::non_negative(), 0.0,
              "Mohr-Coulomb cohesion c (rheology = drucker_prager)")
        .real("dilatancy_angle", &MaterialParams::dilatancy_angle, "deg", Range::closed(0.0, 60.0), 0.0,
              "psi of the plastic potential, 0 <= psi <= friction_angle; 0: no plastic volume change "
              "(rheology = drucker_prager)")
        .choice("cone_match", &MaterialParams::cone_match,
                {{"plane_strain", ConeMatch::plane_strain},
                 {"outer_cone", ConeMatch::outer_cone},
                 {"inner_cone", ConeMatch::inner_cone}},
                ConeMatch::plane_strain,
                "how the Drucker-Prager cone is fitted to Mohr-Coulomb: plane_strain (Bui et al. 2008 Eq. 24), or "
                "through the pyramid's compression (outer) or extension (inner) edges")
        .choice("soil_density", &MaterialParams::soil_density,
                {{"constant", SoilDensity::constant}, {"continuity", SoilDensity::continuity}},
                SoilDensity::constant,
                "rheology = drucker_prager: a particle's density, and so its volume m / rho, stays rho0 (constant; the "
                "soil's elastic volume change is in its stress, under 1e-3 here) or follows the continuity equation "
                "(continuity: a cohesionless soil at its tension cut-off then dilates without limit, see "
                "verification/moriguchi_flume/README.md)")
        .real("artificial_stress", &MaterialParams::artificial_stress, "1", Range::closed(0.0, 2.0), 0.5,
              "epsilon of Gray et al. 2001's artificial stress against the tensile instability "
              "(rheology = drucker_prager); 0: none")
        .real("artificial_stress_exponent", &MaterialParams::artificial_stress_exponent, "1",
              Range::closed(1.0, 10.0), 2.55, "n of the artificial stress's weight (W_ij / W(dp))^n")
        .real("stress_diffusion", &MaterialParams::stress_diffusion, "1", Range::closed(0.0, 1.0), 0.0,
              "zeta of a diffusion of the stress tensor, the delta-SPH term applied to each stress component "
              "(after Feng et al. 2021, Comput. Geotech. 138:104356), zeta h c0 with c0 the P-wave speed "
              "(rheology = drucker_prager); 0: none");
    return b;
  }();
  return binding;
}

const SectionBinding<SphParams>& sph_binding() {
  static const auto binding = [] {
    SectionBinding<SphParams> b("sph", "smoothed particle hydrodynamics of the flowing material (Eq. 1-12)");
    b.real("dp", &SphParams::dp, "m", Range::positive(), std::nullopt, "particle spacing of the initial lattice")
        .real("h_over_dp", &SphParams::h_over_dp, "1", Range::closed(0.5, 4.0), 1.3,
              "smoothing length over dp; 1.3 gives about 74 neighbours in 3D (kernel support 2h)")
        .choice("kernel", &SphParams::kernel,
                {{"cubic_spline", KernelType::cubic_spline}, {"wendland_c2", KernelType::wendland_c2}},
                KernelType::wendland_c2,
                "kernel W of Eq. 1: cubic spline (Abaqus' default) or Wendland C2")
        .real("cfl", &SphParams::cfl, "1", Range::left_open(0.0, 1.0), 0.2,
              "acoustic step factor: dt <= cfl h / (c + |v|)")
        .real("force_factor", &SphParams::force_factor, "1", Range::left_open(0.0, 1.0), 0.25,
              "force step factor: dt <= force_factor sqrt(h / |a|)")
        .real("viscous_factor", &SphParams::viscous_factor, "1", Range::left_open(0.0, 1.0), 0.125,
              "viscous step factor: dt <= viscous_factor h^2 rho / mu")
        .real("artificial_viscosity", &SphParams::artificial_viscosity, "1", Range::closed(0.0, 5.0), 0.0,
              "alpha of Monaghan's artificial viscosity; 0 switches it off")
        .real("density_diffusion", &SphParams::density_diffusion, "1", Range::closed(0.0, 1.0), 0.0,
              "delta of the delta-SPH density diffusion (Molteni & Colagrossi 2009); 0 switches it off")
        .choice("density_diffusion_form", &SphParams::density_diffusion_form,
                {{"fourtakas", DensityDiffusionForm::fourtakas}, {"molteni", DensityDiffusionForm::molteni}},
                DensityDiffusionForm::fourtakas,
                "fourtakas: diffuse only the departure from the hydrostatic density of the body force (Fourtakas "
                "et al. 2019, one of DualSPHysics' density diffusion terms), so a column at rest stays at rest; "
                "molteni: the plain term, which diffuses the hydrostatic gradient itself and makes a free-surface "
                "column sink (use it when the body force is not balanced by pressure, e.g. a periodic channel)")
        .choice("viscosity_integration", &SphParams::viscosity_integration,
                {{"explicit", ViscosityIntegration::explicit_kicks}, {"implicit", ViscosityIntegration::implicit_euler}},
                ViscosityIntegration::explicit_kicks,
                "explicit: the viscous term in the kicks, with the step bounded by viscous_factor h^2 rho / mu; "
                "implicit: a backward-Euler viscous step after each step (BiCGSTAB), free of that bound, for "
                "viscosities far above what the flow's time scale needs (Eq. 21 with eta0 >> k); not with a "
                "[structure] or report_force walls yet")
        .real("implicit_tolerance", &SphParams::implicit_tolerance, "1", Range::left_open(0.0, 1e-3), 1e-10,
              "relative residual at which the implicit viscous solve stops")
        .integer("implicit_max_iterations", &SphParams::implicit_max_iterations, "1", Range::at_least(1), 2000L,
                 "iterations allowed to the implicit viscous solve of one velocity component; more is an "
                 "instability (exit code 3)")
        .choice("pair_viscosity", &SphParams::pair_viscosity,
                {{"harmonic", PairViscosity::harmonic}, {"pair_shear_rate", PairViscosity::pair_shear_rate}},
                PairViscosity::harmonic,
                "viscosity of a particle pair in Morris' viscous term: harmonic: the harmonic mean of the two "
                "particles' viscosities (the default); pair_shear_rate: the rheology evaluated at the pair's own shear "
                "rate (the mean of the two velocity gradients, rescaled to the pair's velocity difference; "
                "sph/pair_shear_rate.hpp), which follows a yield surface inside one dp: use it for eta0 >> k. Wall "
                "pairs take the fluid particle's viscosity either way")
        .real("velocity_damping", &SphParams::velocity_damping, "1/s", Range::non_negative(), 0.0,
              "zeta of a damping force -zeta v per unit mass on every flow particle: dynamic relaxation, to bring a "
              "state to rest (e.g. a soil under its own weight before a test); 0: none. It is not physics: keep it "
              "out of a flow's run")
        .real("sleep_speed", &SphParams::sleep_speed, "m/s", Range::non_negative(), 0.0,
              "sleeping deposits: a flow particle slower than this for sleep_time, with no faster awake neighbour, "
              "falls asleep (it stops; its density, pressure, viscosity and kernel corrections stay; its neighbours "
              "still feel it), and wakes when an awake neighbour within the kernel support moves faster than this or "
              "loads it (sleep_wake_layers); 0: off. Sleepers cost nothing where no awake particle is near. Not with "
              "a [structure], moving walls, implicit viscosity, pair_viscosity = pair_shear_rate, an energy EOS, a "
              "soil, or no body force yet")
        .real("sleep_time", &SphParams::sleep_time, "s", Range::non_negative(), 0.1,
              "how long a particle must stay slower than sleep_speed before it may fall asleep")
        .real("sleep_wake_layers", &SphParams::sleep_wake_layers, "1", Range::left_open(0.0, 1e6), 2.0,
              "a sleeper wakes when an awake neighbour's pressure departs from the sleeper's own, carried "
              "hydrostatically to the neighbour (p_i + rho0 g.(x_j - x_i)), by more than this many particle layers "
              "of head, rho0 |g| dp each: new material piled on a deposit, or taken from it")
        .vec3("body_acceleration", &SphParams::body_acceleration, "m/s^2", Range::any(), Real3{0.0, 0.0, -9.81},
              "gravity or any body force per unit mass")
        .integer("reorder_interval", &SphParams::reorder_interval, "1", Range::at_least(0), 25L,
                 "steps between reorderings of the particle arrays by grid cell; 0: never")
        .real("density_min_ratio", &SphParams::density_min_ratio, "1", Range::left_open(0.0, 1.0), 0.5,
              "a density below this times rho0 counts as an instability (exit code 3)")
        .real("density_max_ratio", &SphParams::density_max_ratio, "1", Range::at_least(1.0), 2.0,
              "a density above this times rho0 counts as an instability (exit code 3)")
        .boolean("kernel_correction", &SphParams::kernel_correction, true,
                 "correct the velocity gradient (Bonet & Lok 1999) and renormalise the pressure gradient, the "
                 "divergence and the viscous Laplacian by their discrete moments, so that they are exact for "
                 "linear/quadratic fields on a lattice")
        .real("contact_thickness_ratio", &SphParams::contact_thickness_ratio, "1", Range::closed(0.1, 2.0), 0.5,
              "contact thickness with [[surface]]s over dp: a particle closer than this to a surface is pushed out "
              "(Eq. 8); 0.5 lets a box of particles filled up to a surface start untouched")
        .boolean("wall_tension", &SphParams::wall_tension, false,
                 "let wall particles take pressures below [material] background_pressure; false clips them there: "
                 "Adami's extrapolation carries the hydrostatic gradient past a free surface, and a wall above the "
                 "water would otherwise pull on it")
        .boolean("hydrostatic_start", &SphParams::hydrostatic_start, false,
                 "start every [[fluid_box]] at hydrostatic pressure under body_acceleration (zero at its top), "
                 "densities from the EOS, instead of at rest density; a soil (rheology = \"drucker_prager\") starts "
                 "in the geostatic state instead: sigma_v = -rho0 |g| depth along g, the lateral stresses nu / (1 - nu) "
                 "of it (the elastic at-rest ratio K0), no shear, returned to the cone where that lies outside it");
    return b;
  }();
  return binding;
}

const SectionBinding<DomainParams>& domain_binding() {
  static const auto binding = [] {
    SectionBinding<DomainParams> b("domain", "the box the particles live in, and which axes wrap around");
    b.vec3("min", &DomainParams::min, "m", Range::any(), std::nullopt, "lower corner")
        .vec3("max", &DomainParams::max, "m", Range::any(), std::nullopt, "upper corner")
        .bool3("periodic", &DomainParams::periodic, Bool3{false, false, false},
               "periodic along x, y, z; a periodic length must be a whole number of dp and at least 3 kernel supports");
    return b;
  }();
  return binding;
}

namespace {
SectionBinding<BoxParams> box_binding(const std::string& name, const std::string& doc) {
  SectionBinding<BoxParams> b(name, doc, true);
  b.text("name", &BoxParams::name, std::string(), "a name for messages and outputs")
      .vec3("min", &BoxParams::min, "m", Range::any(), std::nullopt, "lower corner; a whole number of dp from max")
      .vec3("max", &BoxParams::max, "m", Range::any(), std::nullopt, "upper corner")
      .vec3("velocity", &BoxParams::velocity, "m/s", Range::any(), Real3{0.0, 0.0, 0.0},
            name == "wall_box" ? "velocity of the wall particles (0: a fixed wall; else a piston or moving plate)"
                               : "initial velocity of the particles");
  if (name == "wall_box")
    b.boolean("report_force", &BoxParams::report_force, false,
              "write the flow's force on this box's particles to series.csv, as force_<name>_x/y/z [N] (unnamed: "
              "wall_box<k>); off, the reactions are not computed");
  if (name == "wall_box")
    b.choice("slip", &BoxParams::slip, {{"no_slip", WallSlip::no_slip}, {"coulomb", WallSlip::coulomb}},
             WallSlip::no_slip,
             "no_slip = Adami et al.'s no-slip wall; coulomb = a soil (rheology = \"drucker_prager\") slides on it "
             "with Coulomb friction: free slip in the stress and velocity mirror, and a tangential force of at "
             "most friction x the wall's normal reaction against the slip (stick below it)")
        .real("friction", &BoxParams::friction, "1", Range::closed(0.0, 2.0), 0.0,
              "with slip = \"coulomb\": the friction coefficient mu between the soil and this box (0: a smooth wall)")
        .real("start_time", &BoxParams::start_time, "s", Range::non_negative(), 0.0,
              "a moving box is at rest until this time, then moves at velocity (from the first step that starts "
              "at or after it): a wall that lets the material settle first");
  return b;
}
}  // namespace

const SectionBinding<BoxParams>& fluid_box_binding() {
  static const auto binding = box_binding("fluid_box", "[[fluid_box]]: a box of fluid particles at rest density");
  return binding;
}

const SectionBinding<BoxParams>& wall_box_binding() {
  static const auto binding =
      box_binding("wall_box", "[[wall_box]]: a box of fixed wall particles (no-slip, Adami et al. 2012)");
  return binding;
}

const SectionBinding<InflowParams>& inflow_binding() {
  static const auto binding = [] {
    SectionBinding<InflowParams> b("inflow",
                                   "[[inflow]]: particles released through a rectangle at a speed, following Q(t); "
                                   "each moves at the release velocity until it has travelled one kernel support; "
                                   "particles that leave the [domain] are removed and booked (series: released, in "
                                   "the domain, removed)",
                                   true);
    b.text("name", &InflowParams::name, std::string(), "a name for messages and outputs")
        .vec3("center", &InflowParams::center, "m", Range::any(), std::nullopt, "centre of the release rectangle")
        .vec3("normal", &InflowParams::normal, "1", Range::any(), std::nullopt,
              "direction the particles leave in (normalised)")
        .vec3("tangent", &InflowParams::tangent, "1", Range::any(), std::nullopt,
              "direction of the rectangle's width, perpendicular to normal (normalised)")
        .real("width", &InflowParams::width, "m", Range::positive(), std::nullopt, "extent along tangent")
        .real("height", &InflowParams::height, "m", Range::positive(), std::nullopt,
              "extent along normal x tangent")
        .real("speed", &InflowParams::speed, "m/s", Range::positive(), std::nullopt,
              "release speed along normal; the rectangle must pass the peak discharge: Q_max <= speed x area")
        .path("hydrograph", &InflowParams::hydrograph,
              "CSV of the hydrograph: a header, then rows of time [s] and discharge [m^3/s], piecewise linear")
        .real("triangular_volume", &InflowParams::triangular_volume, "m^3", Range::non_negative(), 0.0,
              "instead of a file: a triangular hydrograph holding this volume")
        .real("triangular_duration", &InflowParams::triangular_duration, "s", Range::non_negative(), 0.0,
              "its duration (Q = 0 at 0 and at the duration)")
        .real("triangular_peak_time", &InflowParams::triangular_peak_time, "s", Range::non_negative(), 0.0,
              "the time of its peak, 2 volume / duration");
    return b;
  }();
  return binding;
}

const SectionBinding<SurfaceParams>& surface_binding() {
  static const auto binding = [] {
    SectionBinding<SurfaceParams> b("surface",
                                    "[[surface]]: a rigid surface the SPH particles touch through penalty contact "
                                    "(Eq. 8) with Coulomb friction (Eq. 9); contact thickness = [sph] contact_thickness_ratio x dp",
                                    true);
    b.text("name", &SurfaceParams::name, std::string(), "a name for outputs: the series gets force_<name>_x/y/z [N]")
        .choice("kind", &SurfaceParams::kind,
                {{"file", SurfaceKind::file}, {"rectangle", SurfaceKind::rectangle}, {"box", SurfaceKind::box}},
                SurfaceKind::file,
                "file = a triangle mesh (STL or OBJ); rectangle = corner + edge1 + edge2, particles on the side of "
                "edge1 x edge2; box = an axis-aligned solid box, particles outside")
        .path("file", &SurfaceParams::file, "STL (ASCII or binary) or OBJ file, outward normals; with kind = \"file\"")
        .real("scale", &SurfaceParams::scale, "1", Range::positive(), 1.0,
              "factor from the file's units to metres (0.001 for millimetres)")
        .vec3("corner", &SurfaceParams::corner, "m", Range::any(), Real3{0.0, 0.0, 0.0}, "rectangle: a corner")
        .vec3("edge1", &SurfaceParams::edge1, "m", Range::any(), Real3{0.0, 0.0, 0.0}, "rectangle: first edge")
        .vec3("edge2", &SurfaceParams::edge2, "m", Range::any(), Real3{0.0, 0.0, 0.0}, "rectangle: second edge")
        .vec3("min", &SurfaceParams::min, "m", Range::any(), Real3{0.0, 0.0, 0.0}, "box: lower corner")
        .vec3("max", &SurfaceParams::max, "m", Range::any(), Real3{0.0, 0.0, 0.0}, "box: upper corner")
        .real("friction", &SurfaceParams::friction, "1", Range::closed(0.0, 2.0), 0.0,
              "Coulomb friction coefficient between the particles and this surface")
        .real("stiffness", &SurfaceParams::stiffness, "N/m", Range::non_negative(), 0.0,
              "penalty stiffness k_p per particle (Eq. 8); 0: 100 rho0 c0^2 dp, a hundred times the bulk "
              "stiffness of one particle (softer penalties let the cut kernel support near the surface win)")
        .real("damping", &SurfaceParams::damping, "1", Range::closed(0.0, 1.0), 0.0,
              "ratio zeta of a normal dashpot 2 zeta sqrt(k_p m) against the approach speed (not in the paper; "
              "0 = pure penalty): damps particles bouncing on the contact springs")
        .boolean("two_sided", &SurfaceParams::two_sided, false,
                 "true: a thin plate that particles may pass around (over its top edge), each side pushing them "
                 "away; false: one-sided, a particle found behind it came through within a step and is pushed "
                 "back out along the normal");
    return b;
  }();
  return binding;
}

const SectionBinding<TerrainParams>& terrain_binding() {
  static const auto binding = [] {
    SectionBinding<TerrainParams> b("terrain",
                                    "the ground the flow runs on: a DEM raster (ESRI ASCII grid or GeoTIFF, read by "
                                    "GDAL) as a height field, bilinear between the cell centres, with the penalty "
                                    "contact (Eq. 8) and Coulomb friction (Eq. 9) of [[surface]]; its series columns "
                                    "are force_terrain_x/y/z [N]. Coordinates are the raster's own (e.g. UTM metres)");
    b.path("file", &TerrainParams::file, "the DEM: .asc (ESRI ASCII grid) or .tif (GeoTIFF), heights in m")
        .boolean("crop", &TerrainParams::crop, false,
                 "read only the cells whose centres lie in [x_min, x_max] x [y_min, y_max]")
        .real("x_min", &TerrainParams::x_min, "m", Range::any(), 0.0, "crop window: west edge")
        .real("x_max", &TerrainParams::x_max, "m", Range::any(), 0.0, "crop window: east edge")
        .real("y_min", &TerrainParams::y_min, "m", Range::any(), 0.0, "crop window: south edge")
        .real("y_max", &TerrainParams::y_max, "m", Range::any(), 0.0, "crop window: north edge")
        .real("friction", &TerrainParams::friction, "1", Range::closed(0.0, 2.0), 0.3,
              "Coulomb friction coefficient between the flow and the ground (0.3 in the paper's G62 case)")
        .real("stiffness", &TerrainParams::stiffness, "N/m", Range::non_negative(), 0.0,
              "penalty stiffness k_p per particle (Eq. 8); 0: 100 rho0 c0^2 dp, as for [[surface]]")
        .real("damping", &TerrainParams::damping, "1", Range::closed(0.0, 1.0), 0.0,
              "ratio zeta of a normal dashpot against the approach speed (not in the paper; 0 = pure penalty)");
    return b;
  }();
  return binding;
}

const SectionBinding<StructureParams>& structure_binding() {
  static const auto binding = [] {
    SectionBinding<StructureParams> b("structure",
                                      "an FDEM structure: elastic rock blocks of 4-node tetrahedra bonded by cohesive "
                                      "interface elements (Section 3.2); needs a [cohesive] section");
    b.choice("blocks", &StructureParams::blocks,
             {{"voronoi", BlockGenerator::voronoi}, {"box_grid", BlockGenerator::box_grid}, {"gmsh", BlockGenerator::gmsh}},
             BlockGenerator::voronoi,
             "how the blocks are made: voronoi = Voronoi cells of seeded random points in the box (CGAL), "
             "box_grid = cuboids of about block_size, gmsh = the physical volumes of mesh_file")
        .path("mesh_file", &StructureParams::mesh_file,
              "Gmsh mesh (MSH 4.1 ASCII) whose physical volumes are the blocks, 4-node tetrahedra; with blocks = \"gmsh\"")
        .vec3("min", &StructureParams::min, "m", Range::any(), Real3{0.0, 0.0, 0.0},
              "lower corner of the structure's box (voronoi, box_grid)")
        .vec3("max", &StructureParams::max, "m", Range::any(), Real3{0.0, 0.0, 0.0},
              "upper corner of the structure's box (voronoi, box_grid)")
        .real("block_size", &StructureParams::block_size, "m", Range::non_negative(), 0.0,
              "target block size: Voronoi seeds at one per block_size^3, or the cuboids' edge; required > 0 "
              "for voronoi and box_grid")
        .integer("seed", &StructureParams::seed, "1", Range::at_least(0), 1L, "seed of the Voronoi points (GSL mt19937)")
        .integer("lloyd_iterations", &StructureParams::lloyd_iterations, "1", Range::closed(0, 100), 10L,
                 "Lloyd relaxation steps (seeds moved to their cells' centroids): rounder blocks, better tetrahedra")
        .real("merge_fraction", &StructureParams::merge_fraction, "1", Range::closed(0.0, 0.3), 0.1,
              "Voronoi corners closer than this fraction of block_size are merged (short edges and tiny faces "
              "vanish); the smallest tetrahedra, which set the stable step, grow with it")
        .real("density", &StructureParams::density, "kg/m^3", Range::positive(), std::nullopt, "rock density")
        .real("youngs_modulus", &StructureParams::youngs_modulus, "Pa", Range::positive(), std::nullopt,
              "Young's modulus of the rock")
        .real("poisson_ratio", &StructureParams::poisson_ratio, "1", Range::left_open(-1.0, 0.49),
              0.25, "Poisson's ratio of the rock")
        .choice("fixed", &StructureParams::fixed, {{"none", StructureFixed::none}, {"base", StructureFixed::base}},
                StructureFixed::base,
                "which nodes are held: base = every node at the structure's lowest z")
        .vec3("gravity", &StructureParams::gravity, "m/s^2", Range::any(), Real3{0.0, 0.0, -9.81},
              "gravitational acceleration")
        .boolean("contact", &StructureParams::contact, true,
                 "penalty contact between blocks whose faces are free (never bonded, or their interfaces failed)")
        .real("contact_stiffness", &StructureParams::contact_stiffness, "Pa/m", Range::non_negative(), 0.0,
              "normal penalty stiffness per unit contact area (a node carries a third of its exposed faces' area); "
              "0: Young's modulus over the mean smallest altitude of the tetrahedra")
        .real("friction", &StructureParams::friction, "1", Range::closed(0.0, 2.0), 0.6,
              "Coulomb friction coefficient between blocks")
        .real("restitution", &StructureParams::restitution, "1", Range::left_open(0.0, 1.0), 0.5,
              "normal coefficient of restitution of block impacts (Walton-Braun unloading; 1: elastic)")
        .real("fluid_friction", &StructureParams::fluid_friction, "1", Range::closed(0.0, 2.0), 0.0,
              "with [sph]: Coulomb friction coefficient between the flow's particles and the blocks' faces (Eq. 9)")
        .real("fluid_contact_stiffness", &StructureParams::fluid_contact_stiffness, "N/m", Range::non_negative(), 0.0,
              "with [sph]: penalty stiffness k_p of the particles on the blocks' faces (Eq. 8); 0: 100 rho0 c0^2 dp, "
              "as for [[surface]], or a tenth of that with fluid_boundary = \"particles\" (then only a guard)")
        .real("fluid_contact_damping", &StructureParams::fluid_contact_damping, "1", Range::closed(0.0, 1.0), 0.0,
              "with [sph]: normal dashpot ratio of that contact (not in the paper)")
        .boolean("fluid_subcycling", &StructureParams::fluid_subcycling, false,
                 "with [sph]: advance the blocks by substeps of their own stable step inside each step of the flow "
                 "(impulse multiple time stepping, r-RESPA); faster when the blocks' step is much the smaller, but "
                 "the impulse scheme can resonate with the blocks' fastest modes and pump energy into them; false: "
                 "one step for both, the smaller")
        .choice("fluid_boundary", &StructureParams::fluid_boundary,
                {{"contact", FluidBoundary::contact}, {"particles", FluidBoundary::particles}}, FluidBoundary::contact,
                "with [sph]: how the flow feels the blocks. contact: the penalty contact of their faces alone (Eq. 8-9, "
                "as the paper); particles: also boundary particles carried by the tetrahedra within a kernel support of "
                "the faces (Adami et al. 2012 walls that move with the blocks), which give the fluid next to a face a "
                "full kernel support, so it does not pack against the face; the contact stays as a guard");
    return b;
  }();
  return binding;
}

const SectionBinding<CohesiveParams>& cohesive_binding() {
  static const auto binding = [] {
    SectionBinding<CohesiveParams> b("cohesive",
                                     "bilinear traction-separation law of the interfaces between blocks (Eq. 22-27)");
    b.real("stiffness", &CohesiveParams::stiffness, "Pa/m", Range::positive(), std::nullopt,
           "K, penalty stiffness per unit area, normal and shear; must exceed max(tn0^2/(2 GIc), ts0^2/(2 GIIc))")
        .real("normal_strength", &CohesiveParams::normal_strength, "Pa", Range::positive(), std::nullopt,
              "tn0, peak normal traction (QUADS, Eq. 26)")
        .real("shear_strength", &CohesiveParams::shear_strength, "Pa", Range::positive(), std::nullopt,
              "ts0 = tt0, peak shear traction (Eq. 26)")
        .real("mode_I_energy", &CohesiveParams::mode_I_energy, "J/m^2", Range::positive(), std::nullopt,
              "GIc, fracture energy in opening")
        .real("mode_II_energy", &CohesiveParams::mode_II_energy, "J/m^2", Range::positive(), std::nullopt,
              "GIIc = GIIIc, fracture energy in sliding")
        .choice("criterion", &CohesiveParams::criterion,
                {{"power_law", MixedModeCriterion::power_law}, {"benzeggagh_kenane", MixedModeCriterion::benzeggagh_kenane}},
                MixedModeCriterion::power_law, "mixed-mode failure: power law (Eq. 27) or Benzeggagh-Kenane")
        .real("exponent", &CohesiveParams::exponent, "1", Range::closed(0.5, 10.0), 2.0,
              "alpha of the power law (2 in the paper) or eta of Benzeggagh-Kenane");
    return b;
  }();
  return binding;
}

std::vector<SectionSchema> scene_schema() {
  return {run_binding().schema(),      output_binding().schema(), spring_mass_binding().schema(),
          bar_binding().schema(),      material_binding().schema(), sph_binding().schema(),
          domain_binding().schema(),   fluid_box_binding().schema(), wall_box_binding().schema(),
          inflow_binding().schema(),   surface_binding().schema(),   terrain_binding().schema(),   structure_binding().schema(),
          cohesive_binding().schema()};
}

std::string Scene::where(const std::string& section_key) const {
  auto it = lines.find(section_key);
  const int line = it != lines.end() ? it->second : 0;
  return file.string() + ":" + std::to_string(line) + ": ";
}

}  // namespace sphfdem
