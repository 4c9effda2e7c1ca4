#pragma once
/// @file
/// Hyperelastic models: Fixed Corotational and Stable Neo-Hookean for elastodynamics (in the
/// forms of the original DOT code), the barrier neo-Hookean for deformation, and the Lamé
/// parameters from Young's modulus and Poisson ratio.
///
/// FCR and SNH are finite for inverted elements (`kNeedsPositiveDeterminant = false`), are
/// written for the signed singular values, and provide their formulas for d = 2 and 3.
/// Notation: J = Π σ_i = det F; for a pair (i, j), σ_k is the remaining value in 3D and 1 in 2D.

#include "dd_opt/isotropic/model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dd_opt::isotropic {

/// Lamé parameters (μ, λ).
struct LameParameters {
  double mu = 0.0;
  double lambda = 0.0;
};

/// μ = E / (2(1+ν)), λ = Eν / ((1+ν)(1−2ν)).
/// @throws std::invalid_argument unless E > 0 and −1 < ν < 0.5 (both finite).
inline LameParameters lame_from_young_poisson(double youngs_modulus, double poisson_ratio) {
  if (!(youngs_modulus > 0.0) || !std::isfinite(youngs_modulus))
    throw std::invalid_argument("lame_from_young_poisson: Young's modulus E must be finite and > 0, got " +
                                std::to_string(youngs_modulus));
  if (!(poisson_ratio > -1.0 && poisson_ratio < 0.5))
    throw std::invalid_argument("lame_from_young_poisson: Poisson ratio nu must lie in (-1, 0.5), got " +
                                std::to_string(poisson_ratio));
  const double E = youngs_modulus, nu = poisson_ratio;
  return {E / (2.0 * (1.0 + nu)), E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))};
}

namespace detail {
/// The volumetric term (λ/2)(J − α)² of FCR (α = 1) and SNH in σ-space. Its gradient:
/// λ(J − α) Π_{k≠i} σ_k.
template <int d>
Vec<d> volumetric_dpsi(const Vec<d>& s, double lambda, double alpha) {
  const double J = s.prod();
  Vec<d> g;
  for (int i = 0; i < d; ++i) g[i] = lambda * (J - alpha) * product_except<d>(s, i);
  return g;
}
/// Its Hessian, λ (Π_{k≠i} σ_k)² on the diagonal and λ σ_k (2J − α) off it, with `diagonal`
/// (the other term's, diagonal in σ for both models) added to the diagonal first.
template <int d>
Mat<d> volumetric_d2psi_plus(const Vec<d>& s, double lambda, double alpha, double diagonal) {
  const double J = s.prod();
  Mat<d> H;
  for (int i = 0; i < d; ++i) {
    const double pi = product_except<d>(s, i);
    H(i, i) = diagonal + lambda * pi * pi;
  }
  for (const auto& [i, j] : kPairs<d>) H(i, j) = H(j, i) = lambda * remaining<d>(s, i, j) * (2.0 * J - alpha);
  return H;
}
}  // namespace detail

/// Fixed Corotational (Stomakhin et al. 2012), as in the original DOT code:
///
///     Ψ = μ Σ (σ_i − 1)² + (λ/2)(J − 1)²,    P = 2μ(F − R) + λ(J − 1) cof F.
///
/// Rest (F = I) is stress free with Ψ = 0; the rest tangent is linear elasticity's with (μ, λ).
struct FixedCorotational {
  static constexpr bool kNeedsPositiveDeterminant = false;
  double mu = 0.0;
  double lambda = 0.0;

  template <int d>
  double psi(const Vec<d>& s) const {
    const double J = s.prod();
    return mu * (s.array() - 1.0).square().sum() + 0.5 * lambda * (J - 1.0) * (J - 1.0);
  }
  template <int d>
  Vec<d> dpsi(const Vec<d>& s) const {
    Vec<d> g = detail::volumetric_dpsi<d>(s, lambda, 1.0);
    for (int i = 0; i < d; ++i) g[i] = 2.0 * mu * (s[i] - 1.0) + g[i];
    return g;
  }
  template <int d>
  Mat<d> d2psi(const Vec<d>& s) const {
    return detail::volumetric_d2psi_plus<d>(s, lambda, 1.0, 2.0 * mu);
  }
  /// 2μ − λ(J − 1)σ_k.
  template <int d>
  double flip_eigenvalue(int i, int j, const Vec<d>& s) const {
    return 2.0 * mu - lambda * (s.prod() - 1.0) * detail::remaining<d>(s, i, j);
  }
  /// 2μ + λ(J − 1)σ_k − 4μ / (σ_i + σ_j), the last denominator guarded (`guarded_sum`).
  template <int d>
  double twist_eigenvalue(int i, int j, const Vec<d>& s) const {
    return 2.0 * mu + lambda * (s.prod() - 1.0) * detail::remaining<d>(s, i, j) - 4.0 * mu / guarded_sum(s[i] + s[j]);
  }
};

/// How `StableNeoHookean::from_lame` maps the given Lamé parameters to the model's.
enum class SnhParametrization {
  /// Smith et al. 2018's re-parametrisation: the model's linearised Lamé parameters at rest equal
  /// the given (μ, λ). For this variant (no log term) that is λ_snh = λ + μ.
  kSmith,
  /// (μ, λ) used as given, like the original DOT code (linearised first Lamé constant λ − μ).
  kOriginal,
};

/// Stable Neo-Hookean (Smith et al. 2018), the variant without the log term that DOT compiles,
/// with α = 1 + μ/λ:
///
///     Ψ = ½ [ μ (Σ σ_i² − d) + λ (J − α)² ],    P = μ F + λ (J − α) cof F.
///
/// Rest is stress free but Ψ(I) = μ²/(2λ) (a constant offset, kept as in DOT). With the members
/// (μ, λ) taken literally, the linearised Lamé parameters at rest are (μ, λ − μ); use
/// `from_lame(μ, λ)` to get a model whose rest tangent is linear elasticity's with (μ, λ).
struct StableNeoHookean {
  static constexpr bool kNeedsPositiveDeterminant = false;
  double mu = 0.0;
  double lambda = 1.0;  ///< the λ in the formula above (λ_snh)
  double alpha = 1.0;   ///< 1 + μ/λ

  StableNeoHookean() = default;
  /// @throws std::invalid_argument unless μ ≥ 0 and λ > 0 are finite.
  StableNeoHookean(double mu_, double lambda_) : mu(mu_), lambda(lambda_), alpha(1.0 + mu_ / lambda_) {
    if (!(mu_ >= 0.0) || !std::isfinite(mu_) || !(lambda_ > 0.0) || !std::isfinite(lambda_))
      throw std::invalid_argument("StableNeoHookean: need finite mu >= 0 and lambda > 0, got mu = " +
                                  std::to_string(mu_) + ", lambda = " + std::to_string(lambda_));
  }
  /// The model for Lamé parameters (μ, λ) under the chosen parametrisation (default: Smith's,
  /// λ_snh = λ + μ, α = 1 + μ/λ_snh).
  static StableNeoHookean from_lame(double mu, double lambda, SnhParametrization p = SnhParametrization::kSmith) {
    return p == SnhParametrization::kSmith ? StableNeoHookean(mu, lambda + mu) : StableNeoHookean(mu, lambda);
  }
  static StableNeoHookean from_lame(const LameParameters& l, SnhParametrization p = SnhParametrization::kSmith) {
    return from_lame(l.mu, l.lambda, p);
  }

  template <int d>
  double psi(const Vec<d>& s) const {
    const double J = s.prod();
    return 0.5 * (mu * (s.squaredNorm() - d) + lambda * (J - alpha) * (J - alpha));
  }
  template <int d>
  Vec<d> dpsi(const Vec<d>& s) const {
    Vec<d> g = detail::volumetric_dpsi<d>(s, lambda, alpha);
    for (int i = 0; i < d; ++i) g[i] = mu * s[i] + g[i];
    return g;
  }
  template <int d>
  Mat<d> d2psi(const Vec<d>& s) const {
    return detail::volumetric_d2psi_plus<d>(s, lambda, alpha, mu);
  }
  /// μ − λ(J − α)σ_k.
  template <int d>
  double flip_eigenvalue(int i, int j, const Vec<d>& s) const {
    return mu - lambda * (s.prod() - alpha) * detail::remaining<d>(s, i, j);
  }
  /// μ + λ(J − α)σ_k (exact: no singularity, no guard needed).
  template <int d>
  double twist_eigenvalue(int i, int j, const Vec<d>& s) const {
    return mu + lambda * (s.prod() - alpha) * detail::remaining<d>(s, i, j);
  }
};

/// Compressible neo-Hookean with the logarithmic barrier (Bonet & Wood), a barrier model
/// (`kNeedsPositiveDeterminant = true`) for problems that must stay injective, e.g. 2D/3D
/// deformation under the non-inverting line search:
///
///     Ψ = (μ/2)(Σ σ_i² − d) − μ ln J + (λ/2)(ln J)²,    P = μ(F − F⁻ᵀ) + λ ln J F⁻ᵀ.
///
/// Ψ(I) = 0, rest is stress free, and the rest tangent is linear elasticity's with (μ, λ).
/// Ψ → +∞ as J → 0⁺. With Λ = λ ln J − μ:
///   ψ_i = μσ_i + Λ/σ_i,  ψ_ii = μ + (λ − Λ)/σ_i²,  ψ_ij = λ/(σ_iσ_j),
///   flip = μ − Λ/(σ_iσ_j),  twist = μ + Λ/(σ_iσ_j)   (closed forms, no quotients of differences).
struct NeoHookean {
  static constexpr bool kNeedsPositiveDeterminant = true;
  double mu = 1.0;
  double lambda = 1.0;

  NeoHookean() = default;
  /// @throws std::invalid_argument unless μ > 0 and λ ≥ 0 are finite.
  NeoHookean(double mu_, double lambda_) : mu(mu_), lambda(lambda_) {
    if (!(mu_ > 0.0) || !std::isfinite(mu_) || !(lambda_ >= 0.0) || !std::isfinite(lambda_))
      throw std::invalid_argument("NeoHookean: need finite mu > 0 and lambda >= 0, got mu = " + std::to_string(mu_) +
                                  ", lambda = " + std::to_string(lambda_));
  }
  static NeoHookean from_lame(const LameParameters& l) { return NeoHookean(l.mu, l.lambda); }

  template <int d>
  double psi(const Vec<d>& s) const {
    const double lj = std::log(s.prod());
    return 0.5 * mu * (s.squaredNorm() - d) - mu * lj + 0.5 * lambda * lj * lj;
  }
  template <int d>
  Vec<d> dpsi(const Vec<d>& s) const {
    const double L = big_lambda<d>(s);
    return (mu * s.array() + L / s.array()).matrix();
  }
  template <int d>
  Mat<d> d2psi(const Vec<d>& s) const {
    const double L = big_lambda<d>(s);
    Mat<d> H;
    for (int i = 0; i < d; ++i) H(i, i) = mu + (lambda - L) / (s[i] * s[i]);
    for (const auto& [i, j] : kPairs<d>) H(i, j) = H(j, i) = lambda / (s[i] * s[j]);
    return H;
  }
  /// μ − Λ/(σ_iσ_j).
  template <int d>
  double flip_eigenvalue(int i, int j, const Vec<d>& s) const {
    return mu - big_lambda<d>(s) / (s[i] * s[j]);
  }
  /// μ + Λ/(σ_iσ_j).
  template <int d>
  double twist_eigenvalue(int i, int j, const Vec<d>& s) const {
    return mu + big_lambda<d>(s) / (s[i] * s[j]);
  }

 private:
  template <int d>
  double big_lambda(const Vec<d>& s) const {  // Λ = λ ln J − μ
    return lambda * std::log(s.prod()) - mu;
  }
};

}  // namespace dd_opt::isotropic
