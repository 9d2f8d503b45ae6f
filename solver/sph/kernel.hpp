#pragma once
// SPH smoothing kernels in 3D, Bao et al. 2023 Eq. 1-2, with compact support 2h:
//  - cubic spline (Monaghan & Lattanzio 1985; Abaqus' default), sigma = 1/(pi h^3);
//  - Wendland C2 (Wendland 1995; Dehnen & Aly 2012), sigma = 21/(16 pi h^3).
// w(r) is W, and grad_factor(r) is (dW/dr)/r, so that grad_i W_ij = (x_i - x_j) grad_factor.
// Both are inline: they sit in the innermost pair loops.
#include <numbers>
#include <string>

#include "sph/kernel_formulas.hpp"

namespace sphfdem {

enum class KernelType { cubic_spline, wendland_c2 };

struct CubicSplineKernel {
  double h, inv_h, sigma;
  explicit CubicSplineKernel(double h_) : h(h_), inv_h(1.0 / h_), sigma(1.0 / (std::numbers::pi * h_ * h_ * h_)) {}
  double support() const { return 2.0 * h; }
  // sph/kernel_formulas.hpp
  double w(double r) const { return kernel_formula::cubic_spline_value(r * inv_h, sigma); }
  // sph/kernel_formulas.hpp (its two branches evaluated and one selected), with s = sigma / h^2
  double grad_scale() const { return sigma * inv_h * inv_h; }
  double grad_factor(double r) const { return kernel_formula::cubic_spline_grad_factor(r * inv_h, grad_scale()); }
};

struct WendlandC2Kernel {
  double h, inv_h, sigma;
  explicit WendlandC2Kernel(double h_)
      : h(h_), inv_h(1.0 / h_), sigma(21.0 / (16.0 * std::numbers::pi * h_ * h_ * h_)) {}
  double support() const { return 2.0 * h; }
  double w(double r) const { return kernel_formula::wendland_c2_value(r * inv_h, sigma); }
  // sph/kernel_formulas.hpp, with c = -5 sigma / h^2
  double grad_scale() const { return -5.0 * sigma * inv_h * inv_h; }
  double grad_factor(double r) const { return kernel_formula::wendland_c2_grad_factor(r * inv_h, grad_scale()); }
};

}  // namespace sphfdem
