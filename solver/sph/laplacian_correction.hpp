#pragma once
// Tensor renormalisation of Morris et al. 1997's SPH Laplacian, after the second-derivative
// correction of Fatehi & Manzari 2011 (Comput. Math. Appl. 61:482).
//
// Morris' viscous term at particle i is sum_j w_ij r_ij^2 (f_j - f_i) with w_ij = -V_j F_ij /
// (r_ij^2 + eta^2) >= 0 (F the kernel's gradient factor, grad W = F x_ij). For a quadratic f
// its value is H : M with M = sum_j w_ij r_ij^2 x_ij (x) x_ij, so it is the Laplacian tr(H)
// only where M is isotropic. A scalar renormalisation (3 / tr M) fixes the size of M but not
// its shape. A sheared lattice, whose rows slide past each other by gamma_dot t dp, has an
// anisotropic M whatever dp is (in the Bingham channel, 3 M_yy / tr M = 0.994 in the yielded
// zone at 20 and at 40 rows), so the error it makes does not shrink under refinement.
//
// The correction replaces r^2 by x^T A x, with the symmetric A of particle i solving
//   sum_ab A_ab N_abcd = delta_cd,   N_abcd = sum_j w_ij x_a x_b x_c x_d,
// which makes the term exact for every quadratic field (and for the mu' f' part of a variable
// viscosity). On an isotropic neighbourhood A = (3 / tr M) I, the scalar renormalisation.
// N is a quadratic form on symmetric tensors (S : N : S = sum w (x^T S x)^2 >= 0), so the
// 6 x 6 system is symmetric positive definite on any neighbourhood that spans three dimensions.

namespace sphfdem {

// The 15 distinct components of the fully symmetric fourth moment N of one particle.
struct LaplacianMoments {
  double xxxx = 0, yyyy = 0, zzzz = 0;
  double xxxy = 0, xxxz = 0, yyyx = 0, yyyz = 0, zzzx = 0, zzzy = 0;
  double xxyy = 0, xxzz = 0, yyzz = 0;
  double xxyz = 0, yyxz = 0, zzxy = 0;

  void add(double w, double dx, double dy, double dz) {
    const double xx = w * dx * dx, yy = w * dy * dy, zz = w * dz * dz;
    xxxx += xx * dx * dx, yyyy += yy * dy * dy, zzzz += zz * dz * dz;
    xxxy += xx * dx * dy, xxxz += xx * dx * dz;
    yyyx += yy * dy * dx, yyyz += yy * dy * dz;
    zzzx += zz * dz * dx, zzzy += zz * dz * dy;
    xxyy += xx * dy * dy, xxzz += xx * dz * dz, yyzz += yy * dz * dz;
    xxyz += xx * dy * dz, yyxz += yy * dx * dz, zzxy += zz * dx * dy;
  }
  void merge(const LaplacianMoments& o) {
    xxxx += o.xxxx, yyyy += o.yyyy, zzzz += o.zzzz;
    xxxy += o.xxxy, xxxz += o.xxxz, yyyx += o.yyyx, yyyz += o.yyyz, zzzx += o.zzzx, zzzy += o.zzzy;
    xxyy += o.xxyy, xxzz += o.xxzz, yyzz += o.yyzz;
    xxyz += o.xxyz, yyxz += o.yyxz, zzxy += o.zzxy;
  }
  // tr M = sum w r^4 = N_aacc.
  double trace() const { return xxxx + yyyy + zzzz + 2.0 * (xxyy + xxzz + yyzz); }
};

// The correction tensor (A_xx, A_yy, A_zz, A_xy, A_xz, A_yz). Returns false, leaving a
// untouched, when the system is not positive definite or A is not (a weight x^T A x < 0 in
// some direction would make the viscous term anti-diffusive).
bool laplacian_correction_tensor(const LaplacianMoments& n, double a[6]);

// x^T A x for a tensor stored as above.
inline double quadratic_form(const double a[6], double dx, double dy, double dz) {
  return a[0] * dx * dx + a[1] * dy * dy + a[2] * dz * dz + 2.0 * (a[3] * dx * dy + a[4] * dx * dz + a[5] * dy * dz);
}

}  // namespace sphfdem
