#pragma once
/// @file
/// Energy density Ψ(F) of an isotropic model, its first Piola–Kirchhoff stress P = ∂Ψ/∂F, and
/// ∂P/∂F = ∂²Ψ/∂F², exact or PSD-projected, through the signed SVD F = U diag(σ) Vᵀ
/// (the analytic eigensystem of Teran et al. 2005 and Smith, de Goes & Kim 2019).
///
/// **Eigensystem.** In the rotated frame δΣ̂ = Uᵀ δF V, ∂²Ψ/∂F² is block diagonal:
/// * the d×d *scaling* block ∂²ψ̂/∂σ² acting on diag(δΣ̂);
/// * for every pair i < j, a *flip* mode (δΣ̂_ij + δΣ̂_ji)/√2 with eigenvalue
///   `Model::flip_eigenvalue` = (ψ_i − ψ_j)/(σ_i − σ_j), and a *twist* mode
///   (δΣ̂_ij − δΣ̂_ji)/√2 with eigenvalue `Model::twist_eigenvalue` = (ψ_i + ψ_j)/(σ_i + σ_j).
///
/// The PSD projection clamps the scaling block's eigenvalues (symmetric eigen-decomposition; a
/// Sylvester test skips it when the block is already positive definite) and the flip/twist
/// eigenvalues at 0. The change of basis is orthogonal, so this is the exact PSD projection of
/// ∂²Ψ/∂F² (its negative eigenvalues clamped to 0).
///
/// **Conventions.** `vec` is column-major: entry F(a, b) is at index a + d·b of vec(F), and
/// `dPdF(a + d·b, c + d·e) = ∂P_ab/∂F_ce`.
///
/// **Domain.** For models with `kNeedsPositiveDeterminant`, every entry point returns +∞ for
/// det F ≤ 0 and leaves its outputs unwritten.

#include "dd_opt/isotropic/model.hpp"
#include "dd_opt/isotropic/signed_svd.hpp"
#include "dd_opt/isotropic/symmetric_eigen.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

namespace dd_opt::isotropic {

/// Exact ∂²Ψ/∂F², or its PSD projection.
enum class Projection {
  kNone,           ///< exact (possibly indefinite), e.g. for finite-difference checks
  kClampNegative,  ///< negative eigenvalues clamped to 0
  /// SLIM's proxy stiffness (Rabinovich et al. 2017), for models whose ψ̂ is minimal at σ = 1:
  /// the scaling block becomes diag(c_i), c_i = ψ_i/(σ_i − 1) (the slope of ψ' from the rest
  /// value; ψ_ii at σ_i = 1), and every flip and twist mode of pair (i, j) gets (c_i + c_j)/2.
  /// A Newton step with this model moves each σ_i to about 1 in one step (for ψ = σ⁻², the exact
  /// Hessian grows a tiny σ by 4/3 per step), which is what descends fast from a start with
  /// crushed elements. Models whose ψ̂ is not strictly minimal at σ = 1 (∂²ψ̂/∂σ²(1) not
  /// positive definite: MIPS, AMIPS, conformal), and elements where some c_i is not positive,
  /// fall back to kClampNegative.
  kSecant,
  /// SLIM's reweighted proxy exactly: the Hessian of the local-global surrogate
  /// Σₑ wₑ ‖Wₑ(F − R)‖² at F, which as a function of δF is δF : (S δF) with
  /// S = U diag(c) Uᵀ, c as for kSecant. Its pair (i, j) block is diag(c_i, c_j) on the entries
  /// (i, j) and (j, i) of UᵀδFV (kSecant keeps only its mean); it is assembled by
  /// `SimplexEnergy` as (GGᵀ) ⊗ S over the element's nodes, not through σ-space modes, so
  /// `sigma_space_hessian` treats it as kClampNegative. Same fallback as kSecant.
  kSlim,
};

/// The secant stiffnesses c_i = ψ_i/(σ_i − 1) (ψ_ii where σ_i = 1) of kSecant and kSlim, or
/// nullopt where they do not apply: a model not strictly minimal at σ = 1, or some c_i not
/// positive and finite.
template <int d, class Model>
  requires IsotropicModel<Model, d>
std::optional<Vec<d>> secant_stiffness(const Model& model, const Vec<d>& sigma);

/// ∂²Ψ/∂F² in the singular-value frame: the scaling block and one flip and one twist
/// eigenvalue per pair (`kPairs<d>` order).
template <int d>
struct SigmaSpaceHessian {
  Mat<d> scaling;
  std::array<double, kNumPairs<d>> flip{};
  std::array<double, kNumPairs<d>> twist{};
};

namespace detail {

inline double determinant(const Mat<2>& F) { return F(0, 0) * F(1, 1) - F(0, 1) * F(1, 0); }
inline double determinant(const Mat<3>& F) { return det3(F); }

/// Whether a symmetric matrix is positive definite by Sylvester's criterion (leading minors).
inline bool sylvester_positive_definite(const Mat<2>& A) {
  return A(0, 0) > 0.0 && A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0) > 0.0;
}
inline bool sylvester_positive_definite(const Mat<3>& A) {
  return A(0, 0) > 0.0 && A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0) > 0.0 && det3(A) > 0.0;
}

/// The PSD projection of a symmetric d×d matrix (negative eigenvalues clamped to 0).
template <int d>
inline Mat<d> project_psd(const Mat<d>& A) {
  if (sylvester_positive_definite(A)) return A;
  const SymmetricEigen<d> eig = symmetric_eigen(A);
  return eig.vectors * eig.values.cwiseMax(0.0).asDiagonal() * eig.vectors.transpose();
}

}  // namespace detail

template <int d, class Model>
  requires IsotropicModel<Model, d>
std::optional<Vec<d>> secant_stiffness(const Model& model, const Vec<d>& sigma) {
  // Only for a strict minimum at σ = 1 (not, e.g., MIPS's scale-invariant σ₁ = σ₂).
  if (!detail::sylvester_positive_definite(model.d2psi(Vec<d>::Ones().eval()))) return std::nullopt;
  const Vec<d> g = model.dpsi(sigma);
  Vec<d> c;
  for (int i = 0; i < d; ++i) {
    c[i] = std::abs(sigma[i] - 1.0) > 1e-6 ? g[i] / (sigma[i] - 1.0) : model.d2psi(sigma)(i, i);
    if (!(c[i] > 0.0) || !std::isfinite(c[i])) return std::nullopt;
  }
  return c;
}

/// The σ-space Hessian of `model` at signed singular values `sigma`.
template <int d, class Model>
  requires IsotropicModel<Model, d>
SigmaSpaceHessian<d> sigma_space_hessian(const Model& model, const Vec<d>& sigma, Projection projection) {
  SigmaSpaceHessian<d> S;
  const Mat<d> A = model.d2psi(sigma);
  if (projection == Projection::kSecant) {
    if (const std::optional<Vec<d>> c = secant_stiffness<d>(model, sigma)) {
      S.scaling = c->asDiagonal();
      for (int p = 0; p < kNumPairs<d>; ++p) {
        const auto [i, j] = kPairs<d>[p];
        S.flip[p] = S.twist[p] = 0.5 * ((*c)[i] + (*c)[j]);
      }
      return S;
    }
  }
  if (projection == Projection::kSecant || projection == Projection::kSlim) projection = Projection::kClampNegative;
  const Mat<d> As = 0.5 * (A + A.transpose());
  S.scaling = projection == Projection::kClampNegative ? detail::project_psd<d>(As) : As;
  for (int p = 0; p < kNumPairs<d>; ++p) {
    const auto [i, j] = kPairs<d>[p];
    S.flip[p] = model.flip_eigenvalue(i, j, sigma);
    S.twist[p] = model.twist_eigenvalue(i, j, sigma);
    if (projection == Projection::kClampNegative) {
      S.flip[p] = std::max(S.flip[p], 0.0);
      S.twist[p] = std::max(S.twist[p], 0.0);
    }
  }
  return S;
}

/// Assembles `H = scale · Σ_modes λ_m z_m z_mᵀ` for N "nodes" whose F-derivatives are given in
/// the rotated frame: `Hh.col(n) = Vᵀ g_n` where g_n = ∂F/∂x_n applied as `∂F_ab/∂(x_n)_c =
/// δ_ac g_n[b]`. The mode vector of σ-space entry (i, j) is `z_ij[n·d + a] = U(a,i) Hh(j,n)`.
///
/// * N = d, `Hh = Vᵀ` (g_b = e_b): H is ∂²Ψ/∂F² in column-major vec ordering.
/// * N = d, `Hh = Vᵀ D_m⁻ᵀ` (the shape-function gradients of nodes 1…d of a simplex): H is the
///   element Hessian block of those nodes (see `simplex_hessian_from_nodes` for node 0).
///
/// Costs n(n+1)/2 dot products of length d² (n = N·d), no dense G products; H is written
/// exactly symmetric.
template <int d, int N>
void assemble_modal_hessian(const Mat<d>& U, const Eigen::Matrix<double, d, N>& Hh, const SigmaSpaceHessian<d>& S,
                            double scale, Eigen::Matrix<double, N * d, N * d>& H) {
  constexpr int n = N * d;
  constexpr int m = d * d;
  // Column `row` of Zt holds the mode coefficients of DOF `row`: scaling i, then per pair the
  // (unnormalised) symmetric and antisymmetric combinations. Tt = core · Zt.
  Eigen::Matrix<double, m, n> Zt, Tt;
  for (int k = 0; k < N; ++k)
    for (int a = 0; a < d; ++a) {
      const int row = k * d + a;
      for (int i = 0; i < d; ++i) Zt(i, row) = U(a, i) * Hh(i, k);
      for (int p = 0; p < kNumPairs<d>; ++p) {
        const auto [i, j] = kPairs<d>[p];
        const double zij = U(a, i) * Hh(j, k), zji = U(a, j) * Hh(i, k);
        Zt(d + 2 * p, row) = zij + zji;
        Zt(d + 2 * p + 1, row) = zij - zji;
      }
    }
  const Mat<d> A = scale * S.scaling;
  Tt.template topRows<d>().noalias() = A.lazyProduct(Zt.template topRows<d>());
  for (int p = 0; p < kNumPairs<d>; ++p) {
    // (z_ij ± z_ji)/√2 are the normalised modes: the ½ goes into the eigenvalue.
    Tt.row(d + 2 * p) = (0.5 * scale * S.flip[p]) * Zt.row(d + 2 * p);
    Tt.row(d + 2 * p + 1) = (0.5 * scale * S.twist[p]) * Zt.row(d + 2 * p + 1);
  }
  for (int j = 0; j < n; ++j)
    for (int i = j; i < n; ++i) H(i, j) = H(j, i) = Tt.col(i).dot(Zt.col(j));
}

/// The element Hessian of a simplex (nodes 0…d, node-major DOFs) from the block K of nodes
/// 1…d: the shape-function gradient of node 0 is minus the sum of the others, so node 0's
/// rows and columns are minus the sums of K's block rows/columns. Every block row of the result
/// sums to zero (translation invariance; exactly for the rows of nodes 1…d, to rounding for
/// node 0's).
template <int d>
void simplex_hessian_from_nodes(const Eigen::Matrix<double, d * d, d * d>& K,
                                Eigen::Matrix<double, (d + 1) * d, (d + 1) * d>& H) {
  H.template bottomRightCorner<d * d, d * d>() = K;
  Mat<d> corner = Mat<d>::Zero();
  for (int mcol = 0; mcol < d; ++mcol) {
    Mat<d> col_sum = Mat<d>::Zero();
    for (int nrow = 0; nrow < d; ++nrow) col_sum += K.template block<d, d>(nrow * d, mcol * d);
    H.template block<d, d>(0, (mcol + 1) * d) = -col_sum;
    H.template block<d, d>((mcol + 1) * d, 0) = -col_sum.transpose();
    corner += col_sum;
  }
  H.template topLeftCorner<d, d>() = 0.5 * (corner + corner.transpose());
}

/// Ψ(F) from the singular values only (no U, V): the value-only path of line searches. Equal
/// (bitwise) to the value returned by `density_derivatives`. +∞ for det F ≤ 0 when the model
/// needs a positive determinant.
template <class Model, int d>
  requires IsotropicModel<Model, d>
double density_value(const Model& model, const Mat<d>& F) {
  if constexpr (Model::kNeedsPositiveDeterminant) {
    if (!(detail::determinant(F) > 0.0)) return std::numeric_limits<double>::infinity();
  }
  return model.psi(signed_singular_values(F));
}

/// Ψ(F) and, where the pointers are not null, P = ∂Ψ/∂F and ∂P/∂F (exact or projected).
/// Returns +∞ without writing the outputs for det F ≤ 0 when the model needs a positive
/// determinant.
template <class Model, int d>
  requires IsotropicModel<Model, d>
double density_derivatives(const Model& model, const Mat<d>& F, std::type_identity_t<Mat<d>>* P,
                           std::type_identity_t<Eigen::Matrix<double, d * d, d * d>>* dPdF,
                           Projection projection = Projection::kClampNegative) {
  if constexpr (Model::kNeedsPositiveDeterminant) {
    if (!(detail::determinant(F) > 0.0)) return std::numeric_limits<double>::infinity();
  }
  if (!P && !dPdF) return model.psi(signed_singular_values(F));
  const SignedSvd<d> svd = signed_svd(F);
  if (P) *P = svd.U * model.dpsi(svd.sigma).asDiagonal() * svd.V.transpose();
  if (dPdF) {
    const SigmaSpaceHessian<d> S = sigma_space_hessian<d>(model, svd.sigma, projection);
    Mat<d> Vt;  // g_b = e_b: Hh = Vᵀ (element-wise copy; sidesteps a GCC false positive)
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < d; ++j) Vt(i, j) = svd.V(j, i);
    assemble_modal_hessian<d, d>(svd.U, Vt, S, 1.0, *dPdF);
  }
  return model.psi(svd.sigma);
}

/// ‖∂²Ψ/∂F²(I)‖_F², the squared Frobenius norm of the exact rest tangent (the ‖C‖_F² of DOT's
/// characteristic-norm stopping criterion), for dimension d.
template <int d, class Model>
  requires IsotropicModel<Model, d>
double rest_tangent_frobenius_sq(const Model& model) {
  Eigen::Matrix<double, d * d, d * d> C;
  density_derivatives<Model, d>(model, Mat<d>::Identity(), nullptr, &C, Projection::kNone);
  return C.squaredNorm();
}

}  // namespace dd_opt::isotropic
