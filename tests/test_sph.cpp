// SPH building blocks: kernels (partition of unity, gradient consistency), the neighbour grid
// against brute force (periodic wrap included), Tait EOS, rheology at its branch points, the
// tensor renormalisation of the viscous Laplacian on sheared and disordered neighbourhoods.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <map>
#include <set>

#include "core/random.hpp"
#ifdef _OPENMP
#include <omp.h>
#endif
#include "sph/candidate_filter.hpp"
#include "sph/eos_tait.hpp"
#include "sph/implicit_viscosity.hpp"
#include "sph/pair_shear_rate.hpp"
#include "sph/kernel.hpp"
#include "sph/laplacian_correction.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/pair_schedule.hpp"
#include "sph/particle_arrays.hpp"
#include "sph/rheology.hpp"

namespace sphfdem {
namespace {

// Sums over a cubic lattice of spacing dp around a point offset by `shift` from a site.
template <class K>
void lattice_sums(const K& k, double dp, const double shift[3], double& sum_w, double grad[3], double moment[3][3]) {
  sum_w = 0.0;
  for (int a = 0; a < 3; ++a) {
    grad[a] = 0.0;
    for (int b = 0; b < 3; ++b) moment[a][b] = 0.0;
  }
  const int n = static_cast<int>(std::ceil(k.support() / dp)) + 1;
  const double vol = dp * dp * dp;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int l = -n; l <= n; ++l) {
        const double d[3] = {shift[0] - i * dp, shift[1] - j * dp, shift[2] - l * dp};
        const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        sum_w += vol * k.w(r);
        const double f = r > 0 ? k.grad_factor(r) : 0.0;
        for (int a = 0; a < 3; ++a) {
          grad[a] += vol * f * d[a];
          for (int b = 0; b < 3; ++b) moment[a][b] += -vol * f * d[a] * d[b];
        }
      }
}

template <class K>
void check_kernel(const K& k, double dp, double tol_unity, double tol_moment) {
  const double shifts[3][3] = {{0, 0, 0}, {0.3 * dp, 0.1 * dp, -0.2 * dp}, {0.5 * dp, 0.5 * dp, 0.5 * dp}};
  for (const auto& s : shifts) {
    double w, g[3], m[3][3];
    lattice_sums(k, dp, s, w, g, m);
    EXPECT_NEAR(w, 1.0, tol_unity) << "partition of unity";
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(g[a], 0.0, tol_unity / dp) << "sum of gradients";
      for (int b = 0; b < 3; ++b) EXPECT_NEAR(m[a][b], a == b ? 1.0 : 0.0, tol_moment) << "gradient consistency";
    }
  }
}

TEST(Kernel, NormalisedInTheContinuum) {
  // Radial integral of W over the support is 1 (midpoint rule, fine).
  for (int type = 0; type < 2; ++type) {
    const double h = 0.7;
    double integral = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double r = (i + 0.5) * 2.0 * h / n;
      const double w = type == 0 ? CubicSplineKernel(h).w(r) : WendlandC2Kernel(h).w(r);
      integral += 4.0 * std::numbers::pi * r * r * w * 2.0 * h / n;
    }
    EXPECT_NEAR(integral, 1.0, 1e-9) << type;
  }
}

TEST(Kernel, GradFactorIsTheDerivative) {
  const double h = 0.5, r = 0.37, e = 1e-6;
  const CubicSplineKernel c(h);
  const WendlandC2Kernel w(h);
  EXPECT_NEAR(c.grad_factor(r) * r, (c.w(r + e) - c.w(r - e)) / (2 * e), 1e-6);
  EXPECT_NEAR(w.grad_factor(r) * r, (w.w(r + e) - w.w(r - e)) / (2 * e), 1e-6);
  EXPECT_EQ(c.w(2.0 * h), 0.0);
  EXPECT_EQ(w.grad_factor(2.0 * h), 0.0);
}

TEST(Kernel, PartitionOfUnityAndGradientConsistencyOnALattice) {
  // On a lattice at the scene default h = 1.3 dp the discrete sums hold to a few per cent
  // (which is why the solver corrects gradients); at h = 2 dp to a fraction of one.
  check_kernel(WendlandC2Kernel(1.3), 1.0, 0.03, 0.05);
  check_kernel(CubicSplineKernel(1.3), 1.0, 0.03, 0.05);
  check_kernel(WendlandC2Kernel(2.0), 1.0, 0.002, 0.005);
}

// The neighbour loop visits a stencil row as one range and filters candidates through a
// buffer of 128; the sums of the SPH passes depend on its order. On a cloud dense enough that
// every particle has several buffers' worth of neighbours (about 560), the sequence must be
// the cell-by-cell one: cells in z, y, x order of offsets (periodic images included), and
// within a cell the counting sort's order.
// The neighbour tests' box: 1 x 0.8 x 0.9, periodic along x and z, support 0.2, with n random
// particles in it.
struct RandomCloud {
  static constexpr double support = 0.2;
  const Real3 lo{0.0, 0.0, 0.0}, hi{1.0, 0.8, 0.9};
  const Bool3 periodic{true, false, true};
  std::vector<double> x, y, z;
  RandomCloud(std::uint64_t seed, std::size_t n) : x(n), y(n), z(n) {
    Random rng(seed);
    for (std::size_t i = 0; i < n; ++i) x[i] = rng.uniform(0, 1), y[i] = rng.uniform(0, 0.8), z[i] = rng.uniform(0, 0.9);
  }
  NeighbourGrid grid(NeighbourGrid::Form form = NeighbourGrid::Form::automatic) const {
    NeighbourGrid g(lo, hi, periodic, support, form);
    g.build(x.data(), y.data(), z.data(), x.size());
    return g;
  }
};

TEST(NeighbourGrid, VisitsNeighboursCellByCellThroughItsBuffer) {
  const std::size_t n = 12000;
  const RandomCloud cloud(17, n);
  const Real3 lo = cloud.lo;
  const Bool3 periodic = cloud.periodic;
  const double support = RandomCloud::support;
  const std::vector<double>&x = cloud.x, &y = cloud.y, &z = cloud.z;
  const NeighbourGrid grid = cloud.grid();
  const auto nc = grid.cells();
  const double len[3] = {1.0, 0.8, 0.9};
  auto coord = [&](double v, int a) {
    const int c = static_cast<int>((v - lo[a]) / grid.cell_size(a));
    return std::clamp(c, 0, nc[a] - 1);
  };
  // particles per cell, in the counting sort's order
  std::vector<std::vector<std::uint32_t>> in_cell(static_cast<std::size_t>(nc[0]) * nc[1] * nc[2]);
  for (std::uint32_t q : grid.sorted())
    in_cell[(static_cast<std::size_t>(coord(z[q], 2)) * nc[1] + coord(y[q], 1)) * nc[0] + coord(x[q], 0)].push_back(q);
  std::size_t most = 0;
  for (std::size_t i = 0; i < n; i += 211) {
    std::vector<std::uint32_t> expected;
    const int c[3] = {coord(x[i], 0), coord(y[i], 1), coord(z[i], 2)};
    for (int dk = -NeighbourGrid::reach; dk <= NeighbourGrid::reach; ++dk)
      for (int dj = -NeighbourGrid::reach; dj <= NeighbourGrid::reach; ++dj)
        for (int di = -NeighbourGrid::reach; di <= NeighbourGrid::reach; ++di) {
          int k[3] = {c[0] + di, c[1] + dj, c[2] + dk};
          double shift[3] = {0, 0, 0};
          bool inside = true;
          for (int a = 0; a < 3; ++a) {
            if (k[a] >= 0 && k[a] < nc[a]) continue;
            if (!periodic[a]) inside = false;
            else if (k[a] < 0) k[a] += nc[a], shift[a] = len[a];
            else k[a] -= nc[a], shift[a] = -len[a];
          }
          if (!inside) continue;
          for (std::uint32_t q : in_cell[(static_cast<std::size_t>(k[2]) * nc[1] + k[1]) * nc[0] + k[0]]) {
            const double dx = x[i] - x[q] + shift[0], dy = y[i] - y[q] + shift[1], dz = z[i] - z[q] + shift[2];
            if (dx * dx + dy * dy + dz * dz < support * support) expected.push_back(q);
          }
        }
    std::vector<std::uint32_t> seen;
    grid.for_each_neighbour(x[i], y[i], z[i], x.data(), y.data(), z.data(),
                            [&](std::uint32_t j, double, double, double, double) { seen.push_back(j); });
    EXPECT_EQ(seen, expected) << "particle " << i;
    most = std::max(most, seen.size());
  }
  EXPECT_GT(most, 3u * 128u) << "the cloud should overflow the buffer several times";
}

// The sparse form (field-scale domains) must be the dense one in another layout: the same sorted
// order, the same neighbours in the same order, the same answer to marked_near, also for points
// outside the box (clamped to its edge cells) and for the marked subset.
TEST(NeighbourGrid, SparseFormVisitsWhatTheDenseFormVisitsInItsOrder) {
  const std::size_t n = 5000, marked = 30;  // few marked: some probes are near one, some far from all
  RandomCloud cloud(23, n);
  for (std::size_t i = 0; i < n; i += 97) cloud.y[i] = -0.3 + 1.4 * (i % 2);  // outside the closed y sides
  NeighbourGrid dense(cloud.lo, cloud.hi, cloud.periodic, RandomCloud::support, NeighbourGrid::Form::dense);
  NeighbourGrid sparse(cloud.lo, cloud.hi, cloud.periodic, RandomCloud::support, NeighbourGrid::Form::sparse);
  ASSERT_FALSE(dense.sparse());
  ASSERT_TRUE(sparse.sparse());
  for (int rebuild = 0; rebuild < 2; ++rebuild) {  // a second build reuses the buffers
    dense.build(cloud.x.data(), cloud.y.data(), cloud.z.data(), n, marked);
    sparse.build(cloud.x.data(), cloud.y.data(), cloud.z.data(), n, marked);
    EXPECT_EQ(dense.sorted(), sparse.sorted());
    std::size_t near = 0;
    for (std::size_t i = 0; i < n; i += 13) {
      std::vector<std::uint32_t> a, b;
      const double* x = cloud.x.data();
      const double* y = cloud.y.data();
      const double* z = cloud.z.data();
      dense.for_each_neighbour(x[i], y[i], z[i], x, y, z, [&](std::uint32_t j, double, double, double, double) { a.push_back(j); });
      sparse.for_each_neighbour(x[i], y[i], z[i], x, y, z, [&](std::uint32_t j, double, double, double, double) { b.push_back(j); });
      EXPECT_EQ(a, b) << "particle " << i;
      EXPECT_EQ(dense.marked_near(x[i], y[i], z[i]), sparse.marked_near(x[i], y[i], z[i])) << "particle " << i;
      near += dense.marked_near(x[i], y[i], z[i]) ? 1 : 0;
    }
    // Points far from the few marked particles must say no as well: probe a coarse lattice.
    std::size_t far = 0;
    for (double px = -0.1; px < 1.1; px += 0.07)
      for (double py = -0.1; py < 0.9; py += 0.07)
        for (double pz = -0.1; pz < 1.0; pz += 0.07) {
          EXPECT_EQ(dense.marked_near(px, py, pz), sparse.marked_near(px, py, pz));
          far += dense.marked_near(px, py, pz) ? 0 : 1;
        }
    EXPECT_GT(near, 0u);
    EXPECT_GT(far, 0u);
    cloud.x.swap(cloud.z);  // another cloud for the second build (z fits in [0, 0.9] < 1)
  }
}

// marked_near must see a lone marked particle from every cell of its stencil and no further.
TEST(NeighbourGrid, SparseMarkedNearSeesALoneMarkedParticle) {
  const Real3 lo{0, 0, 0}, hi{1, 1, 1};
  std::vector<double> x = {0.5, 0.1, 0.9}, y = {0.5, 0.1, 0.9}, z = {0.5, 0.1, 0.9};
  NeighbourGrid g(lo, hi, Bool3{false, false, false}, 0.1, NeighbourGrid::Form::sparse);
  g.build(x.data(), y.data(), z.data(), 3, 1);
  EXPECT_TRUE(g.marked_near(0.5, 0.5, 0.5));
  EXPECT_TRUE(g.marked_near(0.59, 0.41, 0.55));
  EXPECT_FALSE(g.marked_near(0.1, 0.1, 0.1));  // unmarked particles are not counted
  EXPECT_FALSE(g.marked_near(0.8, 0.5, 0.5));
}

// occupied_near (walls: is any fluid near?) must answer as marked_near did with every particle
// marked, in both forms; remark must mark the same set as a build marking those particles, so
// that a sleeping deposit's awake particles are found as a build would find them.
TEST(NeighbourGrid, OccupiedNearAndRemarkAgreeWithMarkingBuilds) {
  const std::size_t n = 2000;
  RandomCloud cloud(31, n);
  for (std::size_t i = 0; i < n; ++i) cloud.x[i] *= 0.5;  // half the box empty: probes there say no
  std::vector<std::uint8_t> first(n, 0);
  for (std::size_t i = 0; i < 40; ++i) first[i] = 1;
  for (const auto form : {NeighbourGrid::Form::dense, NeighbourGrid::Form::sparse}) {
    NeighbourGrid all(cloud.lo, cloud.hi, cloud.periodic, RandomCloud::support, form);
    NeighbourGrid none(cloud.lo, cloud.hi, cloud.periodic, RandomCloud::support, form);
    NeighbourGrid some(cloud.lo, cloud.hi, cloud.periodic, RandomCloud::support, form);
    all.build(cloud.x.data(), cloud.y.data(), cloud.z.data(), n, n);
    none.build(cloud.x.data(), cloud.y.data(), cloud.z.data(), n);
    some.build(cloud.x.data(), cloud.y.data(), cloud.z.data(), n, 40);
    NeighbourGrid re(cloud.lo, cloud.hi, cloud.periodic, RandomCloud::support, form);
    re.build(cloud.x.data(), cloud.y.data(), cloud.z.data(), n);
    re.remark(first.data());
    std::size_t yes = 0, no = 0, marked = 0;
    for (double px = -0.05; px < 1.05; px += 0.043)
      for (double py = -0.05; py < 0.95; py += 0.047)
        for (double pz = -0.05; pz < 1.0; pz += 0.051) {
          const bool occupied = none.occupied_near(px, py, pz);
          EXPECT_EQ(occupied, all.marked_near(px, py, pz)) << px << " " << py << " " << pz;
          EXPECT_FALSE(none.marked_near(px, py, pz));  // built with none marked
          EXPECT_EQ(re.marked_near(px, py, pz), some.marked_near(px, py, pz)) << px << " " << py << " " << pz;
          yes += occupied ? 1 : 0;
          no += occupied ? 0 : 1;
          marked += some.marked_near(px, py, pz) ? 1 : 0;
        }
    EXPECT_GT(yes, 0u);
    EXPECT_GT(no, 0u);
    EXPECT_GT(marked, 0u);
    EXPECT_LT(marked, yes);
  }
}

TEST(NeighbourGrid, MatchesBruteForceWithPeriodicWrap) {
  const std::size_t n = 3000;
  const RandomCloud cloud(5, n);
  const Bool3 periodic = cloud.periodic;
  const double support = RandomCloud::support;
  const std::vector<double>&x = cloud.x, &y = cloud.y, &z = cloud.z;
  const NeighbourGrid grid = cloud.grid();
  for (std::size_t i = 0; i < n; i += 37) {
    std::set<std::uint32_t> found;
    std::vector<std::uint32_t> order;
    grid.for_each_neighbour(x[i], y[i], z[i], x.data(), y.data(), z.data(),
                            [&](std::uint32_t j, double dx, double dy, double dz, double r2) {
                              EXPECT_TRUE(found.insert(j).second) << "neighbour visited twice";
                              EXPECT_NEAR(dx * dx + dy * dy + dz * dz, r2, 1e-15);
                              order.push_back(j);
                            });
    std::set<std::uint32_t> brute;
    for (std::size_t j = 0; j < n; ++j) {
      double d[3] = {x[i] - x[j], y[i] - y[j], z[i] - z[j]};
      const double len[3] = {1.0, 0.8, 0.9};
      for (int a = 0; a < 3; ++a)
        if (periodic[a]) d[a] -= len[a] * std::round(d[a] / len[a]);  // minimum image
      if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < support * support) brute.insert(static_cast<std::uint32_t>(j));
    }
    EXPECT_EQ(found, brute) << "particle " << i;
    // The visiting order is a property of the grid, not of chance: the same on a second pass.
    std::vector<std::uint32_t> again;
    grid.for_each_neighbour(x[i], y[i], z[i], x.data(), y.data(), z.data(),
                            [&](std::uint32_t j, double, double, double, double) { again.push_back(j); });
    EXPECT_EQ(order, again);
  }
}

// The stencil is pruned by distance (cells and rows beyond the support are skipped). In a
// closed box with particles and probes outside it, which the grid clamps into its edge cells,
// the neighbours and their order must still be those of the full 5 x 5 x 5 stencil, cell by cell;
// and has_other_within must agree with a brute-force search.
TEST(NeighbourGrid, PrunedStencilKeepsEveryNeighbourAndItsOrderOutsideAClosedBox) {
  const std::size_t n = 6000;
  const Real3 lo{0.0, 0.0, 0.0}, hi{1.0, 0.8, 0.9};
  const double support = 0.2;
  Random rng(41);
  std::vector<double> x(n), y(n), z(n);
  // most just around the box, a few scattered far outside it (some of them alone)
  for (std::size_t i = 0; i < n; ++i) {
    const double out = i % 30 == 0 ? 0.3 : 0.05;
    x[i] = rng.uniform(-out, 1.0 + out), y[i] = rng.uniform(-out, 0.8 + out), z[i] = rng.uniform(-out, 0.9 + out);
  }
  for (const auto form : {NeighbourGrid::Form::dense, NeighbourGrid::Form::sparse}) {
    NeighbourGrid grid(lo, hi, Bool3{false, false, false}, support, form);
    grid.build(x.data(), y.data(), z.data(), n, n);  // every particle marked: marked_near scans the stencil
    const auto nc = grid.cells();
    // occupied_near (a lookup in the dense form) against the stencil scan, on and off the box
    for (int t = 0; t < 2000; ++t) {
      const double px = rng.uniform(-0.6, 1.6), py = rng.uniform(-0.6, 1.4), pz = rng.uniform(-0.6, 1.5);
      ASSERT_EQ(grid.occupied_near(px, py, pz), grid.marked_near(px, py, pz)) << px << " " << py << " " << pz;
    }
    auto coord = [&](double v, int a) {
      const int c = static_cast<int>((v - lo[a]) / grid.cell_size(a));
      return v < lo[a] ? 0 : std::clamp(c, 0, nc[a] - 1);
    };
    std::vector<std::vector<std::uint32_t>> in_cell(static_cast<std::size_t>(nc[0]) * nc[1] * nc[2]);
    for (std::uint32_t q : grid.sorted())
      in_cell[(static_cast<std::size_t>(coord(z[q], 2)) * nc[1] + coord(y[q], 1)) * nc[0] + coord(x[q], 0)].push_back(q);
    std::size_t alone = 0, probes = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (i % 7 != 0 && i % 30 != 0) continue;  // every 7th, and every far one
      ++probes;
      std::vector<std::uint32_t> expected;
      const int c[3] = {coord(x[i], 0), coord(y[i], 1), coord(z[i], 2)};
      for (int dk = -NeighbourGrid::reach; dk <= NeighbourGrid::reach; ++dk)
        for (int dj = -NeighbourGrid::reach; dj <= NeighbourGrid::reach; ++dj)
          for (int di = -NeighbourGrid::reach; di <= NeighbourGrid::reach; ++di) {
            const int k[3] = {c[0] + di, c[1] + dj, c[2] + dk};
            bool inside = true;
            for (int a = 0; a < 3; ++a) inside = inside && k[a] >= 0 && k[a] < nc[a];
            if (!inside) continue;
            for (std::uint32_t q : in_cell[(static_cast<std::size_t>(k[2]) * nc[1] + k[1]) * nc[0] + k[0]]) {
              const double dx = x[i] - x[q], dy = y[i] - y[q], dz = z[i] - z[q];
              if (dx * dx + dy * dy + dz * dz < support * support) expected.push_back(q);
            }
          }
      std::vector<std::uint32_t> seen;
      grid.for_each_neighbour(x[i], y[i], z[i], x.data(), y.data(), z.data(),
                              [&](std::uint32_t j, double, double, double, double) { seen.push_back(j); });
      ASSERT_EQ(seen, expected) << "particle " << i;
      bool brute_other = false;
      for (std::size_t j = 0; j < n; ++j) {
        const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
        brute_other = brute_other || (j != i && dx * dx + dy * dy + dz * dz < support * support);
      }
      EXPECT_EQ(grid.has_other_within(static_cast<std::uint32_t>(i), x[i], y[i], z[i], x.data(), y.data(), z.data()),
                brute_other)
          << "particle " << i;
      alone += brute_other ? 0 : 1;
    }
    // The cloud is sparse far outside the box, so some probes have no neighbour and some do.
    EXPECT_GT(alone, 0u);
    EXPECT_LT(alone, probes);
  }
}

// The vector candidate filter (AVX-512, chosen at run time) must hand over the scalar loop's
// neighbours in its order with its separations, bit for bit: closed and periodic axes, dense
// and sparse grids, probes on and off the particles and outside the box, more neighbours than
// one batch holds, and the pair-once visits.
TEST(NeighbourGrid, VectorFilterGivesTheScalarNeighboursBitForBit) {
  if (!candidate_filter_vector_available()) GTEST_SKIP() << "this CPU has no AVX512F/AVX512VL: only the scalar filter runs";
  const std::size_t n = 12000;
  const Real3 lo{0.0, 0.0, 0.0}, hi{1.0, 0.8, 0.9};
  const double support = 0.21;  // about 280 neighbours each: more than a batch of 128
  Random rng(5);
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double out = i % 50 == 0 ? 0.2 : 0.0;
    x[i] = rng.uniform(-out, 1.0 + out), y[i] = rng.uniform(-out, 0.8 + out), z[i] = rng.uniform(-out, 0.9 + out);
  }
  struct Visit {
    std::uint32_t j;
    double dx, dy, dz, r2;
    bool operator==(const Visit& o) const {
      // bitwise: -0.0 and 0.0 differ, as a NaN would from itself
      return j == o.j && std::memcmp(&dx, &o.dx, sizeof dx) == 0 && std::memcmp(&dy, &o.dy, sizeof dy) == 0 &&
             std::memcmp(&dz, &o.dz, sizeof dz) == 0 && std::memcmp(&r2, &o.r2, sizeof r2) == 0;
    }
  };
  std::size_t largest = 0;
  for (const Bool3 periodic : {Bool3{false, false, false}, Bool3{true, false, true}, Bool3{true, true, true}})
    for (const auto form : {NeighbourGrid::Form::dense, NeighbourGrid::Form::sparse}) {
      // periodic particles must lie in the box
      std::vector<double> px = x, py = y, pz = z;
      for (std::size_t i = 0; i < n; ++i) {
        if (periodic[0]) px[i] = std::clamp(px[i], 0.0, 0.999);
        if (periodic[1]) py[i] = std::clamp(py[i], 0.0, 0.799);
        if (periodic[2]) pz[i] = std::clamp(pz[i], 0.0, 0.899);
      }
      NeighbourGrid vector(lo, hi, periodic, support, form), scalar(lo, hi, periodic, support, form);
      scalar.use_vector_filter(false);
      vector.build(px.data(), py.data(), pz.data(), n);
      scalar.build(px.data(), py.data(), pz.data(), n);
      ASSERT_TRUE(vector.vector_filter());
      ASSERT_FALSE(scalar.vector_filter());
      ASSERT_EQ(vector.sorted(), scalar.sorted());
      const auto record = [&](const NeighbourGrid& g, double qx, double qy, double qz) {
        std::vector<Visit> seen;
        g.for_each_neighbour(qx, qy, qz, px.data(), py.data(), pz.data(),
                             [&](std::uint32_t j, double dx, double dy, double dz, double r2) {
                               seen.push_back({j, dx, dy, dz, r2});
                             });
        return seen;
      };
      for (std::size_t i = 0; i < n; i += 13) {
        const auto a = record(vector, px[i], py[i], pz[i]);
        ASSERT_EQ(a, record(scalar, px[i], py[i], pz[i])) << "particle " << i;
        largest = std::max(largest, a.size());
      }
      for (int t = 0; t < 300; ++t) {
        const double qx = rng.uniform(-0.3, 1.3), qy = rng.uniform(-0.3, 1.1), qz = rng.uniform(-0.3, 1.2);
        ASSERT_EQ(record(vector, qx, qy, qz), record(scalar, qx, qy, qz)) << qx << " " << qy << " " << qz;
      }
      for (std::uint32_t s = 0; s < n; s += 11) {
        std::vector<Visit> a, b;
        vector.for_each_later_neighbour(s, px.data(), py.data(), pz.data(),
                                        [&](std::uint32_t j, double dx, double dy, double dz, double r2) {
                                          a.push_back({j, dx, dy, dz, r2});
                                        });
        scalar.for_each_later_neighbour(s, px.data(), py.data(), pz.data(),
                                        [&](std::uint32_t j, double dx, double dy, double dz, double r2) {
                                          b.push_back({j, dx, dy, dz, r2});
                                        });
        ASSERT_EQ(a, b) << "sorted position " << s;
      }
    }
  EXPECT_GT(largest, 2u * 128u);  // batches were filled and resumed mid-range
}

// A pair pass keeps the stencil of the last cell it visited (NeighbourGrid::StencilCache), or
// with a closed x axis the rows around the last cell's row: the same neighbours in the same
// order as without it, in sorted order and out of it, in both forms, and after the particles
// move and the grid is built again (the cache is refilled).
TEST(NeighbourGrid, StencilCacheGivesTheSameNeighboursAcrossCellsAndBuilds) {
  const std::size_t n = 4000;
  RandomCloud cloud(17, n);
  std::vector<double>&x = cloud.x, &y = cloud.y, &z = cloud.z;
  // periodic x (the sparse form keeps a cell's stencil) and closed x (it keeps a row's)
  for (const Bool3 periodic : {cloud.periodic, Bool3{false, false, false}})
  for (const auto form : {NeighbourGrid::Form::dense, NeighbourGrid::Form::sparse}) {
    NeighbourGrid grid(cloud.lo, cloud.hi, periodic, RandomCloud::support, form);
    NeighbourGrid::StencilCache cache;
    std::array<int, 3> last_cell{};
    Random rng(3);
    for (int build = 0; build < 3; ++build) {
      grid.build(x.data(), y.data(), z.data(), n);
      const auto seq = [&](std::uint32_t s, NeighbourGrid::StencilCache* c) {
        std::vector<std::uint32_t> seen;
        grid.for_each_later_neighbour(s, x.data(), y.data(), z.data(),
                                      [&](std::uint32_t j, double, double, double, double) { seen.push_back(j); }, c);
        return seen;
      };
      // first a particle of the cell the cache holds from the last build (its runs have moved)
      if (build > 0) {
        std::uint32_t first = 0;
        while (first < n && grid.cell_of(grid.sorted()[first]) != last_cell) ++first;
        ASSERT_LT(first, n);
        ASSERT_EQ(seq(first, &cache), seq(first, nullptr)) << "build " << build << ", the cached cell";
      }
      // in sorted order (the passes' order: runs of one cell), then jumping about
      for (std::uint32_t s = 0; s < n; ++s) ASSERT_EQ(seq(s, &cache), seq(s, nullptr)) << "sorted position " << s;
      for (int t = 0; t < 500; ++t) {
        const auto s = static_cast<std::uint32_t>(rng.uniform(0.0, static_cast<double>(n) - 1.0));
        ASSERT_EQ(seq(s, &cache), seq(s, nullptr)) << "sorted position " << s;
      }
      // the middle particle's cell is the one kept
      const std::uint32_t mid = n / 2;
      seq(mid, &cache);
      last_cell = grid.cell_of(grid.sorted()[mid]);
      // the particles move by up to a cell before the next build
      for (std::size_t i = 0; i < n; ++i) {
        x[i] = std::fmod(x[i] + rng.uniform(0.0, 0.1) + 1.0, 1.0);
        y[i] = std::clamp(y[i] + rng.uniform(-0.1, 0.1), 0.0, 0.8);
        z[i] = std::fmod(z[i] + rng.uniform(0.0, 0.1) + 0.9, 0.9);
      }
    }
  }
}

// The pair-once passes visit pair {i, j} from the particle that sorts first: over every sorted
// position, each pair of for_each_neighbour once, with its separation from the first's side.
TEST(NeighbourGrid, LaterNeighboursGiveEachPairOnce) {
  const std::size_t n = 3000;
  const RandomCloud cloud(7, n);
  const std::vector<double>&x = cloud.x, &y = cloud.y, &z = cloud.z;
  for (auto form : {NeighbourGrid::Form::dense, NeighbourGrid::Form::sparse}) {
    const NeighbourGrid grid = cloud.grid(form);
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::array<double, 4>> all, once;
    for (std::uint32_t i = 0; i < n; ++i)
      grid.for_each_neighbour(x[i], y[i], z[i], x.data(), y.data(), z.data(),
                              [&](std::uint32_t j, double dx, double dy, double dz, double r2) {
                                if (j != i) all[{i, j}] = {dx, dy, dz, r2};
                              });
    for (std::uint32_t s = 0; s < n; ++s) {
      const std::uint32_t i = grid.sorted()[s];
      grid.for_each_later_neighbour(s, x.data(), y.data(), z.data(),
                                    [&](std::uint32_t j, double dx, double dy, double dz, double r2) {
                                      ASSERT_NE(i, j);
                                      EXPECT_TRUE(once.insert({{std::min(i, j), std::max(i, j)}, {dx, dy, dz, r2}}).second)
                                          << "pair " << i << "-" << j << " visited twice";
                                      // bit for bit the separation the gather sees from i
                                      EXPECT_EQ(all.at({i, j}), (std::array<double, 4>{dx, dy, dz, r2}));
                                    });
    }
    EXPECT_EQ(2 * once.size(), all.size());
  }
}

// The batch visits (the pair passes' form, sph/pair_scalars.hpp) hand over the neighbours of
// the one-by-one visits, in their order, bit for bit, in buffers of at most buffer_capacity:
// all neighbours and the later ones, dense and sparse grids, with more neighbours than a buffer.
TEST(NeighbourGrid, BatchVisitsGiveTheNeighboursInTheirOrder) {
  const std::size_t n = 3000;
  const RandomCloud cloud(9, n);
  const std::vector<double>&x = cloud.x, &y = cloud.y, &z = cloud.z;
  using Visit = std::array<double, 5>;
  std::size_t largest_batch = 0, most = 0;
  for (auto form : {NeighbourGrid::Form::dense, NeighbourGrid::Form::sparse}) {
    const NeighbourGrid grid = cloud.grid(form);
    const auto one = [](std::vector<Visit>& into) {
      return [&into](std::uint32_t j, double dx, double dy, double dz, double r2) {
        into.push_back({static_cast<double>(j), dx, dy, dz, r2});
      };
    };
    const auto batches = [&](std::vector<Visit>& into) {
      return [&into, &largest_batch](int nb, const std::uint32_t* q, const double* dx, const double* dy, const double* dz,
                                     const double* r2) {
        EXPECT_LE(nb, NeighbourGrid::buffer_capacity);
        largest_batch = std::max(largest_batch, static_cast<std::size_t>(nb));
        for (int t = 0; t < nb; ++t) into.push_back({static_cast<double>(q[t]), dx[t], dy[t], dz[t], r2[t]});
      };
    };
    NeighbourGrid::StencilCache cache;
    for (std::uint32_t s = 0; s < n; s += 3) {
      const std::uint32_t i = grid.sorted()[s];
      std::vector<Visit> a, b, c, d;
      grid.for_each_neighbour(x[i], y[i], z[i], x.data(), y.data(), z.data(), one(a));
      grid.for_each_neighbour_batch(x[i], y[i], z[i], x.data(), y.data(), z.data(), batches(b), &cache);
      ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Visit)), 0) << "particle " << i;
      ASSERT_EQ(a.size(), b.size());
      grid.for_each_later_neighbour(s, x.data(), y.data(), z.data(), one(c));
      grid.for_each_later_neighbour_batch(s, x.data(), y.data(), z.data(), batches(d), &cache);
      ASSERT_EQ(c.size(), d.size());
      ASSERT_EQ(std::memcmp(c.data(), d.data(), c.size() * sizeof(Visit)), 0) << "particle " << i;
      most = std::max(most, a.size());
    }
  }
  // the cloud is dense enough somewhere for a visit to span more than one buffer
  EXPECT_GT(most, static_cast<std::size_t>(NeighbourGrid::buffer_capacity));
  EXPECT_GT(largest_batch, 0u);
}

// build_if_moved keeps the grid only when a build would give the same one: the same positions
// bit for bit (0.0 and -0.0 differ), from the same arrays, with no plain build in between. A kept
// grid must visit what a fresh build visits, in its order.
TEST(NeighbourGrid, BuildIfMovedBuildsExactlyWhenThePositionsChanged) {
  for (auto form : {NeighbourGrid::Form::dense, NeighbourGrid::Form::sparse}) {
    RandomCloud cloud(23, 2000);
    std::vector<double>&x = cloud.x, &y = cloud.y, &z = cloud.z;
    y[5] = 0.0;
    NeighbourGrid grid(cloud.lo, cloud.hi, cloud.periodic, RandomCloud::support, form);
    const auto same_visits_as_a_build = [&] {
      const NeighbourGrid fresh = cloud.grid(form);
      for (std::size_t i = 0; i < x.size(); i += 97) {
        std::vector<std::uint32_t> a, b;
        grid.for_each_neighbour(x[i], y[i], z[i], x.data(), y.data(), z.data(),
                                [&](std::uint32_t j, double, double, double, double) { a.push_back(j); });
        fresh.for_each_neighbour(x[i], y[i], z[i], x.data(), y.data(), z.data(),
                                 [&](std::uint32_t j, double, double, double, double) { b.push_back(j); });
        if (a != b) return false;
      }
      return true;
    };
    EXPECT_TRUE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size()));
    EXPECT_FALSE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size()));
    EXPECT_TRUE(same_visits_as_a_build());
    // one coordinate one ulp on, far enough to change cells (moved across a cell face)
    const double face = grid.cell_size(0) * 3.0;
    x[7] = std::nextafter(face, 0.0);
    EXPECT_TRUE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size()));
    x[7] = face;
    EXPECT_TRUE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size()));
    EXPECT_TRUE(same_visits_as_a_build());
    y[5] = -0.0;
    EXPECT_TRUE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size()));
    EXPECT_FALSE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size()));
    // fewer particles, other arrays with the same values, and a plain build in between
    EXPECT_TRUE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size() - 1));
    EXPECT_TRUE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size()));
    const std::vector<double> x2 = x;
    EXPECT_TRUE(grid.build_if_moved(x2.data(), y.data(), z.data(), x.size()));
    EXPECT_TRUE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size()));
    grid.build(x.data(), y.data(), z.data(), x.size() / 2);
    EXPECT_TRUE(grid.build_if_moved(x.data(), y.data(), z.data(), x.size()));
    EXPECT_TRUE(same_visits_as_a_build());
  }
}

// The schedule's slabs of one phase run at once: no particle may be written (as an owner or as
// the later neighbour of one) by two slabs of a phase. Every position is an owner once. Boxes
// whose x ring has 10, 14 and 12 cells: 5 slabs (the last two would meet the first two in
// colour, and must run alone), 7 (the last alone) and 6 (a whole number of colour rounds).
TEST(PairSchedule, SlabsOfAPhaseWriteDisjointParticles) {
  for (double length : {1.0, 1.41, 1.21}) {
    const std::size_t n = 4000;
    Random rng(11);
    std::vector<double> x(n), y(n), z(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = rng.uniform(0, length), y[i] = rng.uniform(0, 0.8), z[i] = rng.uniform(0, 0.9);
    NeighbourGrid grid({0.0, 0.0, 0.0}, {length, 0.8, 0.9}, {true, false, true}, 0.2);
    grid.build(x.data(), y.data(), z.data(), n);
    PairSchedule schedule;
    schedule.build(grid, n);
    EXPECT_EQ(schedule.axis(), 0);
    const std::size_t slabs = length == 1.0 ? 5 : (length > 1.4 ? 7 : 6);
    EXPECT_EQ(schedule.slabs(), slabs);
    EXPECT_EQ(schedule.phases().size(), 3 + slabs % 3);
    std::vector<int> phase_of(schedule.slabs(), -1);
    for (std::size_t k = 0; k < schedule.phases().size(); ++k)
      for (int slab : schedule.phases()[k]) phase_of[slab] = static_cast<int>(k);
    std::vector<int> owned(n, 0), slab_of(n, -1);
    schedule.run([&](std::uint32_t s, int slab) { ++owned[s], slab_of[s] = slab; });  // positions are distinct
    EXPECT_EQ(std::count(owned.begin(), owned.end(), 1), static_cast<long>(n));
    std::vector<std::set<int>> writers(n);
    for (std::uint32_t s = 0; s < n; ++s) {
      writers[grid.sorted()[s]].insert(slab_of[s]);
      grid.for_each_later_neighbour(s, x.data(), y.data(), z.data(),
                                    [&](std::uint32_t j, double, double, double, double) { writers[j].insert(slab_of[s]); });
    }
    for (std::size_t p = 0; p < n; ++p) {
      std::set<int> phases;
      for (int slab : writers[p]) EXPECT_TRUE(phases.insert(phase_of[slab]).second) << "particle " << p << ", length " << length;
    }
  }
}

// The slabs run as tasks, each waiting only for the slabs that write the same particles, not
// for whole phases. On 2 threads no particle may be written by two slabs at once, and every
// particle must take its writers in the same order as on one thread (the phases' order), on a
// ring (5, 7 and 6 slabs) and on an open axis with 20 slabs.
TEST(PairSchedule, TasksWriteEachParticleInThePhasesOrderAndNeverAtOnce) {
#ifdef _OPENMP
  const int threads_before = omp_get_max_threads();
  for (double length : {1.0, 1.41, 1.21, 4.0}) {
    const bool ring = length < 2.0;
    const std::size_t n = 6000;
    Random rng(13);
    std::vector<double> x(n), y(n), z(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = rng.uniform(0, length), y[i] = rng.uniform(0, 0.8), z[i] = rng.uniform(0, 0.9);
    NeighbourGrid grid({0.0, 0.0, 0.0}, {length, 0.8, 0.9}, {ring, false, true}, 0.2);
    grid.build(x.data(), y.data(), z.data(), n);
    PairSchedule schedule;
    schedule.build(grid, n);
    ASSERT_GE(schedule.slabs(), 5u);
    std::vector<std::vector<int>> writers[2];
    std::vector<std::atomic<int>> busy(n);
    std::atomic<int> overlaps{0};
    for (int t : {1, 2}) {
      omp_set_num_threads(t);
      std::vector<std::vector<int>>& w = writers[t - 1];
      w.assign(n, {});
      const auto write = [&](std::uint32_t p, int slab) {
        if (busy[p].fetch_add(1) != 0)
          ++overlaps;  // another slab is writing p now (and only it touches w[p])
        else
          w[p].push_back(slab);
        busy[p].fetch_sub(1);
      };
      schedule.run([&](std::uint32_t s, int slab) {
        write(grid.sorted()[s], slab);
        grid.for_each_later_neighbour(s, x.data(), y.data(), z.data(),
                                      [&](std::uint32_t j, double, double, double, double) { write(j, slab); });
      });
    }
    EXPECT_EQ(overlaps.load(), 0) << "length " << length;
    EXPECT_EQ(writers[0], writers[1]) << "length " << length;
  }
  omp_set_num_threads(threads_before);
#else
  GTEST_SKIP() << "built without OpenMP";
#endif
}

TEST(TaitEos, PressureSoundSpeedAndInverse) {
  const TaitEos eos({1000.0, 20.0, 7.0, 0.0});
  EXPECT_EQ(eos.pressure(1000.0), 0.0);
  EXPECT_NEAR(eos.sound_speed(1000.0), 20.0, 1e-12);
  const double rho = 1013.0, h = 1e-4;
  EXPECT_NEAR(eos.sound_speed(rho), std::sqrt((eos.pressure(rho + h) - eos.pressure(rho - h)) / (2 * h)), 1e-6);
  EXPECT_NEAR(eos.density_from_pressure(eos.pressure(rho)), rho, 1e-9);
  EXPECT_GT(eos.density_from_pressure(-1e12), 0.0);  // clamped, never NaN
}

MaterialParams bingham(double tau0, double eta0, double k, double n) {
  MaterialParams m;
  m.rheology = RheologyModel::bingham;
  m.yield_stress = tau0, m.eta0 = eta0, m.consistency = k, m.flow_index = n;
  return m;
}

TEST(Rheology, Eq21AtItsBranchPoint) {
  const Rheology r(bingham(120.0, 1.5, 4.0, 1.0));
  const double gc = 120.0 / 1.5;
  EXPECT_DOUBLE_EQ(r.yield_shear_rate(), gc);
  EXPECT_EQ(r.viscosity(0.0), 1.5);
  EXPECT_EQ(r.viscosity(0.5 * gc), 1.5);
  // Continuous at the yield shear rate, stress = tau0 there.
  EXPECT_NEAR(r.viscosity(gc * (1 + 1e-12)), 1.5, 1e-9);
  // Above it, stress = tau0 + k (gamma_dot - gamma_c).
  const double g = 3.0 * gc;
  EXPECT_NEAR(r.viscosity(g) * g, 120.0 + 4.0 * (g - gc), 1e-9);
  // The apparent viscosity tends to k.
  EXPECT_NEAR(r.viscosity(1e9), 4.0, 1e-6);
  EXPECT_EQ(r.viscosity_bound(0.0), 4.0);
}

TEST(Rheology, TangentViscosityIsTheStressDerivative) {
  // Bingham n = 1: eta0 below the yield shear rate, k above (the secant lies between).
  const Rheology r(bingham(120.0, 4000.0, 4.0, 1.0));
  const double gc = 120.0 / 4000.0;
  EXPECT_EQ(r.tangent_viscosity(0.5 * gc, 0.0), 4000.0);
  EXPECT_EQ(r.tangent_viscosity(gc, 0.0), 4000.0);
  EXPECT_EQ(r.tangent_viscosity(2.0 * gc, 0.0), 4.0);
  // Herschel-Bulkley: central difference of tau = viscosity * gamma_dot.
  const Rheology hb(bingham(10.0, 100.0, 2.0, 0.5));
  for (double g : {0.5, 3.0, 40.0}) {
    const double d = 1e-6 * g;
    const double slope = (hb.viscosity(g + d) * (g + d) - hb.viscosity(g - d) * (g - d)) / (2.0 * d);
    EXPECT_NEAR(hb.tangent_viscosity(g, 0.0), slope, 1e-6 * slope) << g;
  }
  // A pressure-dependent yield stress moves the branch point with the pressure.
  MaterialParams m;
  m.rheology = RheologyModel::bingham, m.yield_stress = 0.0, m.eta0 = 1000.0, m.consistency = 1.0, m.friction_angle = 45.0;
  const Rheology mc(m);
  EXPECT_EQ(mc.tangent_viscosity(0.5, 1000.0), 1000.0);  // yield rate 1 1/s at p = 1000 Pa
  EXPECT_EQ(mc.tangent_viscosity(2.0, 1000.0), 1.0);
}

// The pair estimator (sph/pair_shear_rate.hpp): exact where the particles' gradients are, and
// where they are only smeared in size it takes the size from the pair's difference.
TEST(PairShearRate, ExactInLinearAndQuadraticFlowsForEveryPairDirection) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    // v = A x + (x^T Q_a x) / 2 per component a; G(x) = A + Q x.
    double A[9], Q[3][9];
    for (double& a : A) a = u(rng);
    for (auto& q : Q) {
      for (int b = 0; b < 3; ++b)
        for (int c = b; c < 3; ++c) q[3 * b + c] = q[3 * c + b] = u(rng);
    }
    const double xi[3] = {u(rng), u(rng), u(rng)}, xj[3] = {u(rng), u(rng), u(rng)};
    auto velocity = [&](const double* x, double* v) {
      for (int a = 0; a < 3; ++a) {
        v[a] = 0.0;
        for (int b = 0; b < 3; ++b) {
          v[a] += A[3 * a + b] * x[b];
          for (int c = 0; c < 3; ++c) v[a] += 0.5 * Q[a][3 * b + c] * x[b] * x[c];
        }
      }
    };
    auto gradient = [&](const double* x, double* g) {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          g[3 * a + b] = A[3 * a + b];
          for (int c = 0; c < 3; ++c) g[3 * a + b] += Q[a][3 * b + c] * x[c];
        }
    };
    double vi[3], vj[3], gi[9], gj[9], gm[9];
    velocity(xi, vi), velocity(xj, vj), gradient(xi, gi), gradient(xj, gj);
    const double xm[3] = {0.5 * (xi[0] + xj[0]), 0.5 * (xi[1] + xj[1]), 0.5 * (xi[2] + xj[2])};
    gradient(xm, gm);
    double dd = 0.0;  // the exact rate at the midpoint
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) dd += std::pow(0.5 * (gm[3 * a + b] + gm[3 * b + a]), 2);
    const double exact = std::sqrt(2.0 * dd);
    const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
    const double rate = pair_shear_rate(gi, gj, dx, dy, dz, dx * dx + dy * dy + dz * dz, vi[0] - vj[0],
                                        vi[1] - vj[1], vi[2] - vj[2]);
    EXPECT_NEAR(rate, exact, 1e-12 * (1.0 + exact)) << trial;
  }
}

TEST(PairShearRate, TakesTheSizeOfASmearedShearFromThePairsDifference) {
  // A simple shear v_x = gamma y, as at a plug's edge: both particles' gradients 5 times too
  // large (the kernel reached the yielded layer), the velocities right.
  const double gamma = 0.02, smeared[9] = {0, 5 * gamma, 0, 0, 0, 0, 0, 0, 0};
  auto rate_at = [&](double angle) {
    const double r = 1e-4, dx = r * std::cos(angle), dy = r * std::sin(angle);
    return pair_shear_rate(smeared, smeared, dx, dy, 0.0, r * r, gamma * dy, 0.0, 0.0);
  };
  // Along the gradient (a pair across the rows) the difference sets the size, within the ridge.
  EXPECT_NEAR(rate_at(std::acos(-1.0) / 2), gamma, 0.05 * gamma);
  // At 45 degrees still mostly.
  EXPECT_NEAR(rate_at(std::acos(-1.0) / 4), gamma, 0.2 * gamma);
  // Along a row (G e = 0) the pair keeps the mean gradient's size: nothing to measure it by.
  EXPECT_NEAR(rate_at(0.0), 5 * gamma, 1e-12);
  // No gradient at all: the difference alone.
  const double zero[9] = {};
  EXPECT_NEAR(pair_shear_rate(zero, zero, 1e-4, 0, 0, 1e-8, 0, 3e-4, 0), 3.0, 1e-12);
}

TEST(Rheology, HerschelBulkleyAndNewtonian) {
  const Rheology hb(bingham(10.0, 100.0, 2.0, 0.5));
  const double gc = 0.1, g = 25.0;
  EXPECT_NEAR(hb.viscosity(g) * g, 10.0 + 2.0 * (std::sqrt(g) - std::sqrt(gc)), 1e-9);
  MaterialParams m;
  m.rheology = RheologyModel::newtonian;
  m.dynamic_viscosity = 1e-3;
  EXPECT_EQ(Rheology(m).viscosity(123.0), 1e-3);
}

}  // namespace
}  // namespace sphfdem

namespace sphfdem {
namespace {

TEST(Rheology, FrictionAngleMakesTheYieldStressGrowWithPressure) {
  MaterialParams m;
  m.rheology = RheologyModel::bingham;
  m.yield_stress = 100.0;
  m.eta0 = 10.0;
  m.consistency = 1.0;
  m.friction_angle = 35.0;
  const Rheology r(m);
  const double tan_phi = std::tan(35.0 * std::acos(-1.0) / 180.0);
  const double p = 2000.0, tau = 100.0 + p * tan_phi, gc = tau / 10.0;
  EXPECT_TRUE(r.pressure_dependent());
  EXPECT_DOUBLE_EQ(r.viscosity(0.5 * gc, p), 10.0);                          // below the yield: eta0
  EXPECT_NEAR(r.viscosity(4.0 * gc, p) * 4.0 * gc, tau + 1.0 * 3.0 * gc, 1e-9);  // Eq. 21 with tau_y(p)
  EXPECT_NEAR(r.viscosity(4.0 * gc, -50.0), r.viscosity(4.0 * gc, 0.0), 0.0);    // tension adds no strength
  m.friction_angle = 0.0;
  const Rheology plain(m);
  EXPECT_EQ(plain.viscosity(123.0, 5000.0), plain.viscosity(123.0));
}

// --- Laplacian tensor correction ------------------------------------------------------------

// A neighbourhood of particle i at the origin: separations x_ij = x_i - x_j and weights
// w_ij = -V F / (r^2 + eta^2) of the Wendland C2 kernel, as the SPH pass gathers them.
struct Neighbourhood {
  std::vector<std::array<double, 3>> x;
  std::vector<double> w;
};

Neighbourhood lattice_neighbourhood(double dp, double h, double shear, double jitter, std::uint64_t seed) {
  const WendlandC2Kernel k(h);
  Random rng(seed);
  Neighbourhood nb;
  const int n = static_cast<int>(std::ceil(k.support() / dp)) + 2;
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      for (int c = -n; c <= n; ++c) {
        if (a == 0 && b == 0 && c == 0) continue;
        // rows of constant y slid along x by shear * y, as in a channel flow after a time
        const double y = b * dp + jitter * dp * rng.uniform(-1.0, 1.0);
        const double p[3] = {a * dp + shear * y + jitter * dp * rng.uniform(-1.0, 1.0), y,
                             c * dp + jitter * dp * rng.uniform(-1.0, 1.0)};
        const double d[3] = {-p[0], -p[1], -p[2]};
        const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (r2 >= k.support() * k.support()) continue;
        nb.x.push_back({d[0], d[1], d[2]});
        nb.w.push_back(-dp * dp * dp * k.grad_factor(std::sqrt(r2)) / (r2 + 0.01 * h * h));
      }
  return nb;
}

LaplacianMoments moments_of(const Neighbourhood& nb) {
  LaplacianMoments m;
  for (std::size_t j = 0; j < nb.x.size(); ++j) m.add(nb.w[j], nb.x[j][0], nb.x[j][1], nb.x[j][2]);
  return m;
}

// Morris' term with weight q(x) = r^2 (scaled) or x^T A x, on f(x) = 1/2 x^T H x + g.x: the
// value at i estimates tr H. The 2 is that of (mu_i + mu_j) = 2 mu in the momentum equation.
template <class Q>
double morris_laplacian(const Neighbourhood& nb, const double H[3][3], const double g[3], Q&& q) {
  double sum = 0.0;
  for (std::size_t j = 0; j < nb.x.size(); ++j) {
    const auto& d = nb.x[j];
    const double xj[3] = {-d[0], -d[1], -d[2]};  // x_j - x_i
    double fj = 0.0;
    for (int a = 0; a < 3; ++a) {
      fj += g[a] * xj[a];
      for (int b = 0; b < 3; ++b) fj += 0.5 * H[a][b] * xj[a] * xj[b];
    }
    sum += 2.0 * nb.w[j] * q(d[0], d[1], d[2]) * fj;  // f_j - f_i with f_i = 0
  }
  return sum;
}

void random_quadratic(Random& rng, double H[3][3], double g[3]) {
  for (int a = 0; a < 3; ++a) {
    g[a] = rng.uniform(-1.0, 1.0);
    for (int b = 0; b <= a; ++b) H[a][b] = H[b][a] = rng.uniform(-1.0, 1.0);
  }
}

TEST(LaplacianCorrection, IsTheScalarRenormalisationOnACubicLattice) {
  const double dp = 0.01, h = 1.3 * dp;
  const LaplacianMoments m = moments_of(lattice_neighbourhood(dp, h, 0.0, 0.0, 1));
  double a[6];
  ASSERT_TRUE(laplacian_correction_tensor(m, a));
  const double scalar = 3.0 / m.trace();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], scalar, 1e-10 * scalar);
  for (int k = 3; k < 6; ++k) EXPECT_NEAR(a[k], 0.0, 1e-10 * scalar);
}

// A lattice whose rows have slid past each other (point-symmetric, so the first moment
// vanishes): the scalar renormalisation misses the Laplacian of u(y) by a fixed fraction that
// no refinement removes; the tensor is exact for every quadratic field.
TEST(LaplacianCorrection, ExactForQuadraticsOnASlidLatticeWhereTheScalarIsNot) {
  Random rng(7);
  for (double dp : {0.01, 0.001}) {
    const double h = 1.3 * dp;
    const Neighbourhood nb = lattice_neighbourhood(dp, h, 0.3, 0.0, 2);
    const LaplacianMoments m = moments_of(nb);
    double a[6];
    ASSERT_TRUE(laplacian_correction_tensor(m, a));
    const double scalar = 3.0 / m.trace();
    const double Hyy[3][3] = {{0, 0, 0}, {0, 1, 0}, {0, 0, 0}}, zero[3] = {0, 0, 0};
    const double with_scalar =
        morris_laplacian(nb, Hyy, zero, [&](double x, double y, double z) { return scalar * (x * x + y * y + z * z); });
    EXPECT_GT(std::abs(with_scalar - 1.0), 1e-3) << "the slid lattice should defeat the scalar form, dp = " << dp;
    for (int trial = 0; trial < 5; ++trial) {
      double H[3][3], g[3];
      random_quadratic(rng, H, g);
      const double exact = H[0][0] + H[1][1] + H[2][2];
      const double with_tensor =
          morris_laplacian(nb, H, g, [&](double x, double y, double z) { return quadratic_form(a, x, y, z); });
      EXPECT_NEAR(with_tensor, exact, 1e-9 * (1.0 + std::abs(exact))) << "dp = " << dp << ", trial " << trial;
    }
  }
}

// Disordered particles: the first moment no longer vanishes, but on a pure quadratic form
// (zero gradient at i) the tensor is still exact, and A stays positive definite.
TEST(LaplacianCorrection, ExactForQuadraticFormsOnDisorderedParticles) {
  Random rng(11);
  const double dp = 0.02, h = 1.3 * dp;
  for (std::uint64_t seed = 3; seed < 8; ++seed) {
    const Neighbourhood nb = lattice_neighbourhood(dp, h, 0.0, 0.3, seed);
    double a[6];
    ASSERT_TRUE(laplacian_correction_tensor(moments_of(nb), a));
    double H[3][3], g[3];
    random_quadratic(rng, H, g);
    const double zero[3] = {0, 0, 0};
    const double exact = H[0][0] + H[1][1] + H[2][2];
    EXPECT_NEAR(morris_laplacian(nb, H, zero, [&](double x, double y, double z) { return quadratic_form(a, x, y, z); }),
                exact, 1e-9 * (1.0 + std::abs(exact)));
    EXPECT_GT(quadratic_form(a, 1, 0, 0), 0.0);
    EXPECT_GT(quadratic_form(a, 0, 1, 0), 0.0);
    EXPECT_GT(quadratic_form(a, 0, 0, 1), 0.0);
  }
}

// A neighbourhood in a plane cannot determine the out-of-plane second derivative: refused.
TEST(LaplacianCorrection, RefusesAPlanarNeighbourhood) {
  LaplacianMoments m;
  for (int a = -2; a <= 2; ++a)
    for (int b = -2; b <= 2; ++b)
      if (a || b) m.add(1.0, 0.01 * a, 0.01 * b, 0.0);
  double t[6] = {-1, -1, -1, -1, -1, -1};
  EXPECT_FALSE(laplacian_correction_tensor(m, t));
  EXPECT_EQ(t[0], -1.0);
}

// --- Implicit viscous step -------------------------------------------------------------------

// A random coupling of nf fluid particles and nw walls: symmetric fluid pairs (equal masses),
// each wall seen by some fluid particles, each wall mirroring a few fluid particles.
ViscousCoupling random_coupling(std::size_t nf, std::size_t nw, Random& rng) {
  std::vector<std::vector<std::pair<std::uint32_t, double>>> rows(nf);
  for (std::size_t i = 0; i < nf; ++i)
    for (std::size_t j = i + 1; j < nf; ++j)
      if (rng.uniform() < 0.3) {
        const double c = rng.uniform(1.0, 1e4);  // stiff: c dt >> 1 for dt = 1e-2
        rows[i].push_back({static_cast<std::uint32_t>(j), c});
        rows[j].push_back({static_cast<std::uint32_t>(i), c});
      }
  for (std::size_t w = 0; w < nw; ++w)
    for (std::size_t i = 0; i < nf; ++i)
      if (rng.uniform() < 0.2) rows[i].push_back({static_cast<std::uint32_t>(nf + w), rng.uniform(1.0, 1e4)});
  ViscousCoupling c;
  c.start.push_back(0);
  for (auto& r : rows) {
    for (auto& [j, v] : r) c.col.push_back(j), c.coef.push_back(v);
    c.start.push_back(c.col.size());
  }
  c.wall_start.push_back(0);
  for (std::size_t w = 0; w < nw; ++w) {
    const std::size_t first = c.wall_col.size();
    double sum = 0.0;
    for (std::size_t i = 0; i < nf; ++i)
      if (rng.uniform() < 0.25) {
        const double s = rng.uniform(0.1, 1.0);
        c.wall_col.push_back(static_cast<std::uint32_t>(i)), c.wall_weight.push_back(s), sum += s;
      }
    for (std::size_t q = first; q < c.wall_col.size(); ++q) c.wall_weight[q] /= sum;
    c.wall_start.push_back(c.wall_col.size());
  }
  return c;
}

// The step's own equations, v_i/dt - sum c (v_j - v_i) - sum c (v_w - v_i) = v_old/dt with the
// mirrored wall velocity v_w = 2 w - sum s v of the solution, hold to the solver's tolerance;
// held particles keep their velocity.
TEST(ImplicitViscosity, SolvesTheBackwardEulerStepWithTheWallsMirroringTheSolution) {
  Random rng(5);
  const std::size_t nf = 40, nw = 6, n = nf + nw;
  const ViscousCoupling c = random_coupling(nf, nw, rng);
  std::vector<double> vx(n), vy(n), vz(n), wx(n, 0.0), wy(n, 0.0), wz(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) vx[i] = rng.uniform(-1, 1), vy[i] = rng.uniform(-1, 1), vz[i] = rng.uniform(-1, 1);
  for (std::size_t w = nf; w < n; ++w) wx[w] = rng.uniform(-1, 1);
  std::vector<char> held(nf, 0);
  held[3] = held[17] = 1;
  const std::vector<double> old_x = vx, old_y = vy, old_z = vz;
  double* const v[3] = {vx.data(), vy.data(), vz.data()};
  const double* const w[3] = {wx.data(), wy.data(), wz.data()};
  const double dt = 1e-2;
  const ImplicitViscosityStats st = solve_implicit_viscosity(c, nf, dt, held, v, w, 1e-12, 1000);
  ASSERT_TRUE(st.converged) << st.error;
  const std::vector<double>* now[3] = {&vx, &vy, &vz};
  const std::vector<double>* old[3] = {&old_x, &old_y, &old_z};
  const std::vector<double>* wall[3] = {&wx, &wy, &wz};
  for (int d = 0; d < 3; ++d) {
    const auto& u = *now[d];
    EXPECT_EQ(u[3], (*old[d])[3]);
    EXPECT_EQ(u[17], (*old[d])[17]);
    for (std::size_t i = 0; i < nf; ++i) {
      if (held[i]) continue;
      double lhs = u[i] / dt, scale = std::abs(u[i] / dt);
      for (std::size_t k = c.start[i]; k < c.start[i + 1]; ++k) {
        const std::size_t j = c.col[k];
        double vj = j < nf ? u[j] : 2.0 * (*wall[d])[j];
        if (j >= nf)
          for (std::size_t q = c.wall_start[j - nf]; q < c.wall_start[j - nf + 1]; ++q) vj -= c.wall_weight[q] * u[c.wall_col[q]];
        lhs -= c.coef[k] * (vj - u[i]);
        scale += c.coef[k] * (std::abs(vj) + std::abs(u[i]));
      }
      EXPECT_NEAR(lhs, (*old[d])[i] / dt, 1e-9 * scale) << "component " << d << ", particle " << i;
    }
  }
}

// Without walls and held particles, equal masses and symmetric pairs: the step exchanges
// momentum between particles and keeps its total, and it only takes kinetic energy out.
TEST(ImplicitViscosity, KeepsMomentumAndDissipatesWithoutWalls) {
  Random rng(9);
  const std::size_t nf = 50;
  const ViscousCoupling c = random_coupling(nf, 0, rng);
  std::vector<double> vx(nf), vy(nf), vz(nf), zero(nf, 0.0);
  for (std::size_t i = 0; i < nf; ++i) vx[i] = rng.uniform(-1, 1), vy[i] = rng.uniform(-1, 1), vz[i] = rng.uniform(-1, 1);
  auto total = [](const std::vector<double>& u) {
    double s = 0.0;
    for (double x : u) s += x;
    return s;
  };
  auto energy = [&] {
    double e = 0.0;
    for (std::size_t i = 0; i < nf; ++i) e += vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
    return e;
  };
  const double px = total(vx), py = total(vy), pz = total(vz), e0 = energy();
  double* const v[3] = {vx.data(), vy.data(), vz.data()};
  const double* const w[3] = {zero.data(), zero.data(), zero.data()};
  ASSERT_TRUE(solve_implicit_viscosity(c, nf, 1e-2, std::vector<char>(nf, 0), v, w, 1e-13, 1000).converged);
  EXPECT_NEAR(total(vx), px, 1e-9);
  EXPECT_NEAR(total(vy), py, 1e-9);
  EXPECT_NEAR(total(vz), pz, 1e-9);
  EXPECT_LT(energy(), e0);
}

// Too few iterations for the tolerance: reported as not converged (the run turns that into
// exit code 3), not passed off as a solution.
TEST(ImplicitViscosity, ReportsASolveThatDoesNotConverge) {
  Random rng(13);
  const std::size_t nf = 60;
  const ViscousCoupling c = random_coupling(nf, 4, rng);
  std::vector<double> vx(nf + 4), vy(nf + 4, 0.0), vz(nf + 4, 0.0), zero(nf + 4, 0.0);
  for (auto& x : vx) x = rng.uniform(-1, 1);
  double* const v[3] = {vx.data(), vy.data(), vz.data()};
  const double* const w[3] = {zero.data(), zero.data(), zero.data()};
  const ImplicitViscosityStats st = solve_implicit_viscosity(c, nf, 1.0, std::vector<char>(nf, 0), v, w, 1e-14, 1);
  EXPECT_FALSE(st.converged);
  EXPECT_GT(st.error, 1e-14);
}

}  // namespace

// One list of particle fields: every array of ParticleArrays is in it (a member added to the
// struct but not to the list changes the struct's size and fails here), and storage, adding and
// removing particles walk it.
TEST(ParticleArrays, EveryArrayIsInTheFieldList) {
  EXPECT_EQ(sizeof(ParticleArrays), 2 * sizeof(std::size_t) + particle_fields().size() * sizeof(std::vector<double>) +
                                        sizeof(std::vector<std::int64_t>) + sizeof(std::vector<MaterialField>));
  const auto& fields = particle_fields();
  int hashed = 0;
  for (std::size_t a = 0; a < fields.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b) EXPECT_FALSE(fields[a].member == fields[b].member) << fields[a].name << " listed twice";
    if (fields[a].use & field_hash) ++hashed;
  }
  EXPECT_EQ(hashed, 7);  // x, y, z, vx, vy, vz, rho
}

TEST(ParticleArrays, RemovingFluidKeepsTheOthersInOrderAndTheWalls) {
  ParticleArrays P;
  for (int k = 0; k < 3; ++k) P.add_wall(Vec3(10.0 + k, 0, 0), 1000.0, 1.0, 100 + k);
  for (int k = 0; k < 6; ++k) P.add_fluid({double(k), 0, 0, 0.5 * k, 0, 0}, 1000.0 + k, 2.0, k, 0.25 * k);
  ASSERT_EQ(P.fluid, 6u);
  ASSERT_EQ(P.wall, 3u);
  for (const auto& f : particle_fields()) EXPECT_EQ((P.*f.member).size(), 9u) << f.name;
  const std::vector<char> gone = {0, 1, 0, 0, 1, 1};
  EXPECT_EQ(P.remove_fluid(gone), 3u);
  ASSERT_EQ(P.fluid, 3u);
  ASSERT_EQ(P.size(), 6u);
  for (const auto& f : particle_fields()) EXPECT_EQ((P.*f.member).size(), 6u) << f.name;
  const std::vector<std::int64_t> ids = {0, 2, 3};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(P.id[i], ids[i]);
    EXPECT_EQ(P.x[i], double(ids[i]));
    EXPECT_EQ(P.vx[i], 0.5 * double(ids[i]));
    EXPECT_EQ(P.rho[i], 1000.0 + double(ids[i]));
    EXPECT_EQ(P.guided_until[i], 0.25 * double(ids[i]));
    EXPECT_EQ(P.laplacian_scale[i], 1.0);
  }
  std::set<std::int64_t> walls(P.id.begin() + 3, P.id.end());
  EXPECT_EQ(walls, (std::set<std::int64_t>{100, 101, 102}));
  for (std::size_t w = 3; w < 6; ++w) EXPECT_EQ(P.x[w], 10.0 + double(P.id[w] - 100));
}

// A flow material's own field (sph/flow_material.hpp) travels with the particles: added,
// reordered and removed like the common ones, new particles taking its initial value.
TEST(ParticleArrays, MaterialFieldsMoveWithTheirParticles) {
  ParticleArrays P;
  for (int k = 0; k < 2; ++k) P.add_wall(Vec3(10.0 + k, 0, 0), 1000.0, 1.0, 100 + k);
  const std::size_t s = P.add_material_field({"stress_xx", "Pa", field_snapshot | field_checkpoint, -7.0});
  ASSERT_EQ(P.material[s].values.size(), 2u);
  for (int k = 0; k < 4; ++k) {
    P.add_fluid({double(k), 0, 0, 0, 0, 0}, 1000.0, 2.0, k);
    P.material[s].values[P.fluid - 1] = 10.0 * k;  // a value of the particle's own
  }
  ASSERT_EQ(P.material[s].values.size(), P.size());
  for (std::size_t w = P.fluid; w < P.size(); ++w) EXPECT_EQ(P.material[s].values[w], -7.0);  // walls: initial
  // Reverse the fluid: the field follows the ids.
  std::vector<std::uint32_t> order = {3, 2, 1, 0, 4, 5};
  std::vector<double> scratch;
  std::vector<std::int64_t> scratch_id;
  P.permute(order, scratch, scratch_id);
  for (std::size_t i = 0; i < P.fluid; ++i) EXPECT_EQ(P.material[s].values[i], 10.0 * double(P.id[i]));
  EXPECT_EQ(P.remove_fluid({1, 0, 0, 1}), 2u);  // ids 3 and 0
  ASSERT_EQ(P.material[s].values.size(), P.size());
  for (std::size_t i = 0; i < P.fluid; ++i) EXPECT_EQ(P.material[s].values[i], 10.0 * double(P.id[i]));
  EXPECT_EQ(P.material[s].values[P.fluid], -7.0);
}

}  // namespace sphfdem
