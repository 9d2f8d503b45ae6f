// Tensor renormalisation of Morris' SPH Laplacian (Fatehi & Manzari 2011); see the header.
#include "sph/laplacian_correction.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace sphfdem {

bool laplacian_correction_tensor(const LaplacianMoments& n, double a[6]) {
  // Unknowns u = (A_xx, A_yy, A_zz, A_xy, A_xz, A_yz); equation (cd) reads
  // sum_ab c_ab N_abcd u_ab = delta_cd with c_ab = 2 off the diagonal (A_ab = A_ba). Rows of
  // off-diagonal (cd) scaled by 2 make the matrix K_(cd)(ab) = c_cd c_ab N_abcd symmetric; the
  // right-hand side is unchanged (it is zero there).
  // N_abcd for the index pairs in the order above.
  const double N[6][6] = {
      // xx        yy        zz        xy        xz        yz
      {n.xxxx, n.xxyy, n.xxzz, n.xxxy, n.xxxz, n.xxyz},   // xx
      {n.xxyy, n.yyyy, n.yyzz, n.yyyx, n.yyxz, n.yyyz},   // yy
      {n.xxzz, n.yyzz, n.zzzz, n.zzxy, n.zzzx, n.zzzy},   // zz
      {n.xxxy, n.yyyx, n.zzxy, n.xxyy, n.xxyz, n.yyxz},   // xy
      {n.xxxz, n.yyxz, n.zzzx, n.xxyz, n.xxzz, n.zzxy},   // xz
      {n.xxyz, n.yyyz, n.zzzy, n.yyxz, n.zzxy, n.yyzz}};  // yz
  const double c[6] = {1, 1, 1, 2, 2, 2};
  Eigen::Matrix<double, 6, 6> K;
  for (int r = 0; r < 6; ++r)
    for (int s = 0; s < 6; ++s) K(r, s) = c[r] * c[s] * N[r][s];
  Eigen::Matrix<double, 6, 1> rhs;
  rhs << 1, 1, 1, 0, 0, 0;
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(K);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, 6, 1> u = llt.solve(rhs);
  // A positive definite: its leading principal minors are positive.
  const double m1 = u(0), m2 = u(0) * u(1) - u(3) * u(3);
  const double m3 = u(0) * (u(1) * u(2) - u(5) * u(5)) - u(3) * (u(3) * u(2) - u(5) * u(4)) +
                    u(4) * (u(3) * u(5) - u(1) * u(4));
  if (!(m1 > 0.0 && m2 > 0.0 && m3 > 0.0)) return false;
  for (int k = 0; k < 6; ++k) a[k] = u(k);
  return true;
}

}  // namespace sphfdem
