#pragma once
// The kernels' values W and gradient factors F = (dW/dr) / r as functions of q = r / h (Bao et
// al. 2023 Eq. 1-2; the cubic spline of Monaghan & Lattanzio 1985, Wendland C2 of Wendland
// 1995), one text for the kernels of sph/kernel.hpp and for the batch loops
// (sph/pair_scalars_loop.inc). They have internal linkage: the batch loop is also compiled for
// AVX-512 (pair_scalars_avx512.cpp), and an AVX-512 copy of an inline function with external
// linkage could be picked by the linker for code that runs on a CPU without it.
namespace sphfdem::kernel_formula {

// The cubic spline's W, sigma = 1 / (pi h^3). Both branches evaluated and one selected, as below.
static inline double cubic_spline_value(double q, double sigma) {
  const double t = 2.0 - q;
  const double inner = sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
  const double outer = sigma * 0.25 * t * t * t;
  return q < 1.0 ? inner : (q < 2.0 ? outer : 0.0);
}

// Wendland C2's W, sigma = 21 / (16 pi h^3).
static inline double wendland_c2_value(double q, double sigma) {
  const double t = 1.0 - 0.5 * q;
  const double t2 = t * t;
  return q >= 2.0 ? 0.0 : sigma * t2 * t2 * (2.0 * q + 1.0);
}

// The cubic spline's F, s = sigma / h^2. Both branches are evaluated and one is selected: in a pair
// loop q < 1 holds for one neighbour in eight, at random, and a branch on it mispredicts; the
// select also vectorises. (At q = 0 the outer branch divides by zero; its value is not selected.)
static inline double cubic_spline_grad_factor(double q, double s) {
  const double t = 2.0 - q;
  const double inner = s * (-3.0 + 2.25 * q);
  const double outer = -0.75 * s * t * t / q;
  return q < 1.0 ? inner : (q < 2.0 ? outer : 0.0);
}

// Wendland C2, c = -5 sigma / h^2 (as the product -5 sigma (1/h) (1/h), in that order).
static inline double wendland_c2_grad_factor(double q, double c) {
  const double t = 1.0 - 0.5 * q;
  return q >= 2.0 ? 0.0 : c * t * t * t;
}

}  // namespace sphfdem::kernel_formula
