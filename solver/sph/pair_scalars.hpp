#pragma once
// The fluid pair passes' terms that cost a square root or a division, computed for a whole
// batch of one particle's neighbours at once: the kernel's gradient factor F(r) = (dW/dr) / r
// (Bao et al. 2023 Eq. 2; sph/kernel.hpp), v_ij . x_ij, and Monaghan's (1992) artificial
// viscosity term -alpha cbar h min(v_ij . x_ij, 0) / ((r^2 + eta^2) rhobar).
//
// Why a batch: the momentum pass (sph/momentum.cpp) evaluated these pair by pair, a square root
// and two divisions a pair in scalar form, and those set the pace of its arithmetic. Over the
// neighbour buffer (NeighbourGrid::for_each_later_neighbour_batch, up to 128 pairs) they run
// eight at a time with AVX-512 where the CPU has it (chosen at run time; the binaries stay plain
// x86-64), and the pass then adds the terms up pair by pair in the neighbours' order, as before.
// Only the expensive operations move into the vector loop: an earlier trial that moved the whole
// pair body there lost to its loads and stores between the loops (README, Limitations). The
// velocity-gradient pass takes the gradient factors alone (gradient_factors), and the walls'
// extrapolation the kernel's values W(r) (kernel_values).
//
// The same bits either way: the loop (pair_scalars_loop.inc) is one text compiled twice, for
// plain x86-64 and for AVX512F/AVX512VL, both without contraction into fused multiply-adds, and
// it evaluates the kernels' own formulas (sph/kernel_formulas.hpp, which kernel.hpp calls too)
// and the pass's expressions with their operations in their order (IEEE
// square root, division and selects are exact in either width). tests/test_pair_scalars.cpp
// compares both forms with kernel.hpp and the pass's old expressions bit for bit, and every
// state hash and regression series stayed as it was.
#include <cstdint>
#include <type_traits>

#include "sph/pair_fields.hpp"

namespace sphfdem {

// The kernel's gradient factor as constants (the loop's files include no kernel.hpp, whose
// inline members have external linkage: see pair_scalars_avx512.cpp).
struct GradFactorConstants {
  bool wendland = false;  // false: the cubic spline
  double inv_h = 0.0;     // 1 / h [1/m]
  double scale = 0.0;     // the kernel's grad_scale(): s or c of sph/kernel_formulas.hpp [1/m^5]
};

// The kernel's value as constants (the same two kernels).
struct KernelValueConstants {
  bool wendland = false;  // false: the cubic spline
  double inv_h = 0.0;     // 1 / h [1/m]
  double sigma = 0.0;     // the kernel's normalisation [1/m^3]
};

struct CubicSplineKernel;
struct WendlandC2Kernel;

// A kernel's constants (sph/kernel.hpp: the loop calls these two kernels' formulas).
template <class K>
GradFactorConstants grad_factor_constants(const K& kernel) {
  static_assert(std::is_same_v<K, CubicSplineKernel> || std::is_same_v<K, WendlandC2Kernel>,
                "sph/pair_scalars_loop.inc calls the cubic spline's and Wendland C2's gradient factors only");
  return {std::is_same_v<K, WendlandC2Kernel>, kernel.inv_h, kernel.grad_scale()};
}

template <class K>
KernelValueConstants kernel_value_constants(const K& kernel) {
  static_assert(std::is_same_v<K, CubicSplineKernel> || std::is_same_v<K, WendlandC2Kernel>,
                "sph/pair_scalars_loop.inc calls the cubic spline's and Wendland C2's values only");
  return {std::is_same_v<K, WendlandC2Kernel>, kernel.inv_h, kernel.sigma};
}

// One batch: particle i's fields and its neighbours j = q[t] (rows of `in`, the pass's packed
// copies) at separations x_i - x_j = (dx, dy, dz)[t], r^2 = r2[t], for t < count.
struct PairScalarsInput {
  const PairIn* in;
  const std::uint32_t* q;
  const double *dx, *dy, *dz, *r2;
  double vxi, vyi, vzi, rhoi, ci;
  GradFactorConstants kernel;
  double alpha, h, eta2;  // alpha = 0: av is not written
};

struct PairScalarsOutput {
  double* f;      // F(r_ij) [1/m^5]
  double* vdotr;  // (v_i - v_j) . (x_i - x_j) [m^2/s]
  double* av;     // Monaghan's term, in the units of p / rho^2 [m^5/(kg s^2)]; only where alpha > 0
};

// Fills out[t] for t < count: the vector form where candidate_filter_vector_available() (the
// same CPU features), the plain one otherwise.
void pair_scalars(const PairScalarsInput& in, int count, const PairScalarsOutput& out);
// F(sqrt(r2[t])) alone into f[t], t < count (the passes that need no more of the pair in a
// batch: the velocity gradient's), chosen as above.
void gradient_factors(const GradFactorConstants& kernel, const double* r2, int count, double* f);
// W(sqrt(r2[t])) into w[t], t < count (the walls' extrapolation, sph/wall_extrapolation.cpp),
// chosen as above: kernel.hpp's w() bit for bit.
void kernel_values(const KernelValueConstants& kernel, const double* r2, int count, double* w);
// The two forms of each, for the tests.
void pair_scalars_plain(const PairScalarsInput& in, int count, const PairScalarsOutput& out);
void pair_scalars_vector(const PairScalarsInput& in, int count, const PairScalarsOutput& out);  // AVX-512 only
void gradient_factors_plain(const GradFactorConstants& kernel, const double* r2, int count, double* f);
void gradient_factors_vector(const GradFactorConstants& kernel, const double* r2, int count, double* f);  // AVX-512 only
void kernel_values_plain(const KernelValueConstants& kernel, const double* r2, int count, double* w);
void kernel_values_vector(const KernelValueConstants& kernel, const double* r2, int count, double* w);  // AVX-512 only

}  // namespace sphfdem
