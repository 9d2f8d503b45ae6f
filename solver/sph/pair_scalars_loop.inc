// The loop of sph/pair_scalars.hpp, one text for its two compilations (pair_scalars.cpp for plain
// x86-64, pair_scalars_avx512.cpp for AVX-512). Included inside an unnamed namespace: nothing
// here has external linkage, and nothing with external linkage from a shared header is
// instantiated: the gradient factors are sph/kernel_formulas.hpp's (internal linkage, the
// kernels' own text), and the minimum is written out as std::min(v, 0.0) evaluates it,
// (0.0 < v) ? 0.0 : v, so that -0.0 stays -0.0. Every expression is kernel.hpp's and the
// momentum pass's, with their operations in their order.
void gradient_factors_loop(const GradFactorConstants& k, const double* __restrict r2_, int count, double* __restrict f_) {
  // kernel.hpp's grad_factor(r) of r = sqrt(r^2)
  const double inv_h = k.inv_h, scale = k.scale;
  if (k.wendland) {
#pragma GCC ivdep
    for (int t = 0; t < count; ++t) f_[t] = kernel_formula::wendland_c2_grad_factor(__builtin_sqrt(r2_[t]) * inv_h, scale);
  } else {
#pragma GCC ivdep
    for (int t = 0; t < count; ++t) f_[t] = kernel_formula::cubic_spline_grad_factor(__builtin_sqrt(r2_[t]) * inv_h, scale);
  }
}

void kernel_values_loop(const KernelValueConstants& k, const double* __restrict r2_, int count, double* __restrict w_) {
  // kernel.hpp's w(r) of r = sqrt(r^2)
  const double inv_h = k.inv_h, sigma = k.sigma;
  if (k.wendland) {
#pragma GCC ivdep
    for (int t = 0; t < count; ++t) w_[t] = kernel_formula::wendland_c2_value(__builtin_sqrt(r2_[t]) * inv_h, sigma);
  } else {
#pragma GCC ivdep
    for (int t = 0; t < count; ++t) w_[t] = kernel_formula::cubic_spline_value(__builtin_sqrt(r2_[t]) * inv_h, sigma);
  }
}

void pair_scalars_loop(const PairScalarsInput& a, int count, const PairScalarsOutput& o) {
  const PairIn* __restrict in = a.in;
  const std::uint32_t* __restrict q_ = a.q;
  const double* __restrict dx_ = a.dx;
  const double* __restrict dy_ = a.dy;
  const double* __restrict dz_ = a.dz;
  const double* __restrict r2_ = a.r2;
  double* __restrict vdotr_ = o.vdotr;
  double* __restrict av_ = o.av;
  const double vxi = a.vxi, vyi = a.vyi, vzi = a.vzi, rhoi = a.rhoi, ci = a.ci;
  const double alpha = a.alpha, h = a.h, eta2 = a.eta2;
  gradient_factors_loop(a.kernel, r2_, count, o.f);
#pragma GCC ivdep
  for (int t = 0; t < count; ++t) {
    const PairIn& J = in[q_[t]];
    const double vx = vxi - J.vx, vy = vyi - J.vy, vz = vzi - J.vz;
    vdotr_[t] = vx * dx_[t] + vy * dy_[t] + vz * dz_[t];
  }
  if (alpha > 0.0) {
#pragma GCC ivdep
    for (int t = 0; t < count; ++t) {
      const PairIn& J = in[q_[t]];
      const double cbar = 0.5 * (ci + J.c);
      const double v = vdotr_[t];
      av_[t] = -alpha * cbar * h * (0.0 < v ? 0.0 : v) / ((r2_[t] + eta2) * (0.5 * (rhoi + J.rho)));
    }
  }
}
