#pragma once
// SPH smoothing kernels in 3D, Bao et al. 2023 Eq. 1-2, with compact support 2h:
//  - cubic spline (Monaghan & Lattanzio 1985; Abaqus' default), sigma = 1/(pi h^3);
//  - Wendland C2 (Wendland 1995; Dehnen & Aly 2012), sigma = 21/(16 pi h^3).
// w(r) is W, and grad_factor(r) is (dW/dr)/r, so that grad_i W_ij = (x_i - x_j) grad_factor.
// Both are inline: they sit in the innermost pair loops.
#include <numbers>
#include <string>

namespace sphfdem {

enum class KernelType { cubic_spline, wendland_c2 };

struct CubicSplineKernel {
  double h, inv_h, sigma;
  explicit CubicSplineKernel(double h_) : h(h_), inv_h(1.0 / h_), sigma(1.0 / (std::numbers::pi * h_ * h_ * h_)) {}
  double support() const { return 2.0 * h; }
  double w(double r) const {
    const double q = r * inv_h;
    if (q < 1.0) return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return sigma * 0.25 * t * t * t;
    }
    return 0.0;
  }
  // Both branches are evaluated and one is selected: in a pair loop q < 1 holds for one
  // neighbour in eight, at random, and a branch on it mispredicts. (At q = 0 the outer branch
  // divides by zero; its value is not selected.)
  double grad_factor(double r) const {
    const double q = r * inv_h;
    const double s = sigma * inv_h * inv_h;
    const double t = 2.0 - q;
    const double inner = s * (-3.0 + 2.25 * q);
    const double outer = -0.75 * s * t * t / q;
    return q < 1.0 ? inner : (q < 2.0 ? outer : 0.0);
  }
};

struct WendlandC2Kernel {
  double h, inv_h, sigma;
  explicit WendlandC2Kernel(double h_)
      : h(h_), inv_h(1.0 / h_), sigma(21.0 / (16.0 * std::numbers::pi * h_ * h_ * h_)) {}
  double support() const { return 2.0 * h; }
  double w(double r) const {
    const double q = r * inv_h;
    if (q >= 2.0) return 0.0;
    const double t = 1.0 - 0.5 * q;
    const double t2 = t * t;
    return sigma * t2 * t2 * (2.0 * q + 1.0);
  }
  double grad_factor(double r) const {
    const double q = r * inv_h;
    if (q >= 2.0) return 0.0;
    const double t = 1.0 - 0.5 * q;
    return -5.0 * sigma * inv_h * inv_h * t * t * t;
  }
};

}  // namespace sphfdem
