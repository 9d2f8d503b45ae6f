// Geometry: point-triangle projection, STL and OBJ readers, primitives.
#include <gtest/gtest.h>

#include <array>

#include <cmath>

#include "contact/particle_surface.hpp"
#include "core/error.hpp"
#include "core/random.hpp"
#include "geometry/triangle_mesh.hpp"

namespace sphfdem {
namespace {

const std::filesystem::path surfaces = std::filesystem::path(SPHFDEM_SOURCE_DIR) / "tests" / "data" / "surfaces";

Vec3 closest(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  double w[3];
  closest_point_on_triangle(p, a, b, c, w);
  EXPECT_GE(w[0], -1e-15);
  EXPECT_GE(w[1], -1e-15);
  EXPECT_GE(w[2], -1e-15);
  EXPECT_NEAR(w[0] + w[1] + w[2], 1.0, 1e-14);
  return w[0] * a + w[1] * b + w[2] * c;
}

TEST(PointTriangle, FaceEdgesAndVertices) {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 1, 0);
  EXPECT_LT((closest(Vec3(0.5, 0.25, 3), a, b, c) - Vec3(0.5, 0.25, 0)).norm(), 1e-15);   // face
  EXPECT_LT((closest(Vec3(1, -2, 1), a, b, c) - Vec3(1, 0, 0)).norm(), 1e-15);            // edge ab
  EXPECT_LT((closest(Vec3(-1, 0.5, 0), a, b, c) - Vec3(0, 0.5, 0)).norm(), 1e-15);        // edge ac
  EXPECT_LT((closest(Vec3(3, 3, 0), a, b, c) - Vec3(1.6, 0.2, 0)).norm(), 1e-14);         // edge bc
  EXPECT_LT((closest(Vec3(-1, -1, 2), a, b, c) - a).norm(), 1e-15);                       // vertex a
  EXPECT_LT((closest(Vec3(5, -1, 0), a, b, c) - b).norm(), 1e-15);                        // vertex b
  EXPECT_LT((closest(Vec3(-0.5, 3, -1), a, b, c) - c).norm(), 1e-15);                     // vertex c
}

TEST(PointTriangle, NoPointOfTheTriangleIsCloserThanTheProjection) {
  // Against brute force over a fine barycentric lattice, for random points and triangles.
  Random rng(4);
  for (int trial = 0; trial < 200; ++trial) {
    Vec3 v[4];
    for (auto& x : v) x = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec3 q = closest(v[3] * 2.0, v[0], v[1], v[2]);
    const double d = (q - 2.0 * v[3]).norm();
    double brute = INFINITY;
    const int n = 60;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double s = double(i) / n, t = double(j) / n;
        brute = std::min(brute, ((1 - s - t) * v[0] + s * v[1] + t * v[2] - 2.0 * v[3]).norm());
      }
    EXPECT_LE(d, brute + 1e-12) << trial;
    EXPECT_GE(d, brute - 0.05) << trial;  // the lattice is 1/60 of the triangle
  }
}

TEST(SurfaceReaders, AsciiAndBinaryStlAgree) {
  const TriangleMesh a = read_stl(surfaces / "tetra.stl"), b = read_stl(surfaces / "tetra_binary.stl");
  ASSERT_EQ(a.triangles.size(), 4u);
  ASSERT_EQ(b.triangles.size(), 4u);
  EXPECT_EQ(a.vertices.size(), 4u);  // corners merged
  EXPECT_EQ(b.vertices.size(), 4u);
  EXPECT_NEAR(a.area(), 1.5 + 0.5 * std::sqrt(3.0), 1e-14);
  EXPECT_NEAR(b.area(), a.area(), 1e-6);
  EXPECT_NEAR(a.normal(3).dot(Vec3(1, 1, 1).normalized()), 1.0, 1e-14);  // outward
  EXPECT_NEAR(read_stl(surfaces / "tetra.stl", 1e-3).area(), 1e-6 * a.area(), 1e-18);
}

TEST(SurfaceReaders, ObjQuadIsFannedAndNegativeIndicesWork) {
  const TriangleMesh m = read_surface(surfaces / "square.obj");
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_NEAR(m.area(), 1.0, 1e-15);
  EXPECT_NEAR(m.normal(0).z(), 1.0, 1e-15);
}

std::string failure(const std::filesystem::path& f) {
  try {
    (void)read_surface(f);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    return e.what();
  }
  return "accepted";
}

TEST(SurfaceReaders, MalformedFilesNameFileLineAndProblem) {
  std::string m = failure(surfaces / "bad_number.stl");
  EXPECT_NE(m.find("bad_number.stl:5:"), std::string::npos) << m;
  EXPECT_NE(m.find("\"one\""), std::string::npos) << m;
  m = failure(surfaces / "truncated.stl");
  EXPECT_NE(m.find("ends inside a facet"), std::string::npos) << m;
  m = failure(surfaces / "short_binary.stl");
  EXPECT_NE(m.find("neither a binary STL"), std::string::npos) << m;
  m = failure(surfaces / "bad_index.obj");
  EXPECT_NE(m.find("bad_index.obj:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("out of range"), std::string::npos) << m;
  m = failure(surfaces / "missing.stl");
  EXPECT_NE(m.find("cannot open"), std::string::npos) << m;
  m = failure(surfaces / "tetra.ply");
  EXPECT_NE(m.find(".stl or .obj"), std::string::npos) << m;
}

TEST(SurfacePrimitives, BoxIsClosedWithOutwardNormals) {
  const TriangleMesh box = box_mesh(Vec3(0, 0, 0), Vec3(1, 2, 3));
  EXPECT_EQ(box.triangles.size(), 12u);
  EXPECT_NEAR(box.area(), 2 * (2 + 3 + 6), 1e-14);
  const Vec3 centre(0.5, 1, 1.5);
  for (std::size_t t = 0; t < box.triangles.size(); ++t)
    EXPECT_GT(box.normal(t).dot(box.vertices[box.triangles[t][0]] - centre), 0.0);
  const TriangleMesh r = rectangle_mesh(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 3, 0));
  EXPECT_NEAR(r.area(), 6.0, 1e-15);
  EXPECT_NEAR(r.normal(1).z(), 1.0, 1e-15);
}

}  // namespace
}  // namespace sphfdem

// Particle-surface contact through a whole SPH run: a periodic layer of water at rest on a
// contact floor carries its weight, on 1 and 2 threads alike.
#include "io/csv_series.hpp"
#include "model/model.hpp"
#include "scene/scene.hpp"
#include "test_support.hpp"

namespace sphfdem {
namespace {

TEST(ParticleSurfaceContact, FloorCarriesTheWeightOfALayerAtRest) {
  const Scene scene = read_scene(std::filesystem::path(SPHFDEM_SOURCE_DIR) / "tests" / "data" / "hydrostatic_layer.toml");
  test::TempDir dir("layer");
  std::string hash[2];
  for (int threads : {1, 2}) {
    RunOptions o;
    o.quiet = true;
    o.threads = threads;
    o.out_dir = dir / std::to_string(threads);
    hash[threads - 1] = run_scene(scene, o).state_hash;
  }
  EXPECT_EQ(hash[0], hash[1]);
  const CsvTable t = read_csv(dir / "1" / "series.csv");
  const auto time = t.values("time [s]"), fz = t.values("force_floor_z [N]");
  const double weight = 1000.0 * 0.32 * 0.32 * 0.32 * 9.81;
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < time.size(); ++i)
    if (time[i] > 0.25) sum += -fz[i], ++n;
  EXPECT_NEAR(sum / n, weight, 0.02 * weight);
  EXPECT_LT(t.values("kinetic_energy [J]").back(), 1e-3 * weight * 0.16);  // at rest: KE << m g H/2
  EXPECT_EQ(t.values("frictional_work [J]").back(), 0.0);                  // frictionless floor
}

}  // namespace
}  // namespace sphfdem

namespace sphfdem {
namespace {

TEST(ParticleSurfaceContact, PenaltyStickAndSlipOnOneParticle) {
  ContactSurface ground;
  ground.name = "floor";
  ground.mesh = rectangle_mesh(Vec3(-1, -1, 0), Vec3(2, 0, 0), Vec3(0, 2, 0));
  ground.friction = 0.5;
  ground.stiffness = 1000.0;
  ParticleSurfaceContact contact({ground}, 0.01);
  const double m = 0.1, depth = 0.002;
  double x = 0.1, y = 0.2, z = 0.01 - depth;  // 2 mm into the 10 mm thickness
  double vx = 1.0, vy = 0.0, vz = 0.0, ax = 0.0, ay = 0.0, az = 0.0;
  contact.normal_forces(1, &x, &y, &z, &vx, &vy, &vz, &m, &ax, &ay, &az);
  EXPECT_NEAR(az, 1000.0 * depth / m, 1e-9);  // Eq. 8: F_n = k_p d_p
  EXPECT_NEAR(ax, 0.0, 1e-9);
  EXPECT_EQ(contact.contacts(), 1);
  // Slip: mu F_n dt / m = 0.5 * 2 N * 0.01 s / 0.1 kg = 0.1 m/s taken off, no more.
  contact.friction(1, 0.01, &m, &vx, &vy, &vz);
  EXPECT_NEAR(vx, 0.9, 1e-12);
  EXPECT_NEAR(contact.frictional_work(), 0.5 * m * (1.0 - 0.81), 1e-12);
  EXPECT_NEAR(contact.surface_force(0).x(), -(-0.1 * m / 0.01), 1e-9);  // the particle drags the floor along +x
  EXPECT_NEAR(contact.surface_force(0).z(), -2.0, 1e-12);
  // Stick: a slow particle is stopped within the kick, and its kinetic energy is the work.
  vx = 0.05;
  const double before = contact.frictional_work();
  contact.friction(1, 0.01, &m, &vx, &vy, &vz);
  EXPECT_EQ(vx, 0.0);
  EXPECT_NEAR(contact.frictional_work() - before, 0.5 * m * 0.05 * 0.05, 1e-15);
  // Out of reach: nothing.
  z = 0.02;
  ax = ay = az = 0.0;
  contact.normal_forces(1, &x, &y, &z, &vx, &vy, &vz, &m, &ax, &ay, &az);
  EXPECT_EQ(az, 0.0);
  EXPECT_EQ(contact.contacts(), 0);
}

TEST(ParticleSurfaceContact, DeformableFaceTakesTheReactionByBarycentricWeights) {
  // One triangle of a structure, nodes 0 1 2 of 4 (node 3 unused), normal +z, moving at
  // (0.2, 0, 0); one particle inside the contact thickness above it.
  ContactSurface face;
  face.name = "structure";
  face.stiffness = 1000.0;
  face.friction = 0.5;
  ParticleSurfaceContact contact({}, 0.01);
  contact.add_deformable(face, {{0, 1, 2}}, 4);
  const double xs[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5};
  const double vs[12] = {0.2, 0, 0, 0.2, 0, 0, 0.2, 0, 0, 0, 0, 0};
  contact.update_deformable(xs, vs);
  const double m = 0.1;
  double x = 0.2, y = 0.3, z = 0.008, vx = 1.0, vy = 0.0, vz = 0.0, ax = 0, ay = 0, az = 0;
  contact.normal_forces(1, &x, &y, &z, &vx, &vy, &vz, &m, &ax, &ay, &az);
  EXPECT_NEAR(az * m, 1000.0 * 0.002, 1e-12);  // Eq. 8
  // Friction acts on the velocity relative to the face: 0.8 m/s, slip by mu F_n dt / m = 0.1.
  contact.friction(1, 0.01, &m, &vx, &vy, &vz);
  EXPECT_NEAR(vx, 0.9, 1e-12);
  double f[12] = {0};
  const double inverse_mass[12] = {1, 1, 1, 2, 2, 2, 4, 4, 4, 1, 1, 1};
  const double k_over_m = contact.add_node_reactions(f, inverse_mass);
  // Weights of (0.2, 0.3) on the triangle: 0.5, 0.2, 0.3; the reactions sum to minus the
  // particle's force, normal and friction.
  const double w[3] = {0.5, 0.2, 0.3};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(f[3 * k + 2], -w[k] * 2.0, 1e-12);
    EXPECT_NEAR(f[3 * k + 0], -w[k] * (-0.1 * m / 0.01), 1e-12);
  }
  EXPECT_EQ(f[9] + f[10] + f[11], 0.0);
  EXPECT_NEAR(k_over_m, std::max({0.5 * 1000.0 * 1, 0.2 * 1000.0 * 2, 0.3 * 1000.0 * 4}), 1e-9);
  const Vec3 total = contact.surface_force(0);
  EXPECT_NEAR(total.z(), f[2] + f[5] + f[8], 1e-12);
  EXPECT_NEAR(contact.spring_energy(), 0.5 * 1000.0 * 0.002 * 0.002, 1e-15);
  // The face moves away: the particle is out of reach.
  const double xs2[12] = {0, 0, -1, 1, 0, -1, 0, 1, -1, 5, 5, 5};
  contact.update_deformable(xs2, vs);
  ax = ay = az = 0.0;
  contact.normal_forces(1, &x, &y, &z, &vx, &vy, &vz, &m, &ax, &ay, &az);
  EXPECT_EQ(contact.contacts(), 0);
}

TEST(ParticleSurfaceContact, CornerParticleFeelsBothSurfaces) {
  ContactSurface ground, wall;
  ground.mesh = rectangle_mesh(Vec3(-1, -1, 0), Vec3(2, 0, 0), Vec3(0, 2, 0));  // normal +z
  wall.mesh = rectangle_mesh(Vec3(0, -1, -1), Vec3(0, 2, 0), Vec3(0, 0, 2));   // normal +x
  ground.stiffness = wall.stiffness = 1000.0;
  ParticleSurfaceContact contact({ground, wall}, 0.01);
  const double m = 1.0, zero = 0.0;
  double x = 0.008, y = 0.0, z = 0.007, ax = 0, ay = 0, az = 0;
  contact.normal_forces(1, &x, &y, &z, &zero, &zero, &zero, &m, &ax, &ay, &az);
  EXPECT_NEAR(ax, 1000.0 * 0.002, 1e-9);
  EXPECT_NEAR(az, 1000.0 * 0.003, 1e-9);
}

// A plate of finite height (a flume's measuring plate, which sand may overtop): a particle that
// went over its top edge and sits just behind it is pushed on, away from the plate, when the plate
// is two-sided; a one-sided surface takes it for one that came through and pushes it back through
// (the Bingham flume at a 0.3 m plate: a particle thrown back at 222 m/s). In front both push the
// same, and a particle above the top edge is pushed away from the edge.
TEST(ParticleSurfaceContact, TwoSidedPlatePushesAParticleBehindItAway) {
  ContactSurface plate;
  plate.mesh = rectangle_mesh(Vec3(0, -1, 0), Vec3(0, 0, 0.3), Vec3(0, 2, 0));  // normal -x, top edge z = 0.3
  plate.stiffness = 1000.0;
  const double m = 1.0, zero = 0.0, y = 0.0;
  const auto push = [&](bool two_sided, double x, double z) {
    ContactSurface s = plate;
    s.two_sided = two_sided;
    ParticleSurfaceContact contact({s}, 0.01);
    double ax = 0, ay = 0, az = 0;
    contact.normal_forces(1, &x, &y, &z, &zero, &zero, &zero, &m, &ax, &ay, &az);
    return std::array<double, 2>{ax, az};
  };
  EXPECT_NEAR(push(false, 0.004, 0.2)[0], -1000.0 * 0.014, 1e-9);  // behind, one-sided: back through
  EXPECT_NEAR(push(true, 0.004, 0.2)[0], 1000.0 * 0.006, 1e-9);    // behind, two-sided: on, away
  for (bool two_sided : {false, true}) {
    EXPECT_NEAR(push(two_sided, -0.004, 0.2)[0], -1000.0 * 0.006, 1e-9);  // in front
    const auto over = push(two_sided, 0.0, 0.305);                         // over the top edge
    EXPECT_NEAR(over[0], 0.0, 1e-12);
    EXPECT_NEAR(over[1], 1000.0 * 0.005, 1e-9);
  }
}

// Found by fuzzing the STL reader (tests/fuzz/, issue 14): finite coordinates whose cross
// product overflows passed the zero-area test and gave NaN normals.
TEST(SurfaceReaders, TrianglesWhoseAreaOverflowsAreRefused) {
  test::TempDir dir("stl_overflow");
  test::write_file(dir / "huge.stl", "solid h\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e300 0 0\n"
                                     "vertex 0 1e300 0\nendloop\nendfacet\nendsolid h\n");
  std::string m = failure(dir / "huge.stl");
  EXPECT_NE(m.find("huge.stl:7:"), std::string::npos) << m;  // the facet's endloop
  EXPECT_NE(m.find("area overflows"), std::string::npos) << m;
  // The same through a scale: coordinates of 1e30 are fine, times 1e60 they are not.
  test::write_file(dir / "scaled.obj", "v 0 0 0\nv 1e30 0 0\nv 0 1e30 0\nf 1 2 3\n");
  EXPECT_NO_THROW((void)read_obj(dir / "scaled.obj", 1.0));
  try {
    (void)read_obj(dir / "scaled.obj", 1e60);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::input);
    EXPECT_NE(std::string(e.what()).find("area overflows"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sphfdem
