// The set-up of an SPH scene (model/sph_setup.hpp): the lattice of the boxes, the hydrostatic
// start, the wall groups that report force, the inflows with their hydrographs, and the rigid
// surfaces with their meshes, all as SphSystem is handed them.
#include "model/sph_setup.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/error.hpp"
#include "geometry/height_field.hpp"
#include "geometry/triangle_mesh.hpp"
#include "io/csv_series.hpp"
#include "io/dem_raster.hpp"
#include "sph/fluid_eos.hpp"
#include "sph/sph_system.hpp"

namespace sphfdem {

namespace {

// Lattice sites min + (i + 1/2) dp of a box, as many as fit (a whole number of dp fills it
// exactly; round-off in the box size does not drop a layer).
template <class F>
void lattice(const BoxParams& b, double dp, F&& f) {
  long n[3];
  for (int a = 0; a < 3; ++a) n[a] = static_cast<long>(std::floor((b.max[a] - b.min[a]) / dp + 1e-6));
  for (long k = 0; k < n[2]; ++k)
    for (long j = 0; j < n[1]; ++j)
      for (long i = 0; i < n[0]; ++i)
        f(b.min[0] + (i + 0.5) * dp, b.min[1] + (j + 0.5) * dp, b.min[2] + (k + 0.5) * dp);
}

// The fluid and wall particles of the boxes, and the wall groups that report force. Over a
// terrain, a fluid box fills only what lies above the ground: sites closer to the terrain's
// surface than half a spacing (or below it) are left out, so a release volume can be given as
// a box that cuts into the slope; sites off the terrain's grid are kept.
void generate(const Scene& scene, const FluidEos& eos, const HeightField* terrain, SphSetup& s) {
  const SphParams& sph = s.sph;
  ParticleArrays& P = s.particles;
  const double dp = sph.dp, rho0 = eos.reference_density(), m = rho0 * dp * dp * dp;
  std::vector<std::array<double, 6>> fluid, wall;
  std::vector<std::size_t> box_of;  // per fluid particle, its box
  const auto above_ground = [&](double x, double y, double z) {
    TerrainPoint below;
    return !terrain || !terrain_below(*terrain, x, y, below) || (z - below.z) * below.normal.z() >= 0.5 * dp;
  };
  for (std::size_t k = 0; k < scene.fluid_boxes.size(); ++k) {
    const BoxParams& b = scene.fluid_boxes[k];
    lattice(b, dp, [&](double x, double y, double z) {
      if (!above_ground(x, y, z)) return;
      fluid.push_back({x, y, z, b.velocity[0], b.velocity[1], b.velocity[2]});
      box_of.push_back(k);
    });
  }
  for (const auto& b : scene.wall_boxes) {
    const bool delayed = b.start_time > 0.0;  // at rest until then (SphSystem::start_walls)
    lattice(b, dp, [&](double x, double y, double z) {
      if (delayed)
        wall.push_back({x, y, z, 0.0, 0.0, 0.0});
      else
        wall.push_back({x, y, z, b.velocity[0], b.velocity[1], b.velocity[2]});
    });
  }
  SPHFDEM_REQUIRE(input, !fluid.empty() || !scene.inflows.empty(),
                  scene.where("fluid_box.0") << "the [[fluid_box]] sections hold no particle");
  SPHFDEM_REQUIRE(input, fluid.size() + wall.size() < (1ull << 31),
                  scene.file.string() << ": " << fluid.size() + wall.size() << " particles is more than this build handles");
  P.fluid = fluid.size();
  P.wall = wall.size();
  P.resize(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) {
    const auto& q = i < P.fluid ? fluid[i] : wall[i - P.fluid];
    P.x[i] = q[0], P.y[i] = q[1], P.z[i] = q[2];
    P.vx[i] = q[3], P.vy[i] = q[4], P.vz[i] = q[5];
    if (i >= P.fluid) P.wx[i] = q[3], P.wy[i] = q[4], P.wz[i] = q[5];
    P.rho[i] = rho0;
    P.mass[i] = m;
    P.id[i] = static_cast<std::int64_t>(i);
  }
  // Wall boxes with report_force give the flow's force on them (their ids follow the lattice
  // order); the others cost nothing.
  std::int64_t first = static_cast<std::int64_t>(P.fluid);
  for (std::size_t k = 0; k < scene.wall_boxes.size(); ++k) {
    const BoxParams& b = scene.wall_boxes[k];
    std::int64_t count = 0;
    lattice(b, dp, [&](double, double, double) { ++count; });
    if (b.report_force)
      s.wall_groups.push_back({b.name.empty() ? "wall_box" + std::to_string(k + 1) : b.name, first, first + count, Vec3::Zero()});
    if (b.slip == WallSlip::coulomb) s.coulomb_walls.push_back({first, first + count, b.friction});
    if (b.start_time > 0.0) s.delayed_walls.push_back({first, first + count, b.velocity, b.start_time});
    first += count;
  }
  // A hydrostatic start: each fluid box at rest under the body force, its pressure rising from
  // zero at its top (the box's highest corner along -g), density from the EOS, mass = density
  // times the lattice volume dp^3, so the column begins in equilibrium instead of falling onto
  // its support and ringing.
  const Vec3 g(sph.body_acceleration[0], sph.body_acceleration[1], sph.body_acceleration[2]);
  if (sph.hydrostatic_start && g.norm() > 0.0) {
    const Vec3 up = -g.normalized();
    std::vector<double> level(scene.fluid_boxes.size(), -INFINITY);
    for (std::size_t k = 0; k < scene.fluid_boxes.size(); ++k) {
      const BoxParams& b = scene.fluid_boxes[k];
      for (int c = 0; c < 8; ++c) {
        const Vec3 corner((c & 1) ? b.max[0] : b.min[0], (c & 2) ? b.max[1] : b.min[1], (c & 4) ? b.max[2] : b.min[2]);
        level[k] = std::max(level[k], up.dot(corner));
      }
    }
    const bool soil = s.material.rheology == RheologyModel::drucker_prager;
    for (std::size_t i = 0; i < P.fluid; ++i) {
      const double depth = level[box_of[i]] - up.dot(Vec3(P.x[i], P.y[i], P.z[i]));
      // A soil keeps its volume dp^3 at rho0 (soil_density = "constant"); its weight is in its stress.
      if (soil) {
        s.geostatic_depth.push_back(std::max(0.0, depth));
        continue;
      }
      P.rho[i] = eos.density_from_pressure(rho0 * g.norm() * std::max(0.0, depth));
      P.mass[i] = P.rho[i] * dp * dp * dp;
    }
  }
}

Hydrograph hydrograph_of(const InflowParams& p) {
  if (!p.hydrograph.empty()) {
    const CsvTable t = read_csv(p.hydrograph);
    return Hydrograph(t.values(t.columns.at(0)), t.values(t.columns.at(1)), p.hydrograph);
  }
  return Hydrograph::triangular(p.triangular_volume, p.triangular_duration, p.triangular_peak_time);
}

// [terrain]: the DEM as a height-field contact surface named "terrain".
ContactSurface terrain_surface(const TerrainParams& t, double default_stiffness, nlohmann::json* record) {
  const DemRaster r = read_dem_raster(t.file, {t.crop, t.x_min, t.x_max, t.y_min, t.y_max});
  ContactSurface c;
  c.name = "terrain";
  c.friction = t.friction;
  c.damping = t.damping;
  c.stiffness = t.stiffness > 0.0 ? t.stiffness : default_stiffness;
  c.height.x0 = r.x0, c.height.y0 = r.y0, c.height.dx = r.dx, c.height.dy = r.dy;
  c.height.nx = r.nx, c.height.ny = r.ny;
  c.height.z = r.z;
  check_height_field(c.height, t.file + ": ");
  if (record) {
    (*record)["terrain"] = {{"file", t.file},
                            {"driver", r.driver},
                            {"crs", r.crs_name.empty() ? "none stated in the file" : r.crs_name},
                            {"crs_wkt", r.crs_wkt},
                            {"checksum_fnv1a64", r.checksum},
                            {"cells", {r.nx, r.ny}},
                            {"raster_cells", {r.raster_nx, r.raster_ny}},
                            {"cell_size", {r.dx, r.dy}},
                            {"first_cell_centre", {r.x0, r.y0}},
                            {"nodata_cells", r.nodata_cells}};
  }
  return c;
}

}  // namespace

SphSetup sph_setup(const Scene& scene, nlohmann::json* record) {
  SphSetup s;
  s.sph = *scene.sph;
  s.material = *scene.material;
  s.domain = *scene.domain;
  const FluidEos eos(s.material);
  const double dp = s.sph.dp;
  // The terrain first: the fluid boxes fill only what lies above it.
  std::optional<ContactSurface> terrain;
  if (scene.terrain) terrain = terrain_surface(*scene.terrain, default_contact_stiffness(eos, dp), record);
  generate(scene, eos, terrain ? &terrain->height : nullptr, s);
  std::size_t planned = s.particles.size();
  for (std::size_t k = 0; k < scene.inflows.size(); ++k) {
    s.inflows.emplace_back(scene.inflows[k], dp, hydrograph_of(scene.inflows[k]));
    const InflowSource& f = s.inflows.back();
    const double capacity = f.params().speed * f.area();
    SPHFDEM_REQUIRE(input, f.hydrograph().peak() <= capacity * (1.0 + 1e-9),
                    scene.where("inflow." + std::to_string(k))
                        << "[[inflow]] #" << k + 1 << ": the peak discharge " << f.hydrograph().peak()
                        << " m^3/s exceeds what the rectangle passes at the release speed, speed x area = "
                        << capacity << " m^3/s; allowed: a larger rectangle or a higher speed");
    planned += f.due(scene.run.end_time) + 1;
  }
  s.capacity = planned;  // no allocation inside the step loop when particles are released
  // Rigid surfaces: built only when the scene has some (skip what a scene does not need).
  for (std::size_t k = 0; k < scene.surfaces.size(); ++k) {
    const SurfaceParams& f = scene.surfaces[k];
    ContactSurface c;
    c.name = f.name.empty() ? "surface" + std::to_string(k + 1) : f.name;
    c.friction = f.friction;
    c.damping = f.damping;
    c.two_sided = f.two_sided;
    // k_p: 100 times the stiffness of one particle's worth of the fluid's bulk, rho0 c0^2 dp.
    // Next to a surface a particle's kernel support is cut, and the pressure term pushes it
    // towards the surface with a force that grows as the particle compresses: the penalty must
    // be much stiffer than that push. Measured on a hydrostatic layer (dp = 0.04 m, 8 layers,
    // c0 = 30 m/s, 0.5 s): 1x rho0 c0^2 dp flies apart (floor force 56% low, KE 15.6 J), 10x
    // still rings (11% low), 100x rests (0.2% from the weight, KE 0.01 J). A wall holding a
    // pressure p then lets a particle in by only dp p / (100 rho0 c0^2).
    c.stiffness = f.stiffness > 0.0 ? f.stiffness : default_contact_stiffness(eos, dp);
    const auto v = [](const Real3& r) { return Vec3(r[0], r[1], r[2]); };
    if (f.kind == SurfaceKind::file) c.mesh = read_surface(f.file, f.scale);
    else if (f.kind == SurfaceKind::rectangle) c.mesh = rectangle_mesh(v(f.corner), v(f.edge1), v(f.edge2));
    else c.mesh = box_mesh(v(f.min), v(f.max));
    s.surfaces.push_back(std::move(c));
  }
  if (terrain) s.surfaces.push_back(std::move(*terrain));
  return s;
}

}  // namespace sphfdem
