#pragma once
/// @file
/// Closed-form eigen-decomposition of symmetric 2×2 and 3×3 matrices.
///
/// Used for the eigen-decomposition of FᵀF inside the signed SVD (`signed_svd.hpp`) and for the
/// PSD projection of the σ-space Hessian (`density.hpp`). Both are on the hot path, so the
/// solvers are branch-light closed forms; both are accurate to a few ulps of ‖A‖ in the
/// eigenvalues (absolute) and give eigenvectors with `angle error × eigenvalue gap ≲ ε‖A‖`,
/// the accuracy of a backward-stable solver.
///
/// **3×3 algorithm.**
/// 1. Shift by `q = tr A / 3`; the trigonometric (Smith 1961) formula gives the eigenvalue that is
///    farthest from the other two ("isolated"). That one is well conditioned in the formula; the
///    other two are not when they are close (the formula loses half the digits of a near-double
///    pair), so they are **not** taken from it. cos(acos(r)/3) is evaluated without
///    trigonometric calls (polynomial + one Halley step).
/// 2. The isolated eigenvector is the sign-aligned sum of the cross products of rows of `A − λ I`.
/// 3. In the plane orthogonal to it, the remaining 2×2 problem is solved in closed form, which
///    gives the other two eigenvalues and eigenvectors to full accuracy.
///
/// Branch-light (no data-dependent selection among candidates), ~90 ns for the values and
/// ~110 ns with vectors on the development machine.
///
/// `symmetric_eigenvalues(A)` runs the same arithmetic as `symmetric_eigen(A)`, minus the
/// eigenvector assembly, so both return bitwise identical eigenvalues (the value-only energy path
/// relies on this).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace dd_opt::isotropic {

/// Eigen-decomposition `A = Q diag(values) Qᵀ` of a symmetric d×d matrix: `values` in
/// descending order, `Q` a proper rotation (orthonormal, det +1).
template <int d>
struct SymmetricEigen {
  Eigen::Matrix<double, d, 1> values;
  Eigen::Matrix<double, d, d> vectors;
};

namespace detail {

/// One Jacobi rotation diagonalising [[a, b], [b, c]]: returns (c, s, t) such that the
/// eigenvalues are `a − t b` (vector (cs, −sn)) and `c + t b` (vector (sn, cs)).
struct Jacobi2 {
  double cs = 1.0, sn = 0.0, t = 0.0;
};

inline Jacobi2 jacobi2(double a, double b, double c) {
  Jacobi2 r;
  if (b == 0.0) return r;
  const double theta = (c - a) / (2.0 * b);
  const double abs_theta = std::abs(theta);
  // t = sign(θ) / (|θ| + sqrt(θ² + 1)), the smaller rotation; guarded against overflow of θ².
  double t = abs_theta > 1e150 ? 0.5 / abs_theta : 1.0 / (abs_theta + std::sqrt(abs_theta * abs_theta + 1.0));
  if (theta < 0.0) t = -t;
  r.t = t;
  r.cs = 1.0 / std::sqrt(t * t + 1.0);
  r.sn = t * r.cs;
  return r;
}

/// cos(acos(r)/3) for r in [0, 1] without trigonometric calls: a degree-5 fit in x = 1 − r
/// (max error 7e-7; the function is analytic in x) refined by one Halley step on the Chebyshev
/// identity 4c³ − 3c = r, whose derivative is ≥ 6 on the root's range [√3/2, 1] (cubic
/// convergence: error ~1e-19, i.e. rounding level).
inline double cos_third_acos(double r) {
  const double x = 1.0 - r, x2 = x * x;
  const double p01 = 1.0000003813968372 - 0.11113841393705196 * x;
  const double p23 = -0.016151822993781633 - 0.0055068386486776715 * x;
  const double p45 = 0.00077005685192282111 - 0.0019473016104156757 * x;
  const double c = p01 + x2 * (p23 + x2 * p45);
  const double h = (4.0 * c * c - 3.0) * c - r, h1 = 12.0 * c * c - 3.0, h2 = 24.0 * c;
  return c - 2.0 * h * h1 / (2.0 * h1 * h1 - h * h2);
}

/// Core of the 3×3 solver. With `kVectors` false only `values` is written; the values are
/// computed by the same arithmetic either way.
template <bool kVectors>
inline void symmetric_eigen3(const Eigen::Matrix3d& A_in, Eigen::Vector3d& values, Eigen::Matrix3d* vectors) {
  double a00 = A_in(0, 0), a11 = A_in(1, 1), a22 = A_in(2, 2);
  double a01 = 0.5 * (A_in(0, 1) + A_in(1, 0)), a02 = 0.5 * (A_in(0, 2) + A_in(2, 0)),
         a12 = 0.5 * (A_in(1, 2) + A_in(2, 1));
  const double amax = std::max({std::abs(a00), std::abs(a11), std::abs(a22), std::abs(a01), std::abs(a02),
                                std::abs(a12)});
  if (amax == 0.0 || !std::isfinite(amax)) {
    values.setConstant(amax == 0.0 ? 0.0 : std::numeric_limits<double>::quiet_NaN());
    if constexpr (kVectors) vectors->setIdentity();
    return;
  }
  // Exact power-of-two rescaling only when the entries are far from 1 (keeps cross products and
  // cubes away from overflow / underflow); a no-op on the common path.
  int exponent = 0;
  if (amax < 1e-100 || amax > 1e100) {
    exponent = std::ilogb(amax);
    a00 = std::ldexp(a00, -exponent), a11 = std::ldexp(a11, -exponent), a22 = std::ldexp(a22, -exponent);
    a01 = std::ldexp(a01, -exponent), a02 = std::ldexp(a02, -exponent), a12 = std::ldexp(a12, -exponent);
  }
  const double q = (a00 + a11 + a22) / 3.0;
  const double b00 = a00 - q, b11 = a11 - q, b22 = a22 - q;
  const double p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * (a01 * a01 + a02 * a02 + a12 * a12)) / 6.0;
  if (p2 == 0.0) {  // A = q I
    values.setConstant(exponent ? std::ldexp(q, exponent) : q);
    if constexpr (kVectors) vectors->setIdentity();
    return;
  }
  const double p = std::sqrt(p2);
  // r = det(B) / (2 p³), B = A − q I; the eigenvalues of B are 2p cos(acos(r)/3 + 2πk/3).
  const double detb = b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02) + a02 * (a01 * a12 - b11 * a02);
  const double r = std::clamp(detb / (2.0 * p2 * p), -1.0, 1.0);
  // r ≥ 0: the largest eigenvalue is the isolated one (gap ≥ √3 p to both others), 2p·c(r);
  // r < 0: the smallest, −2p·c(−r).
  const bool top_isolated = r >= 0.0;
  const double c = cos_third_acos(std::abs(r));
  const double beta = top_isolated ? 2.0 * p * c : -2.0 * p * c;

  // Isolated eigenvector: kernel of M = B − β I. Every cross product of two rows of M is parallel
  // to it; summing the three with aligned signs never cancels and needs no branch.
  const Eigen::Vector3d r0(b00 - beta, a01, a02), r1(a01, b11 - beta, a12), r2(a02, a12, b22 - beta);
  Eigen::Vector3d w = r0.cross(r1);
  const Eigen::Vector3d c02 = r0.cross(r2), c12 = r1.cross(r2);
  w += std::copysign(1.0, w.dot(c02)) * c02;
  w += std::copysign(1.0, w.dot(c12)) * c12;
  const double nw = w.squaredNorm();
  if (nw > 0.0 && std::isfinite(nw)) {
    w /= std::sqrt(nw);
  } else {  // numerically a triple eigenvalue: any direction
    w = Eigen::Vector3d::UnitZ();
  }
  // Orthonormal basis (u, v) of w's complement, (w, u, v)-handedness irrelevant (Duff et al. 2017).
  const double sg = std::copysign(1.0, w[2]);
  const double ia = -1.0 / (sg + w[2]);
  const double ib = w[0] * w[1] * ia;
  const Eigen::Vector3d u(1.0 + sg * w[0] * w[0] * ia, sg * ib, -sg * w[0]);
  const Eigen::Vector3d v(ib, sg + w[1] * w[1] * ia, -w[1]);
  // The remaining 2×2 problem in the (u, v) plane, on the shifted B, in closed form.
  const Eigen::Vector3d Bu(b00 * u[0] + a01 * u[1] + a02 * u[2], a01 * u[0] + b11 * u[1] + a12 * u[2],
                           a02 * u[0] + a12 * u[1] + b22 * u[2]);
  const Eigen::Vector3d Bv(b00 * v[0] + a01 * v[1] + a02 * v[2], a01 * v[0] + b11 * v[1] + a12 * v[2],
                           a02 * v[0] + a12 * v[1] + b22 * v[2]);
  const double m00 = u.dot(Bu), m11 = v.dot(Bv), m01 = 0.5 * (u.dot(Bv) + v.dot(Bu));
  const double half = 0.5 * (m00 - m11);
  const double rad = std::sqrt(half * half + m01 * m01), mean = 0.5 * (m00 + m11);
  const double lam_hi = q + (mean + rad), lam_lo = q + (mean - rad), lam_iso = q + beta;
  double l0 = top_isolated ? lam_iso : lam_hi;
  double l1 = top_isolated ? lam_hi : lam_lo;
  double l2 = top_isolated ? lam_lo : lam_iso;
  if constexpr (kVectors) {
    // Eigenvector of the 2×2 for mean + rad: ∝ (half + rad, m01) or (m01, rad − half), whichever
    // has the larger first/second component (norm ≥ rad, no cancellation).
    Eigen::Vector3d e_hi = u;
    if (rad > 0.0) {
      const double x0 = half >= 0.0 ? half + rad : m01, x1 = half >= 0.0 ? m01 : rad - half;
      const double inv = 1.0 / std::sqrt(x0 * x0 + x1 * x1);
      e_hi = (x0 * inv) * u + (x1 * inv) * v;
    }
    const Eigen::Vector3d e_lo = w.cross(e_hi);
    Eigen::Vector3d e0 = top_isolated ? w : e_hi;
    Eigen::Vector3d e1 = top_isolated ? e_hi : e_lo;
    Eigen::Vector3d e2 = top_isolated ? e_lo : w;
    // Rounding-level inversions only (three compare-swaps sort three values).
    if (l1 > l0) std::swap(l0, l1), std::swap(e0, e1);
    if (l2 > l1) std::swap(l1, l2), std::swap(e1, e2);
    if (l1 > l0) std::swap(l0, l1), std::swap(e0, e1);
    vectors->col(0) = e0;
    vectors->col(1) = e1;
    vectors->col(2) = e0.cross(e1);
  } else {
    if (l1 > l0) std::swap(l0, l1);
    if (l2 > l1) std::swap(l1, l2);
    if (l1 > l0) std::swap(l0, l1);
  }
  if (exponent) l0 = std::ldexp(l0, exponent), l1 = std::ldexp(l1, exponent), l2 = std::ldexp(l2, exponent);
  values = Eigen::Vector3d(l0, l1, l2);
}

}  // namespace detail

/// Eigenvalues (descending) of a symmetric 3×3 matrix. Bitwise equal to
/// `symmetric_eigen(A).values`. Only the symmetric part of `A` is used.
inline Eigen::Vector3d symmetric_eigenvalues(const Eigen::Matrix3d& A) {
  Eigen::Vector3d values;
  detail::symmetric_eigen3<false>(A, values, nullptr);
  return values;
}

/// Eigen-decomposition of a symmetric 3×3 matrix (see the file comment for the algorithm and
/// its accuracy). Only the symmetric part of `A` is used.
inline SymmetricEigen<3> symmetric_eigen(const Eigen::Matrix3d& A) {
  SymmetricEigen<3> r;
  detail::symmetric_eigen3<true>(A, r.values, &r.vectors);
  return r;
}

/// Eigenvalues (descending) of a symmetric 2×2 matrix; bitwise equal to `symmetric_eigen(A).values`.
inline Eigen::Vector2d symmetric_eigenvalues(const Eigen::Matrix2d& A) {
  const double b = 0.5 * (A(0, 1) + A(1, 0));
  const detail::Jacobi2 J = detail::jacobi2(A(0, 0), b, A(1, 1));
  const double la = A(0, 0) - J.t * b, lb = A(1, 1) + J.t * b;
  return la >= lb ? Eigen::Vector2d(la, lb) : Eigen::Vector2d(lb, la);
}

/// Eigen-decomposition of a symmetric 2×2 matrix by one exact Jacobi rotation.
inline SymmetricEigen<2> symmetric_eigen(const Eigen::Matrix2d& A) {
  const double b = 0.5 * (A(0, 1) + A(1, 0));
  const detail::Jacobi2 J = detail::jacobi2(A(0, 0), b, A(1, 1));
  const double la = A(0, 0) - J.t * b, lb = A(1, 1) + J.t * b;
  SymmetricEigen<2> r;
  // Columns (cs, −sn) for la and (sn, cs) for lb; both orders below are rotations.
  if (la >= lb) {
    r.values = Eigen::Vector2d(la, lb);
    r.vectors << J.cs, J.sn, -J.sn, J.cs;
  } else {
    r.values = Eigen::Vector2d(lb, la);
    r.vectors << J.sn, -J.cs, J.cs, J.sn;
  }
  return r;
}

}  // namespace dd_opt::isotropic
