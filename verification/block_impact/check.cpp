// block_impact: a rock block dropped onto a fixed slab of bonded cubes, through the
// solver's block contact (solver/contact/block_contact.hpp: node-to-face penalty, both ways,
// Walton-Braun restitution, Coulomb friction). Gates: the block comes to rest on the slab,
// its nodes never penetrate the slab by more than 1% of the element size, and the mechanical
// energy (kinetic + gravity + elastic + contact springs) never rises above its initial value
// (contact only dissipates). See README.md.
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "core/state_hash.hpp"
#include "fdem/fdem_system.hpp"
#include "geometry/voronoi_blocks.hpp"
#include "harness/case.hpp"
#include "io/csv_series.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"
#include "time/central_difference.hpp"

namespace sphfdem::verification {

CaseResult run_block_impact(const CaseContext& ctx) {
  CaseResult r;
  r.description = "a block dropped onto a fixed slab: block contact, rest, penetration and energy";
  const Scene scene = read_scene(ctx.case_dir / "blocks.toml");
  const StructureParams& st = *scene.structure;
  const CohesiveParams& co = *scene.cohesive;
  // 1. Geometry: the falling block from the scene (one Voronoi cell filling its box, meshed
  //    like every dam block), the slab (4 x 4 x 1 bonded cubes of 0.5 m, top at z = 0.5 m) below
  //    it with a gap; the two meshes are offset so that no nodes line up.
  const Vec3 lo(st.min[0], st.min[1], st.min[2]), hi(st.max[0], st.max[1], st.max[2]);
  VoronoiBlockParams vp;
  vp.min = lo;
  vp.max = hi;
  vp.block_size = st.block_size;
  vp.seed = st.seed;
  const BlockMesh falling = voronoi_blocks(vp);
  SPHFDEM_REQUIRE(input, falling.blocks == 1, scene.where("structure.block_size") << "block_impact drops one block: "
                                                  "block_size must make one Voronoi cell of the box");
  const BlockMesh slab = box_blocks(Vec3(0, 0, 0), Vec3(2, 2, 0.5), {4, 4, 1});
  BlockMesh mesh = merge_block_meshes(slab, falling);
  const double drop = lo.z() - 0.5;
  FdemParams p;
  p.rock = {st.density, st.youngs_modulus, st.poisson_ratio};
  p.cohesive = {co.stiffness,     co.normal_strength, co.shear_strength, co.mode_I_energy,
                co.mode_II_energy, MixedModeCriterion::power_law, co.exponent};
  p.gravity = Vec3(st.gravity[0], st.gravity[1], st.gravity[2]);
  p.friction = st.friction;
  p.restitution = st.restitution;
  p.contact_stiffness = st.contact_stiffness;
  p.fixed_nodes.assign(mesh.nodes.size(), 0);
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i) p.fixed_nodes[i] = mesh.node_block[i] < slab.blocks ? 1 : 0;
  FdemSystem sys(mesh, p);
  double element_size = INFINITY;
  for (const auto& t : sys.mesh().tetrahedra)
    element_size = std::min(element_size, tet_reference(mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]],
                                                        mesh.nodes[t[3]]).min_height);
  double falling_mass = 0.0;
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
    if (!p.fixed_nodes[i]) falling_mass += sys.node_mass(i);
  const double g = -p.gravity.z();
  const double drop_energy = falling_mass * g * drop;

  // 2. Run: 0.9 of the stable step, to the scene's end time.
  const double dt = scene.run.dt_safety * sys.stable_step();
  const long steps = static_cast<long>(std::ceil(scene.run.end_time / dt));
  std::vector<double> u0(sys.dof_count(), 0.0), v0(sys.dof_count(), 0.0);
  CentralDifference cd(sys, u0, v0, dt);
  auto mechanical = [&](const std::vector<double>& u, double kinetic) {
    return kinetic + sys.gravity_energy(u) + sys.strain_energy(u) + sys.contact()->stored_energy();
  };
  const double e0 = mechanical(cd.displacement(), 0.0);
  // Kinetic energy of the block's centre-of-mass motion: "at rest" means the block no longer
  // moves as a body; its elastic vibration (undamped rock) is reported beside it.
  auto rigid_kinetic = [&](const std::vector<double>& v) {
    Vec3 momentum = Vec3::Zero();
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
      if (!p.fixed_nodes[i]) momentum += sys.node_mass(i) * Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    return 0.5 * momentum.squaredNorm() / falling_mass;
  };
  double worst_gain = -INFINITY, deepest = 0.0, deepest_geometric = 0.0, first_contact = -1.0;
  // The slab's top face, z = 0.5 m over [0, 2] x [0, 2]: how deep the block's nodes go below it
  // is measured here from their positions, independently of the contact's own bookkeeping.
  auto depth_below_slab_top = [&](const std::vector<double>& u) {
    double depth = 0.0;
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
      if (p.fixed_nodes[i]) continue;
      const Vec3 x = mesh.nodes[i] + Vec3(u[3 * i], u[3 * i + 1], u[3 * i + 2]);
      if (x.x() >= 0.0 && x.x() <= 2.0 && x.y() >= 0.0 && x.y() <= 2.0) depth = std::max(depth, 0.5 - x.z());
    }
    return depth;
  };
  std::vector<std::vector<double>> trace;
  for (long n = 1; n <= steps; ++n) {
    cd.step();
    SPHFDEM_REQUIRE(instability, sys.health().empty(), "block_impact: " << sys.health());
    deepest = std::max(deepest, sys.contact()->max_penetration());
    deepest_geometric = std::max(deepest_geometric, depth_below_slab_top(cd.displacement()));
    if (first_contact < 0.0) {
      for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
        if (!p.fixed_nodes[i] && mesh.nodes[i].z() + cd.displacement()[3 * i + 2] <= 0.5) first_contact = cd.time();
    }
    if (n % 20 == 0 || n == steps) {
      const double ke = rigid_kinetic(cd.velocity());
      const double em = mechanical(cd.displacement(), cd.staggered_kinetic_energy());
      worst_gain = std::max(worst_gain, (em - e0) / drop_energy);
      // height of the assembly's lowest node above the slab
      double bottom = INFINITY;
      for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
        if (!p.fixed_nodes[i]) bottom = std::min(bottom, mesh.nodes[i].z() + cd.displacement()[3 * i + 2]);
      trace.push_back({cd.time(), bottom - 0.5, ke / drop_energy, (em - e0) / drop_energy,
                       static_cast<double>(sys.contact()->active_contacts())});
    }
  }
  const double final_ke = trace.back()[2];
  const double rest_gap = trace.back()[1];
  write_csv(ctx.report_dir / "impact.csv",
            {"time_s", "gap_m", "kinetic_over_drop", "energy_change_over_drop", "contacts"}, trace);
  // Regression: the whole impact history (every 20th step). Its energies are fractions of m g h,
  // compared to 1e-9 of it; the gap to 1e-12 m.
  write_csv(ctx.report_dir / "regression" / "impact.csv",
            {"time_s", "gap_m", "kinetic_over_drop", "energy_change_over_drop", "contacts"}, trace);
  r.regression.push_back({"impact", 1e-9, 1e-12});

  r.metrics.push_back({"max_penetration_over_element_size", deepest_geometric / element_size, 0.0, 0.0, 0.01, "max",
                       "1", "analytic",
                       "deepest position of a block node below the slab's top face over the run (measured from the "
                       "nodes' positions at every step) / smallest tetrahedron altitude (" +
                           std::to_string(element_size) + " m)"});
  r.notes.push_back("the contact's own record of its deepest penetration (both ways, node to face): " +
                    std::to_string(deepest / element_size) + " of the element size");
  r.metrics.push_back({"energy_gain_over_drop_energy", worst_gain, 0.0, 0.0, 1e-3, "max", "1", "analytic",
                       "largest rise of kinetic + gravity + elastic + contact energy above its start, over m g h"});
  r.metrics.push_back({"final_rigid_kinetic_over_drop_energy", final_ke, 0.0, 0.0, 1e-3, "max", "1", "analytic",
                       "kinetic energy of the block's centre-of-mass motion at the end / m g h: at rest"});
  r.notes.push_back("kinetic energy at the end, vibration included: " +
                    std::to_string(cd.kinetic_energy() / drop_energy) + " of m g h (undamped elastic rock)");
  r.metrics.push_back({"rest_gap_over_element_size", std::fabs(rest_gap) / element_size, 0.0, 0.0, 0.01, "max", "1",
                       "analytic", "|lowest node height above the slab top| at the end / element size: resting on it"});
  r.metrics.push_back({"first_contact_time", first_contact, std::sqrt(2.0 * drop / g), 0.0, 0.01, "rel", "s",
                       "analytic", "first step with a block node at the slab's top: free fall through h, sqrt(2 h / g)"});
  const DamageStatistics d = sys.damage_statistics();
  r.notes.push_back("falling block " + std::to_string(falling_mass) + " kg, drop " + std::to_string(drop) +
                    " m; dt " + std::to_string(dt) + " s, " + std::to_string(steps) + " steps; contact stiffness " +
                    std::to_string(sys.contact()->params().normal_stiffness) + " Pa/m, restitution " +
                    std::to_string(st.restitution) + ", friction " + std::to_string(st.friction) +
                    "; damaged interfaces " + std::to_string(d.damaged));
  Plot plot;
  plot.file = "impact.png";
  plot.title = "a block dropped onto a fixed slab: gap and energies (over m g h)";
  plot.xlabel = "time [s]";
  plot.ylabel = "gap [m] / energy over m g h";
  plot.series = {{"impact.csv", "time_s", "gap_m", "lowest node above the slab [m]", "lines"},
                 {"impact.csv", "time_s", "kinetic_over_drop", "centre-of-mass kinetic / m g h", "lines"},
                 {"impact.csv", "time_s", "energy_change_over_drop", "(E - E0) / m g h", "lines"}};
  r.plots.push_back(plot);
  StateHash hash;
  hash.add(cd.displacement());
  r.state_hash = hash.hex();
  r.steps = steps;
  r.particles = static_cast<long>(mesh.nodes.size());
  return r;
}

}  // namespace sphfdem::verification
