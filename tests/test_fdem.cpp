// FDEM modules: the cohesive law (Eq. 22-27, 33), the corotational tetrahedron, block meshes
// and the assembled FdemSystem.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "geometry/block_mesh.hpp"
#include "fdem/cohesive_law.hpp"
#include "fdem/corotational_tetrahedron.hpp"
#include "fdem/fdem_system.hpp"
#include "geometry/gmsh_reader.hpp"
#include "geometry/voronoi_blocks.hpp"
#include "time/central_difference.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

CohesiveProperties weak_dam() {
  // The paper's weak-dam interface (Section 4.2.2), K well above the bilinear limit.
  CohesiveProperties p;
  p.stiffness = 1e12;
  p.normal_strength = 1.5e6;
  p.shear_strength = 5e6;
  p.mode_I_energy = 15.0;
  p.mode_II_energy = 120.0;
  return p;
}

struct Path {
  double peak = 0.0, peak_at = 0.0, failed_at = -1.0;
  CohesiveState state;
};

// Proportional path delta_n = s, |delta_s| = beta s, in `steps` equal increments to s_end.
Path drive(const CohesiveProperties& p, double beta_n, double beta_s, double s_end, int steps) {
  Path out;
  double pn = 0.0, ps2 = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const double s = s_end * i / steps;
    const double dn = beta_n * s;
    const Vec3 ds(beta_s * s, 0.0, 0.0);
    const CohesiveTraction t = update_cohesive(p, out.state, dn, ds, pn, ps2);
    pn = dn;
    ps2 = ds.squaredNorm();
    const double mag = std::sqrt(std::max(t.normal, 0.0) * std::max(t.normal, 0.0) + t.shear.squaredNorm());
    if (mag > out.peak) {
      out.peak = mag;
      out.peak_at = s;
    }
    if (out.state.damage >= 1.0 && out.failed_at < 0.0) out.failed_at = s;
  }
  return out;
}

TEST(CohesiveLaw, ModeIPeakFailureAndEnergy) {
  const CohesiveProperties p = weak_dam();
  const double d0 = p.normal_strength / p.stiffness, df = 2.0 * p.mode_I_energy / p.normal_strength;
  const Path r = drive(p, 1.0, 0.0, 1.2 * df, 120000);
  EXPECT_NEAR(r.peak, p.normal_strength, 1e-3 * p.normal_strength);
  EXPECT_NEAR(r.peak_at, d0, 0.01 * d0);
  EXPECT_NEAR(r.failed_at, df, 1e-4 * df);
  EXPECT_NEAR(r.state.dissipated(), p.mode_I_energy, 1e-4 * p.mode_I_energy);
  EXPECT_EQ(r.state.mode_mix(), 0.0);
}

TEST(CohesiveLaw, ModeIIPeakFailureAndEnergy) {
  const CohesiveProperties p = weak_dam();
  const double df = 2.0 * p.mode_II_energy / p.shear_strength;
  const Path r = drive(p, 0.0, 1.0, 1.2 * df, 120000);
  EXPECT_NEAR(r.peak, p.shear_strength, 1e-3 * p.shear_strength);
  EXPECT_NEAR(r.failed_at, df, 1e-4 * df);
  EXPECT_NEAR(r.state.dissipated(), p.mode_II_energy, 1e-4 * p.mode_II_energy);
  EXPECT_EQ(r.state.mode_mix(), 1.0);
}

TEST(CohesiveLaw, MixedModeMatchesTheClosedForms) {
  // DESIGN.md §6: delta_m0 and, for alpha = 2, delta_mf.
  const CohesiveProperties p = weak_dam();
  const double K = p.stiffness, dn0 = p.normal_strength / K, ds0 = p.shear_strength / K;
  for (double beta : {0.5, 1.0, 2.0}) {
    const double dm0 = dn0 * ds0 * std::sqrt((1 + beta * beta) / (ds0 * ds0 + beta * beta * dn0 * dn0));
    const double dmf = 2 * (1 + beta * beta) / (K * dm0) *
                       std::pow(std::pow(1 / p.mode_I_energy, 2) + std::pow(beta * beta / p.mode_II_energy, 2), -0.5);
    const MixedModeSeparations s = mixed_mode_separations(p, 1.0, beta);
    EXPECT_NEAR(s.initiation, dm0, 1e-12 * dm0) << beta;
    EXPECT_NEAR(s.failure, dmf, 1e-12 * dmf) << beta;
    // Along the path, failure where the mixed separation reaches dmf.
    const double c = 1.0 / std::sqrt(1 + beta * beta);
    const Path r = drive(p, c, beta * c, 1.2 * dmf, 60000);
    EXPECT_NEAR(r.failed_at, dmf, 1e-4 * dmf) << beta;
  }
}

TEST(CohesiveLaw, BenzeggaghKenaneEqualsPowerLawInPureModes) {
  CohesiveProperties pl = weak_dam(), bk = weak_dam();
  bk.criterion = MixedModeCriterion::benzeggagh_kenane;
  bk.exponent = 1.45;
  for (double beta : {0.0, 1e9}) {
    const auto a = mixed_mode_separations(pl, 1.0, beta), b = mixed_mode_separations(bk, 1.0, beta);
    EXPECT_NEAR(a.failure, b.failure, 1e-6 * a.failure);
  }
}

TEST(CohesiveLaw, CompressionNeverDamagesAndIsResistedByK) {
  const CohesiveProperties p = weak_dam();
  CohesiveState s;
  const double dn = -10.0 * p.normal_strength / p.stiffness;
  const CohesiveTraction t = update_cohesive(p, s, dn, Vec3::Zero(), 0.0, 0.0);
  EXPECT_EQ(s.damage, 0.0);
  EXPECT_FALSE(s.initiated);
  EXPECT_DOUBLE_EQ(t.normal, p.stiffness * dn);
  EXPECT_EQ(s.mode_mix(), -1.0);
}

TEST(CohesiveLaw, DamageNeverHealsAndUnloadingFollowsTheDamagedSlope) {
  const CohesiveProperties p = weak_dam();
  const double d0 = p.normal_strength / p.stiffness, df = 2.0 * p.mode_I_energy / p.normal_strength;
  CohesiveState s;
  const double mid = 0.5 * (d0 + df);
  update_cohesive(p, s, mid, Vec3::Zero(), 0.0, 0.0);
  const double D = s.damage;
  ASSERT_GT(D, 0.0);
  ASSERT_LT(D, 1.0);
  const CohesiveTraction back = update_cohesive(p, s, 0.3 * mid, Vec3::Zero(), mid, 0.0);
  EXPECT_EQ(s.damage, D);
  EXPECT_NEAR(back.normal / (0.3 * mid), (1.0 - D) * p.stiffness, 1e-9 * p.stiffness);
}

TEST(CohesiveLaw, RejectsStiffnessBelowTheBilinearLimit) {
  CohesiveProperties p = weak_dam();
  p.stiffness = 5e10;  // ts0^2/(2 GIIc) = 1.04e11
  try {
    validate(p, "[cohesive] ");
    FAIL() << "accepted K below the limit";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("stiffness = 5e+10"), std::string::npos) << e.what();
  }
}

ElasticMaterial rock() { return {2500.0, 38e9, 0.25}; }

TEST(CorotationalTetrahedron, UniformStrainGivesTheExactStress) {
  const Vec3 x0(0, 0, 0), x1(1, 0.1, 0), x2(0.2, 1, 0.1), x3(0.1, 0.3, 1.2);
  const TetReference ref = tet_reference(x0, x1, x2, x3);
  Mat3 E;
  E << 1e-4, 2e-5, -3e-5, 2e-5, -5e-5, 1e-5, -3e-5, 1e-5, 2e-4;  // symmetric: no rotation
  const Vec3 x[4] = {x0 + E * x0, x1 + E * x1, x2 + E * x2, x3 + E * x3};
  TetResponse r;
  tet_response(ref, rock(), x, r, true);
  const ElasticMaterial m = rock();
  Mat3 exact = 2 * m.mu() * E;
  exact.diagonal().array() += m.lambda() * E.trace();
  EXPECT_LT((r.stress - exact).norm() / exact.norm(), 1e-10);
}

TEST(CorotationalTetrahedron, RigidRotationIsStressFree) {
  const Vec3 x0(0, 0, 0), x1(1, 0, 0), x2(0, 1, 0), x3(0, 0, 1);
  const TetReference ref = tet_reference(x0, x1, x2, x3);
  const Mat3 R = Eigen::AngleAxisd(2.0, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 shift(5, -3, 2);
  const Vec3 x[4] = {R * x0 + shift, R * x1 + shift, R * x2 + shift, R * x3 + shift};
  TetResponse r;
  tet_response(ref, rock(), x, r, true);
  EXPECT_LT(r.stress.norm(), 1e-5 * 38e9 * 1e-10 + 1e-3);
  for (const auto& f : r.force) EXPECT_LT(f.norm(), 1e-3);
}

TEST(CorotationalTetrahedron, InvertedElementIsReported) {
  const Vec3 x0(0, 0, 0), x1(1, 0, 0), x2(0, 1, 0), x3(0, 0, 1);
  const TetReference ref = tet_reference(x0, x1, x2, x3);
  const Vec3 x[4] = {x0, x1, x2, Vec3(0, 0, -1)};
  TetResponse r;
  tet_response(ref, rock(), x, r);
  EXPECT_TRUE(r.inverted);
}

TEST(BlockMesh, BoxBlocksShareMatchingTriangles) {
  const BlockMesh m = box_blocks(Vec3(0, 0, 0), Vec3(2, 1, 1), {2, 1, 1});
  EXPECT_EQ(m.blocks, 2);
  EXPECT_EQ(m.tetrahedra.size(), 12u);
  EXPECT_EQ(m.interfaces.size(), 2u);    // one square face, two triangles
  EXPECT_EQ(m.outer_faces.size(), 20u);  // 2 x 12 cube triangles less the 4 shared
  double volume = 0.0;
  for (const auto& t : m.tetrahedra) volume += tetrahedron_volume(m.nodes[t[0]], m.nodes[t[1]], m.nodes[t[2]], m.nodes[t[3]]);
  EXPECT_NEAR(volume, 2.0, 1e-14);
  // a -> b normal points from block 0 (x < 1) into block 1.
  for (std::size_t e = 0; e < m.interfaces.size(); ++e) {
    const auto& f = m.interfaces[e];
    const Vec3 n = (m.nodes[f[1]] - m.nodes[f[0]]).cross(m.nodes[f[2]] - m.nodes[f[0]]);
    const int a = m.interface_blocks[e][0];
    EXPECT_GT(n.x() * (a == 0 ? 1.0 : -1.0), 0.0);
  }
  EXPECT_NEAR(worst_aspect_ratio(m), tetrahedron_aspect_ratio(m.nodes[m.tetrahedra[0][0]], m.nodes[m.tetrahedra[0][1]],
                                                              m.nodes[m.tetrahedra[0][2]], m.nodes[m.tetrahedra[0][3]]),
              1e-12);
}

FdemParams params_for(const BlockMesh& m) {
  FdemParams p;
  p.rock = rock();
  p.cohesive = weak_dam();
  p.fixed_nodes.assign(m.nodes.size(), 0);
  return p;
}

TEST(FdemSystem, InternalForcesSumToZeroAndBondedBlocksMoveTogether) {
  const BlockMesh m = box_blocks(Vec3(0, 0, 0), Vec3(2, 1, 1), {2, 1, 1});
  FdemSystem sys(m, params_for(m));
  std::vector<double> u(sys.dof_count()), f(sys.dof_count());
  for (std::size_t i = 0; i < u.size(); ++i) u[i] = 1e-7 * std::sin(0.7 * i);
  sys.forces(u, f);
  Vec3 total = Vec3::Zero();
  for (std::size_t i = 0; i < f.size(); i += 3) total += Vec3(f[i], f[i + 1], f[i + 2]);
  double scale = 0.0;
  for (double x : f) scale = std::max(scale, std::fabs(x));
  EXPECT_LT(total.norm(), 1e-10 * scale);
  // A uniform translation: no force at all.
  std::vector<double> t(sys.dof_count());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = (i % 3 == 0) ? 0.3 : 0.0;
  sys.reset_history();
  sys.forces(t, f);
  for (double x : f) EXPECT_NEAR(x, 0.0, 1e-3);
}

// Damage is history, committed once per step: evaluating the forces again at the same
// displacement gives the same forces and advances nothing until commit_history().
TEST(FdemSystem, ForcesEvaluateAndCommitHistoryAdvances) {
  const BlockMesh m = box_blocks(Vec3(0, 0, 0), Vec3(2, 1, 1), {2, 1, 1});
  FdemSystem sys(m, params_for(m));
  std::vector<double> u(sys.dof_count(), 0.0), f1(sys.dof_count()), f2(sys.dof_count());
  // Open the interface past its peak: the right block moves along x by 3 tn0 / K.
  const double open = 3.0 * weak_dam().normal_strength / weak_dam().stiffness;
  for (std::size_t i = 0; i < m.nodes.size(); ++i)
    if (m.node_block[i] == 1) u[3 * i] = open;
  sys.forces(u, f1);
  sys.forces(u, f2);
  EXPECT_EQ(f1, f2);
  for (std::size_t e = 0; e < m.interfaces.size(); ++e) EXPECT_EQ(sys.element_damage(e), 0.0);  // not committed
  sys.commit_history();
  double damage = 0.0;
  for (std::size_t e = 0; e < m.interfaces.size(); ++e) damage = std::max(damage, sys.element_damage(e));
  EXPECT_GT(damage, 0.0);
  // Closing half way: damage never heals.
  std::vector<double> half(u.size(), 0.0);
  for (std::size_t i = 0; i < u.size(); ++i) half[i] = 0.5 * u[i];
  sys.forces(half, f2);
  sys.commit_history();
  double damage_after = 0.0;
  for (std::size_t e = 0; e < m.interfaces.size(); ++e) damage_after = std::max(damage_after, sys.element_damage(e));
  EXPECT_EQ(damage_after, damage);
}

TEST(FdemSystem, FreeVibrationConservesEnergy) {
  const BlockMesh m = box_blocks(Vec3(0, 0, 0), Vec3(2, 1, 1), {2, 1, 1});
  FdemSystem sys(m, params_for(m));
  std::vector<double> u0(sys.dof_count(), 0.0), v0(sys.dof_count(), 0.0);
  // A smooth stretch: the central-difference energy error of a mode grows as (omega dt)^2,
  // so a rough field near the highest modes would measure the scheme, not the forces.
  for (std::size_t i = 0; i < m.nodes.size(); ++i) u0[3 * i] = 1e-6 * (m.nodes[i].x() - 1.0);
  const double dt = 0.2 * sys.stable_step();
  CentralDifference cd(sys, u0, v0, dt);
  const double e0 = sys.strain_energy(u0);
  double worst = 0.0;
  for (int n = 0; n < 2000; ++n) {
    cd.step();
    const double e = cd.kinetic_energy() + sys.strain_energy(cd.displacement());
    worst = std::max(worst, std::fabs(e - e0) / e0);
  }
  EXPECT_LT(worst, 1e-2);
  EXPECT_EQ(sys.damage_statistics().damaged, 0);
}

}  // namespace
}  // namespace sphfdem

namespace sphfdem {
namespace {

double outer_area(const BlockMesh& m) {
  double a = 0.0;
  for (const auto& f : m.outer_faces) a += 0.5 * (m.nodes[f[1]] - m.nodes[f[0]]).cross(m.nodes[f[2]] - m.nodes[f[0]]).norm();
  return a;
}

TEST(VoronoiBlocks, FillTheBoxWithMatchingInterfaces) {
  VoronoiBlockParams p;
  p.min = Vec3(0, 0, 0);
  p.max = Vec3(10, 6, 4);
  p.block_size = 2.0;
  const BlockMesh m = voronoi_blocks(p);  // check_block_mesh runs inside
  EXPECT_EQ(m.blocks, 30);
  EXPECT_NEAR(mesh_volume(m), 240.0, 1e-9 * 240.0);
  // The outer faces are exactly the box surface: no gaps inside, nothing sticks out.
  EXPECT_NEAR(outer_area(m), 2 * (10 * 6 + 10 * 4 + 6 * 4), 1e-9 * 248);
  EXPECT_GT(m.interfaces.size(), 100u);
  for (const auto& f : m.outer_faces) {
    bool on_plane = false;
    for (int d = 0; d < 3; ++d) {
      const double c = m.nodes[f[0]][d];
      if ((c == p.min[d] || c == p.max[d]) && m.nodes[f[1]][d] == c && m.nodes[f[2]][d] == c) on_plane = true;
    }
    EXPECT_TRUE(on_plane);
  }
}

// The quality rule of the Voronoi mesher: corners closer than merge_fraction * block_size are
// merged, and a face whose fan about its centre would leave a tetrahedron lower than
// fan_altitude * block_size is cut instead by the polygon triangulation whose worst tetrahedron
// (on either side) is highest. What the stable step needs follows: bounded smallest altitudes,
// edges, dihedral angles and aspect ratios. Bounds measured over these seeds at merge 0.16, with
// margin: altitude >= 0.064 L, edge >= 0.118 L, dihedral >= 7.15 deg, aspect ratio <= 7.1 (the
// dam's fan mesh at 0.1 had aspect ratio 17.3). The box stays exactly filled, also with corners
// merged onto the box's faces.
TEST(VoronoiBlocks, MergedCornersBoundTheTetrahedraQuality) {
  for (long seed = 1; seed <= 5; ++seed) {
    VoronoiBlockParams p;
    p.min = Vec3(0, 0, 0);
    p.max = Vec3(12, 8, 6);
    p.block_size = 2.0;
    p.seed = seed;
    p.merge_fraction = 0.16;
    const BlockMesh m = voronoi_blocks(p);
    EXPECT_NEAR(mesh_volume(m), 576.0, 1e-12 * 576.0) << "seed " << seed;
    EXPECT_NEAR(outer_area(m), 2 * (12 * 8 + 12 * 6 + 8 * 6), 1e-9 * 432) << "seed " << seed;
    double min_edge = INFINITY, min_height = INFINITY, min_dihedral = INFINITY;
    static constexpr int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    for (const auto& t : m.tetrahedra) {
      Vec3 x[4], n[4];
      for (int k = 0; k < 4; ++k) x[k] = m.nodes[t[k]];
      double largest = 0.0;
      for (int k = 0; k < 4; ++k) {
        n[k] = (x[faces[k][1]] - x[faces[k][0]]).cross(x[faces[k][2]] - x[faces[k][0]]);
        largest = std::max(largest, n[k].norm());
        n[k].normalize();
      }
      min_height = std::min(min_height, 6.0 * tetrahedron_volume(x[0], x[1], x[2], x[3]) / largest);
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) {
          min_edge = std::min(min_edge, (x[a] - x[b]).norm());
          // interior dihedral angle between faces a and b: pi minus the angle of their outward normals
          min_dihedral = std::min(min_dihedral, M_PI - std::acos(std::clamp(n[a].dot(n[b]), -1.0, 1.0)));
        }
    }
    EXPECT_GE(min_edge, 0.1 * p.block_size) << "seed " << seed;
    EXPECT_GE(min_height, 0.05 * p.block_size) << "seed " << seed;
    EXPECT_GE(min_dihedral * 180.0 / M_PI, 5.0) << "seed " << seed;
    EXPECT_LE(worst_aspect_ratio(m), 10.0) << "seed " << seed;
  }
}

TEST(VoronoiBlocks, SameSeedSameBlocksOtherSeedOtherBlocks) {
  VoronoiBlockParams p;
  p.min = Vec3(0, 0, 0);
  p.max = Vec3(8, 4, 4);
  p.block_size = 2.0;
  const BlockMesh a = voronoi_blocks(p), b = voronoi_blocks(p);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) ASSERT_EQ(a.nodes[i], b.nodes[i]);
  EXPECT_EQ(a.tetrahedra, b.tetrahedra);
  p.seed = 2;
  const BlockMesh c = voronoi_blocks(p);
  EXPECT_NE(a.nodes.size() == c.nodes.size() && a.nodes[0] == c.nodes[0], true);
}

}  // namespace
}  // namespace sphfdem

namespace sphfdem {
namespace {

// Two unit cubes (6 tetrahedra each), the upper one's bottom face pressed into the lower one's
// top face by `gap` and slid sideways by `slide`.
struct TwoCubes {
  BlockMesh mesh = merge_block_meshes(box_blocks(Vec3(0, 0, 0), Vec3(1, 1, 1), {1, 1, 1}),
                                      box_blocks(Vec3(0.2, 0.3, 1.0), Vec3(1.2, 1.3, 2.0), {1, 1, 1}));
  std::vector<double> positions(double gap, double slide) const {
    std::vector<double> x(3 * mesh.nodes.size());
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
      Vec3 p = mesh.nodes[i];
      if (mesh.node_block[i] == 1) p += Vec3(slide, 0, -gap);
      for (int d = 0; d < 3; ++d) x[3 * i + d] = p[d];
    }
    return x;
  }
};

TEST(BlockContact, PenetrationGivesPenaltyForceAndEqualReaction) {
  TwoCubes c;
  ASSERT_TRUE(c.mesh.interfaces.empty());  // apart by a face offset: not bonded
  BlockContactParams p{1e10, 0.0, 0.05, 1.0};
  BlockContact contact(c.mesh, p);
  ASSERT_TRUE(contact.needed());  // two assemblies
  const double gap = 1e-4;
  const auto x = c.positions(gap, 0.0);
  std::vector<double> f(x.size(), 0.0);
  contact.add_forces(x.data(), x.data(), f.data());
  Vec3 upper = Vec3::Zero(), lower = Vec3::Zero();
  for (std::size_t i = 0; i < c.mesh.nodes.size(); ++i)
    (c.mesh.node_block[i] == 1 ? upper : lower) += Vec3(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
  EXPECT_NEAR((upper + lower).norm(), 0.0, 1e-6 * upper.norm());  // action = reaction
  EXPECT_GT(upper.z(), 0.0);
  EXPECT_GT(contact.active_contacts(), 0);
  EXPECT_NEAR(contact.max_penetration(), gap, 1e-12);
  // Each slave carries k A_s g; the slaves of both sides inside the overlap add up to about
  // k g times the overlap area (0.8 x 0.7), counted from each side.
  EXPECT_GT(upper.z(), 0.5 * p.normal_stiffness * gap * 0.56);
  EXPECT_LT(upper.z(), 2.5 * p.normal_stiffness * gap * 0.56);
  // Just apart: nothing.
  const auto apart = c.positions(-1e-4, 0.0);
  std::fill(f.begin(), f.end(), 0.0);
  contact.add_forces(apart.data(), x.data(), f.data());
  for (double v : f) EXPECT_EQ(v, 0.0);
}

TEST(BlockContact, FrictionSticksThenSlidesAtMuTimesNormal) {
  TwoCubes c;
  const double mu = 0.5;
  BlockContactParams p{1e10, mu, 0.05, 1.0};
  BlockContact contact(c.mesh, p);
  const double gap = 1e-4;
  std::vector<double> prev = c.positions(gap, 0.0), f(prev.size(), 0.0);
  contact.add_forces(prev.data(), prev.data(), f.data());
  contact.commit_history();  // each call is a step: its stick springs carry over
  auto totals = [&](const std::vector<double>& force) {
    Vec3 upper = Vec3::Zero();
    for (std::size_t i = 0; i < c.mesh.nodes.size(); ++i)
      if (c.mesh.node_block[i] == 1) upper += Vec3(force[3 * i], force[3 * i + 1], force[3 * i + 2]);
    return upper;
  };
  // A slide far below the stick limit: tangential force k * slide per contact, below mu Fn.
  double slide = 0.0;
  Vec3 t = Vec3::Zero();
  bool stuck_seen = false, slid_seen = false;
  for (int k = 1; k <= 40; ++k) {
    slide += 5e-6;
    const auto x = c.positions(gap, slide);
    std::fill(f.begin(), f.end(), 0.0);
    contact.add_forces(x.data(), prev.data(), f.data());
    contact.commit_history();
    prev = x;
    t = totals(f);
    const double ratio = -t.x() / t.z();  // friction opposes the slide of the upper block
    if (ratio > 0.0 && ratio < mu - 1e-6) stuck_seen = true;
    if (std::fabs(ratio - mu) < 1e-9) slid_seen = true;
    EXPECT_LE(ratio, mu + 1e-9);
  }
  EXPECT_TRUE(stuck_seen);
  EXPECT_TRUE(slid_seen);
}

}  // namespace
}  // namespace sphfdem

namespace sphfdem {
namespace {

const std::filesystem::path data = std::filesystem::path(SPHFDEM_SOURCE_DIR) / "tests" / "data";

TEST(GmshReader, PhysicalVolumesBecomeBlocksWithAnInterface) {
  const BlockMesh m = read_gmsh_blocks(data / "two_blocks.msh");
  EXPECT_EQ(m.blocks, 2);
  EXPECT_EQ(m.tetrahedra.size(), 2u);
  EXPECT_EQ(m.nodes.size(), 8u);  // the three shared nodes split, one copy per block
  ASSERT_EQ(m.interfaces.size(), 1u);
  EXPECT_EQ(m.outer_faces.size(), 6u);
  EXPECT_NEAR(mesh_volume(m), 2.0 / 6.0, 1e-15);
}

TEST(GmshReader, MalformedFilesNameTheLineAndTheProblem) {
  auto message = [](const std::filesystem::path& f) {
    try {
      (void)read_gmsh_blocks(f);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::input);
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string token = message(data / "bad_token.msh");
  EXPECT_NE(token.find("bad_token.msh:31:"), std::string::npos) << token;
  EXPECT_NE(token.find("\"x\""), std::string::npos) << token;
  const std::string version = message(data / "bad_version.msh");
  EXPECT_NE(version.find("bad_version.msh:2:"), std::string::npos) << version;
  EXPECT_NE(version.find("4.1"), std::string::npos) << version;
  EXPECT_NE(message(data / "no_such.msh").find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace sphfdem

namespace sphfdem {
namespace {

// Found by fuzzing the Gmsh reader (tests/fuzz/, issue 14): meshes that broke the block mesh's
// invariants reached them as internal errors (exit 4), or passed a NaN volume on. Each is the
// file's fault: Error(input) naming the file and what is allowed.
// A minimal MSH 4.1 file: block b is volume entity b + 1 with physical tag 101 + b; tets are
// (block, four 1-based node tags).
std::string small_msh(const std::vector<Vec3>& nodes, const std::vector<std::pair<int, std::array<int, 4>>>& tets,
                      int blocks) {
  std::ostringstream s;
  s.precision(17);
  s << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 0 " << blocks << "\n";
  for (int b = 0; b < blocks; ++b) s << b + 1 << " 0 0 0 1 1 1 1 " << 101 + b << " 0\n";
  s << "$EndEntities\n$Nodes\n1 " << nodes.size() << " 1 " << nodes.size() << "\n3 1 0 " << nodes.size() << "\n";
  for (std::size_t i = 0; i < nodes.size(); ++i) s << i + 1 << "\n";
  for (const Vec3& x : nodes) s << x.x() << " " << x.y() << " " << x.z() << "\n";
  s << "$EndNodes\n$Elements\n" << blocks << " " << tets.size() << " 1 " << tets.size() << "\n";
  int tag = 1;
  for (int b = 0; b < blocks; ++b) {
    long count = 0;
    for (const auto& t : tets) count += t.first == b;
    s << "3 " << b + 1 << " 4 " << count << "\n";
    for (const auto& [block, n] : tets)
      if (block == b) s << tag++ << " " << n[0] << " " << n[1] << " " << n[2] << " " << n[3] << "\n";
  }
  s << "$EndElements\n";
  return s.str();
}

std::string gmsh_failure(const std::string& text, const std::string& name) {
  test::TempDir dir("gmsh_fuzz");
  test::write_file(dir / name, text);
  try {
    (void)read_gmsh_blocks(dir / name);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input) << e.what();
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    return e.what();
  }
  return "accepted";
}

TEST(GmshReader, FuzzFoundMeshesAreInputErrors) {
  const std::vector<Vec3> tet = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  // The reference: one tetrahedron is read.
  EXPECT_EQ(gmsh_failure(small_msh(tet, {{0, {1, 2, 3, 4}}}, 1), "one.msh"), "accepted");
  // Coordinates whose volume overflows to infinity or NaN.
  const std::vector<Vec3> huge = {Vec3(0, 0, 0), Vec3(1e200, 0, 0), Vec3(0, 1e200, 0), Vec3(0, 0, 1e200)};
  std::string m = gmsh_failure(small_msh(huge, {{0, {1, 2, 3, 4}}}, 1), "huge.msh");
  EXPECT_NE(m.find("overflows"), std::string::npos) << m;
  // A tetrahedron listed twice.
  m = gmsh_failure(small_msh(tet, {{0, {1, 2, 3, 4}}, {0, {2, 1, 4, 3}}}, 1), "twice.msh");
  EXPECT_NE(m.find("listed twice"), std::string::npos) << m;
  // Three tetrahedra of one block on one face (apexes at z = 1, 2 and -1).
  std::vector<Vec3> fan = tet;
  fan.push_back(Vec3(0, 0, 2));
  fan.push_back(Vec3(0, 0, -1));
  m = gmsh_failure(small_msh(fan, {{0, {1, 2, 3, 4}}, {0, {1, 2, 3, 5}}, {0, {1, 2, 3, 6}}}, 1), "fan.msh");
  EXPECT_NE(m.find("more than two tetrahedra"), std::string::npos) << m;
  // Two node tags at one point in one block.
  std::vector<Vec3> twin = tet;
  twin.push_back(Vec3(1, 0, 0));
  twin.push_back(Vec3(1, 1, 1));
  m = gmsh_failure(small_msh(twin, {{0, {1, 2, 3, 4}}, {0, {5, 3, 4, 6}}}, 1), "twin.msh");
  EXPECT_NE(m.find("lie at the same point"), std::string::npos) << m;
  // Three blocks on one place: the same tetrahedron in each.
  m = gmsh_failure(small_msh(tet, {{0, {1, 2, 3, 4}}, {1, {1, 2, 3, 4}}, {2, {1, 2, 3, 4}}}, 3), "three.msh");
  EXPECT_NE(m.find("do not fit together"), std::string::npos) << m;
}

}  // namespace
}  // namespace sphfdem
