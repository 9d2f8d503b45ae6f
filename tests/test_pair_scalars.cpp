// sph/pair_scalars.hpp: both forms of the batch loop (plain and AVX-512) give the pair body's
// own expressions bit for bit: kernel.hpp's gradient factor of sqrt(r^2), v_ij . x_ij and
// Monaghan's term as momentum.cpp wrote it, and the kernels' values as kernel.hpp wrote them,
// over random pairs and the edges where the expressions switch (q = 0, 1 and 2, approaching and
// receding pairs, v . x = -0 and +0).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "core/random.hpp"
#include "sph/candidate_filter.hpp"
#include "sph/kernel.hpp"
#include "sph/pair_scalars.hpp"

namespace sphfdem {
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct Batch {
  std::vector<PairIn> in;
  std::vector<std::uint32_t> q;
  std::vector<double> dx, dy, dz, r2;
};

// n pairs of one particle i with neighbours j: separations inside the support 2h, a few on the
// switching points, some neighbours at rest relative to i (v . x = +0 or -0).
Batch make_batch(double h, int n, Random& rng) {
  Batch b;
  const double support = 2.0 * h;
  for (int t = 0; t < n; ++t) {
    const double vx = rng.uniform(-1.0, 1.0), vy = rng.uniform(-1.0, 1.0), vz = rng.uniform(-1.0, 1.0);
    PairIn J{vx, vy, vz, rng.uniform(990.0, 1010.0), 1.0, rng.uniform(0.0, 1e-3), rng.uniform(30.0, 40.0), 1e-6};
    if (t % 11 == 3) J.vx = J.vy = J.vz = 0.0;  // the particle i below is at rest too: v . x = +0
    double dx = rng.uniform(-support, support), dy = rng.uniform(-support, support), dz = rng.uniform(-support, support);
    switch (t % 13) {
      case 0: dx = dy = dz = 0.0; break;       // q = 0 (the outer branch's division by zero, not selected)
      case 1: dx = h, dy = dz = 0.0; break;     // q = 1
      case 2: dx = 0.0, dy = -std::nextafter(support, 0.0), dz = 0.0; break;  // q just below 2
      case 4: dx = -0.0, dy = 0.0, dz = 0.0; break;  // with v != 0: v . x of signed zeros
      default: break;
    }
    const double r2 = dx * dx + dy * dy + dz * dz;
    if (r2 >= support * support) continue;
    b.q.push_back(static_cast<std::uint32_t>(b.in.size()));
    b.in.push_back(J);
    b.dx.push_back(dx), b.dy.push_back(dy), b.dz.push_back(dz), b.r2.push_back(r2);
  }
  // neighbours in a shuffled order of rows, as a cell's are
  std::reverse(b.q.begin(), b.q.end());
  std::vector<PairIn> shuffled(b.in.size());
  for (std::size_t t = 0; t < b.q.size(); ++t) shuffled[b.q[t]] = b.in[b.in.size() - 1 - t];
  b.in = shuffled;
  return b;
}

template <class K>
void check_kernel(const char* name) {
  const double h = 0.0147;
  const K kernel(h);
  Random rng(11);
  const Batch b = make_batch(h, 700, rng);
  const int n = static_cast<int>(b.q.size());
  ASSERT_GT(n, 300);
  const double vxi = 0.0, vyi = 0.0, vzi = 0.0, rhoi = 1003.0, ci = 34.3, alpha = 0.1, eta2 = 0.01 * h * h;
  const PairScalarsInput input{b.in.data(), b.q.data(), b.dx.data(), b.dy.data(), b.dz.data(), b.r2.data(),
                               vxi, vyi, vzi, rhoi, ci,
                               grad_factor_constants(kernel),
                               alpha, h, eta2};
  std::vector<double> f(n), vdotr(n), av(n);
  const auto check = [&](const char* form) {
    int approaching = 0, zero_signs = 0;
    for (int t = 0; t < n; ++t) {
      const PairIn& J = b.in[b.q[t]];
      // momentum.cpp's pair body before the batch
      const double want_f = kernel.grad_factor(std::sqrt(b.r2[t]));
      const double vx = vxi - J.vx, vy = vyi - J.vy, vz = vzi - J.vz;
      const double want_v = vx * b.dx[t] + vy * b.dy[t] + vz * b.dz[t];
      const double cbar = 0.5 * (ci + J.c);
      const double want_av = -alpha * cbar * h * std::min(want_v, 0.0) / ((b.r2[t] + eta2) * (0.5 * (rhoi + J.rho)));
      EXPECT_TRUE(same_bits(f[t], want_f)) << name << ", " << form << ": F at pair " << t << ": " << f[t] << " against " << want_f;
      EXPECT_TRUE(same_bits(vdotr[t], want_v)) << name << ", " << form << ": v.x at pair " << t;
      EXPECT_TRUE(same_bits(av[t], want_av)) << name << ", " << form << ": av at pair " << t << ": " << av[t] << " against " << want_av;
      approaching += want_v < 0.0 ? 1 : 0;
      zero_signs += want_v == 0.0 ? 1 : 0;
    }
    // the batch covers both signs of v . x, and zeros
    EXPECT_GT(approaching, n / 4);
    EXPECT_LT(approaching, 3 * n / 4);
    EXPECT_GT(zero_signs, 0);
  };
  pair_scalars_plain(input, n, {f.data(), vdotr.data(), av.data()});
  check("plain");
  if (candidate_filter_vector_available()) {
    std::fill(f.begin(), f.end(), -1.0);
    pair_scalars_vector(input, n, {f.data(), vdotr.data(), av.data()});
    check("AVX-512");
  }
  // every batch length up to the neighbour buffer's (the vector loop's tails)
  for (int count = 0; count <= std::min(n, 40); ++count) {
    std::vector<double> g(count + 1, 7.0), v(count + 1, 7.0), a(count + 1, 7.0);
    pair_scalars(input, count, {g.data(), v.data(), a.data()});
    for (int t = 0; t < count; ++t) EXPECT_TRUE(same_bits(g[t], f[t]) && same_bits(v[t], vdotr[t]) && same_bits(a[t], av[t]));
    EXPECT_EQ(g[count], 7.0) << "wrote past the batch of " << count;
  }
}

TEST(PairScalars, CubicSplineGivesThePairBodysBits) { check_kernel<CubicSplineKernel>("cubic spline"); }
TEST(PairScalars, WendlandGivesThePairBodysBits) { check_kernel<WendlandC2Kernel>("Wendland C2"); }

// Without viscosity (alpha = 0) the term is not written at all: the pass does not read it.
TEST(PairScalars, NoArtificialViscosityWritesNoTerm) {
  const double h = 0.01;
  Random rng(3);
  const Batch b = make_batch(h, 64, rng);
  const int n = static_cast<int>(b.q.size());
  const CubicSplineKernel kernel(h);
  const PairScalarsInput input{b.in.data(), b.q.data(), b.dx.data(), b.dy.data(), b.dz.data(), b.r2.data(),
                               0.0, 0.0, 0.0, 1000.0, 30.0, grad_factor_constants(kernel),
                               0.0, h, 0.01 * h * h};
  std::vector<double> f(n), v(n), av(n, 5.0);
  pair_scalars(input, n, {f.data(), v.data(), av.data()});
  for (int t = 0; t < n; ++t) EXPECT_EQ(av[t], 5.0);
}

// The kernels' values W(r) as kernel.hpp wrote them before they moved into
// sph/kernel_formulas.hpp (branches, no select): the reference for the batch loop and for w().
double old_cubic_spline_w(double h, double r) {
  const double inv_h = 1.0 / h, sigma = 1.0 / (std::numbers::pi * h * h * h);
  const double q = r * inv_h;
  if (q < 1.0) return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
  if (q < 2.0) {
    const double t = 2.0 - q;
    return sigma * 0.25 * t * t * t;
  }
  return 0.0;
}

double old_wendland_w(double h, double r) {
  const double inv_h = 1.0 / h, sigma = 21.0 / (16.0 * std::numbers::pi * h * h * h);
  const double q = r * inv_h;
  if (q >= 2.0) return 0.0;
  const double t = 1.0 - 0.5 * q;
  const double t2 = t * t;
  return sigma * t2 * t2 * (2.0 * q + 1.0);
}

// kernel_values (the walls' extrapolation's batch) and kernel.w give the old expressions' bits,
// plain and AVX-512, over random r in and beyond the support and on the switching points.
template <class K, class Old>
void check_values(const char* name, Old old) {
  const double h = 0.0147;
  const K kernel(h);
  Random rng(5);
  std::vector<double> r2;
  for (int t = 0; t < 500; ++t) r2.push_back(std::pow(rng.uniform(0.0, 2.2 * h), 2));
  for (const double r : {0.0, h, std::nextafter(h, 0.0), std::nextafter(2.0 * h, 0.0), 2.0 * h, 3.0 * h}) r2.push_back(r * r);
  const int n = static_cast<int>(r2.size());
  std::vector<double> want(n);
  for (int t = 0; t < n; ++t) {
    want[t] = old(h, std::sqrt(r2[t]));
    EXPECT_TRUE(same_bits(kernel.w(std::sqrt(r2[t])), want[t])) << name << ": w() at r^2 = " << r2[t];
  }
  const auto check = [&](const char* form, const std::vector<double>& w) {
    for (int t = 0; t < n; ++t)
      EXPECT_TRUE(same_bits(w[t], want[t])) << name << ", " << form << ": W at r^2 = " << r2[t] << ": " << w[t] << " against " << want[t];
  };
  std::vector<double> w(n + 1, 7.0);
  kernel_values_plain(kernel_value_constants(kernel), r2.data(), n, w.data());
  check("plain", w);
  EXPECT_EQ(w[n], 7.0);
  if (candidate_filter_vector_available()) {
    std::fill(w.begin(), w.end(), 7.0);
    kernel_values_vector(kernel_value_constants(kernel), r2.data(), n, w.data());
    check("AVX-512", w);
    EXPECT_EQ(w[n], 7.0) << "wrote past the batch";
  }
  // every batch length up to 40 (the vector loop's tails), through the dispatch
  for (int count = 0; count <= 40; ++count) {
    std::vector<double> v(count + 1, 7.0);
    kernel_values(kernel_value_constants(kernel), r2.data(), count, v.data());
    for (int t = 0; t < count; ++t) EXPECT_TRUE(same_bits(v[t], want[t]));
    EXPECT_EQ(v[count], 7.0) << "wrote past the batch of " << count;
  }
}

TEST(PairScalars, CubicSplineValuesGiveTheKernelsBits) { check_values<CubicSplineKernel>("cubic spline", old_cubic_spline_w); }
TEST(PairScalars, WendlandValuesGiveTheKernelsBits) { check_values<WendlandC2Kernel>("Wendland C2", old_wendland_w); }

}  // namespace
}  // namespace sphfdem
