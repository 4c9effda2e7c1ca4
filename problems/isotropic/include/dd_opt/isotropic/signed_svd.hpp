#pragma once
/// @file
/// Signed ("rotation-variant") SVD of 2×2 and 3×3 matrices.
///
///     F = U diag(σ) Vᵀ,   U, V ∈ SO(d),   σ₀ ≥ σ₁ ≥ … ≥ |σ_{d−1}|,   sign(σ_{d−1}) = sign(det F)
///
/// (the ordering holds up to rounding when singular values are repeated). This is the hot path
/// of every isotropic energy, so both sizes use closed forms:
///
/// * **2×2**: F = α-part (scaled rotation) + β-part (scaled reflection); σ₀ = ‖α‖ + ‖β‖,
///   σ₁ = det F / σ₀ (no cancellation), U and V are the rotations by ½(∠β ± ∠α), computed with
///   half-angle formulas on unit complex numbers (no trigonometric calls). Exact for every F
///   (zero, rank one, repeated, inverted).
/// * **3×3**: eigen-decomposition of C = FᵀF (`symmetric_eigen.hpp`); σ₀ = √λ₀, σ₁ = √λ₁,
///   σ₂ = det F / (σ₀σ₁) (accurate to ~ε σ₀ even for tiny σ₂, and carrying the sign);
///   U = QR of F V (Gram–Schmidt for u₁, u₂ = u₀ × u₁). Accurate to ~ε σ₀²/σ₁, so when
///   σ₁ < 1e-2 σ₀ (F close to rank one) or C is out of range, it falls back to Eigen's
///   `JacobiSVD` with the signs fixed up. Reconstruction error ‖UΣVᵀ − F‖ ≲ 1e-13 ‖F‖.
///
/// `signed_singular_values(F)` returns bitwise the same σ as `signed_svd(F).sigma`, without
/// forming U and V (the value-only energy path).

#include "dd_opt/isotropic/symmetric_eigen.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>

namespace dd_opt::isotropic {

/// The result of a signed SVD: `F = U diag(sigma) Vᵀ` with U, V proper rotations.
template <int d>
struct SignedSvd {
  Eigen::Matrix<double, d, d> U;
  Eigen::Matrix<double, d, d> V;
  Eigen::Matrix<double, d, 1> sigma;
};

namespace detail {

/// Relative size of σ₁ below which the 3×3 closed form hands over to JacobiSVD.
inline constexpr double kSvd3RankOneThreshold = 1e-2;

/// Signed SVD by Eigen's JacobiSVD: U, V made proper rotations by flipping their last columns,
/// and σ's last entry accordingly.
template <int d>
inline SignedSvd<d> signed_svd_jacobi(const Eigen::Matrix<double, d, d>& F) {
  Eigen::JacobiSVD<Eigen::Matrix<double, d, d>> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  SignedSvd<d> r{svd.matrixU(), svd.matrixV(), svd.singularValues()};
  if (r.U.determinant() < 0.0) r.U.col(d - 1) *= -1.0, r.sigma[d - 1] *= -1.0;
  if (r.V.determinant() < 0.0) r.V.col(d - 1) *= -1.0, r.sigma[d - 1] *= -1.0;
  return r;
}

inline double det3(const Eigen::Matrix3d& F) {
  return F(0, 0) * (F(1, 1) * F(2, 2) - F(1, 2) * F(2, 1)) - F(0, 1) * (F(1, 0) * F(2, 2) - F(1, 2) * F(2, 0)) +
         F(0, 2) * (F(1, 0) * F(2, 1) - F(1, 1) * F(2, 0));
}

/// C = FᵀF (symmetric, six products of columns).
inline Eigen::Matrix3d gram3(const Eigen::Matrix3d& F) {
  Eigen::Matrix3d C;
  C(0, 0) = F.col(0).squaredNorm();
  C(1, 1) = F.col(1).squaredNorm();
  C(2, 2) = F.col(2).squaredNorm();
  C(0, 1) = C(1, 0) = F.col(0).dot(F.col(1));
  C(0, 2) = C(2, 0) = F.col(0).dot(F.col(2));
  C(1, 2) = C(2, 1) = F.col(1).dot(F.col(2));
  return C;
}

/// Whether the closed form applies to eigenvalues `lam` of FᵀF (else: JacobiSVD).
inline bool svd3_closed_form_ok(const Eigen::Vector3d& lam) {
  return lam[0] > 1e-200 && lam[0] < 1e200 && lam[1] >= kSvd3RankOneThreshold * kSvd3RankOneThreshold * lam[0];
}

/// 2×2 closed form; with `kVectors` false only `sigma` is written.
template <bool kVectors>
inline void signed_svd2(const Eigen::Matrix2d& F_in, Eigen::Vector2d& sigma, Eigen::Matrix2d* U, Eigen::Matrix2d* V) {
  // Exact power-of-two rescaling only for entries far from 1 (avoids under/overflow of squares).
  const double fmax = F_in.cwiseAbs().maxCoeff();
  int exponent = 0;
  Eigen::Matrix2d F = F_in;
  if ((fmax < 1e-100 || fmax > 1e100) && fmax > 0.0 && std::isfinite(fmax)) {
    exponent = std::ilogb(fmax);
    for (int i = 0; i < 4; ++i) F(i) = std::ldexp(F(i), -exponent);
  }
  // F = α-part + β-part: ‖α‖ rot(∠α) + ‖β‖ refl(∠β).
  const double a0 = 0.5 * (F(0, 0) + F(1, 1)), a1 = 0.5 * (F(1, 0) - F(0, 1));
  const double b0 = 0.5 * (F(0, 0) - F(1, 1)), b1 = 0.5 * (F(1, 0) + F(0, 1));
  const double ra = std::sqrt(a0 * a0 + a1 * a1), rb = std::sqrt(b0 * b0 + b1 * b1);
  const double s0 = ra + rb;
  const double det = F(0, 0) * F(1, 1) - F(0, 1) * F(1, 0);
  sigma = Eigen::Vector2d(s0, s0 > 0.0 ? det / s0 : 0.0);
  if (exponent) sigma = Eigen::Vector2d(std::ldexp(sigma[0], exponent), std::ldexp(sigma[1], exponent));
  if constexpr (kVectors) {
    // Unit complex numbers e^{i∠α}, e^{i∠β} (any unit number when the part vanishes).
    double za0 = 1.0, za1 = 0.0, zb0 = 1.0, zb1 = 0.0;
    if (ra > 0.0) za0 = a0 / ra, za1 = a1 / ra;
    if (rb > 0.0) zb0 = b0 / rb, zb1 = b1 / rb;
    // z = e^{i(∠α+∠β)}; h = a square root of z = e^{iφ_U}; then e^{iφ_V} = h · conj(e^{i∠α}).
    // (Either square root works: it flips the signs of both U and V.)
    const double x = za0 * zb0 - za1 * zb1, y = za0 * zb1 + za1 * zb0;
    double h0, h1;
    if (x >= 0.0) {
      h0 = 1.0 + x, h1 = y;
    } else {
      h0 = y, h1 = 1.0 - x;
    }
    const double hn = 1.0 / std::sqrt(h0 * h0 + h1 * h1);
    h0 *= hn, h1 *= hn;
    const double v0 = h0 * za0 + h1 * za1, v1 = h1 * za0 - h0 * za1;
    *U << h0, -h1, h1, h0;
    *V << v0, -v1, v1, v0;
  }
}

}  // namespace detail

/// Signed singular values of a 2×2 matrix (bitwise equal to `signed_svd(F).sigma`).
inline Eigen::Vector2d signed_singular_values(const Eigen::Matrix2d& F) {
  Eigen::Vector2d sigma;
  detail::signed_svd2<false>(F, sigma, nullptr, nullptr);
  return sigma;
}

/// Signed SVD of a 2×2 matrix (closed form; see the file comment).
inline SignedSvd<2> signed_svd(const Eigen::Matrix2d& F) {
  if (!F.allFinite()) return detail::signed_svd_jacobi<2>(F);
  SignedSvd<2> r;
  detail::signed_svd2<true>(F, r.sigma, &r.U, &r.V);
  return r;
}

/// Signed singular values of a 3×3 matrix (bitwise equal to `signed_svd(F).sigma`).
inline Eigen::Vector3d signed_singular_values(const Eigen::Matrix3d& F) {
  const Eigen::Vector3d lam = symmetric_eigenvalues(detail::gram3(F));
  if (!detail::svd3_closed_form_ok(lam)) return detail::signed_svd_jacobi<3>(F).sigma;
  const double s0 = std::sqrt(lam[0]), s1 = std::sqrt(lam[1]);
  return Eigen::Vector3d(s0, s1, detail::det3(F) / (s0 * s1));
}

/// Signed SVD of a 3×3 matrix (closed form with a JacobiSVD fallback; see the file comment).
inline SignedSvd<3> signed_svd(const Eigen::Matrix3d& F) {
  const SymmetricEigen<3> eig = symmetric_eigen(detail::gram3(F));
  const Eigen::Vector3d& lam = eig.values;
  if (!detail::svd3_closed_form_ok(lam)) return detail::signed_svd_jacobi<3>(F);
  SignedSvd<3> r;
  const double s0 = std::sqrt(lam[0]), s1 = std::sqrt(lam[1]);
  r.sigma = Eigen::Vector3d(s0, s1, detail::det3(F) / (s0 * s1));
  r.V = eig.vectors;  // a rotation
  const Eigen::Vector3d f0 = F * r.V.col(0), f1 = F * r.V.col(1);
  const Eigen::Vector3d u0 = f0 / f0.norm();
  Eigen::Vector3d u1 = f1 - u0.dot(f1) * u0;
  u1 /= u1.norm();
  r.U.col(0) = u0;
  r.U.col(1) = u1;
  r.U.col(2) = u0.cross(u1);
  return r;
}

}  // namespace dd_opt::isotropic
