#pragma once
/// @file
/// The isotropic-model concept: an energy density Ψ(F) = ψ̂(σ) of the signed singular values
/// σ of the deformation gradient F, with its σ-space derivatives.
///
/// A model for dimension d (2 or 3) is a small struct with:
///
/// | member | meaning |
/// |---|---|
/// | `static constexpr bool kNeedsPositiveDeterminant` | Ψ = +∞ for det F ≤ 0 (barrier energies); `psi` etc. are then only called with all σ > 0 |
/// | `double psi(const Vec<d>& s) const` | ψ̂(σ) |
/// | `Vec<d> dpsi(const Vec<d>& s) const` | ψ_i = ∂ψ̂/∂σ_i |
/// | `Mat<d> d2psi(const Vec<d>& s) const` | ψ_ij = ∂²ψ̂/∂σ_i∂σ_j (symmetric) |
/// | `double flip_eigenvalue(int i, int j, const Vec<d>& s) const` | (ψ_i − ψ_j)/(σ_i − σ_j), in a closed form that stays accurate (and finite) as σ_i → σ_j |
/// | `double twist_eigenvalue(int i, int j, const Vec<d>& s) const` | (ψ_i + ψ_j)/(σ_i + σ_j), closed form where one exists, otherwise with DOT's guard (`guarded_sum`) |
///
/// **Naming.** Following Smith, de Goes & Kim 2019, the *flip* mode is the symmetric
/// off-diagonal one, `U (e_i e_jᵀ + e_j e_iᵀ) Vᵀ / √2`, whose eigenvalue of ∂²Ψ/∂F² is the
/// **difference** quotient; the *twist* mode is the antisymmetric one,
/// `U (e_i e_jᵀ − e_j e_iᵀ) Vᵀ / √2` (an infinitesimal rotation at F = I), whose eigenvalue is the
/// **sum** quotient. (DOT's code calls the difference quotient the "left coefficient" ×2 and the
/// sum quotient 2r, r = (ψ_i + ψ_j) / (2(σ_i + σ_j)).)
///
/// The signed SVD orders σ₀ ≥ σ₁ ≥ … ≥ |σ_{d−1}| with only the last one possibly negative, so
/// σ_i + σ_j ≥ 0 for every pair, and it is small only near an inverted, collapsing pair.

#include <Eigen/Core>

#include <array>
#include <concepts>
#include <utility>

namespace dd_opt::isotropic {

template <int d>
using Vec = Eigen::Matrix<double, d, 1>;
template <int d>
using Mat = Eigen::Matrix<double, d, d>;

/// Number of unordered index pairs (i < j): one twist and one flip mode each.
template <int d>
inline constexpr int kNumPairs = d * (d - 1) / 2;

/// The pairs (i, j), i < j, in the order used throughout: (0,1) in 2D; (0,1), (0,2), (1,2) in 3D.
template <int d>
inline constexpr std::array<std::pair<int, int>, kNumPairs<d>> kPairs = [] {
  std::array<std::pair<int, int>, kNumPairs<d>> p{};
  int k = 0;
  for (int i = 0; i < d; ++i)
    for (int j = i + 1; j < d; ++j) p[k++] = {i, j};
  return p;
}();

/// DOT's guard for sum quotients: σ_i + σ_j is replaced by 1e-6 when it is
/// below 1e-6, so the (clamped) twist eigenvalue stays finite for an inverted, collapsing pair.
inline constexpr double kSumQuotientGuard = 1e-6;
inline double guarded_sum(double sigma_sum) { return sigma_sum < kSumQuotientGuard ? kSumQuotientGuard : sigma_sum; }

namespace detail {
/// Π_{j≠i} σ_j.
template <int d>
inline double product_except(const Vec<d>& s, int i) {
  if constexpr (d == 2) {
    return s[1 - i];
  } else {
    return s[(i + 1) % 3] * s[(i + 2) % 3];
  }
}
/// For a pair (i, j): σ_k, the remaining value in 3D; 1 in 2D.
template <int d>
inline double remaining(const Vec<d>& s, int i, int j) {
  if constexpr (d == 2) {
    (void)s, (void)i, (void)j;
    return 1.0;
  } else {
    return s[3 - i - j];
  }
}
}  // namespace detail

/// A model of an isotropic energy density in dimension d (see the file comment).
template <class M, int d>
concept IsotropicModel = (d == 2 || d == 3) && requires(const M& m, const Vec<d>& s, int i) {
  { M::kNeedsPositiveDeterminant } -> std::convertible_to<bool>;
  { m.psi(s) } -> std::convertible_to<double>;
  { m.dpsi(s) } -> std::convertible_to<Vec<d>>;
  { m.d2psi(s) } -> std::convertible_to<Mat<d>>;
  { m.flip_eigenvalue(i, i, s) } -> std::convertible_to<double>;
  { m.twist_eigenvalue(i, i, s) } -> std::convertible_to<double>;
};

}  // namespace dd_opt::isotropic
