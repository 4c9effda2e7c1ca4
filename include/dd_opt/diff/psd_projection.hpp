#pragma once
/// @file
/// Projection of a small dense symmetric matrix onto the positive semi-definite cone, for element
/// Hessians: projected Newton and DOT's lagged Hessians factorize the assembled sum of element
/// matrices with a Cholesky factorization, which needs every element matrix PSD.
///
/// `project_psd(H)` replaces H = Q Λ Qᵀ by Q max(Λ, floor) Qᵀ (or Q max(|Λ|, floor) Qᵀ), which
/// with floor 0 is the PSD matrix nearest to H in the Frobenius norm. Two cheap tests come first
/// and leave H as it is when they prove λ_min ≥ floor: the Gershgorin discs (every diagonal entry
/// at least the floor plus the magnitudes of the rest of its row, as for diagonally dominant
/// matrices with a positive diagonal; O(n²)), then a Cholesky factorization of H − floor·I
/// (n³/3 flops against the eigensolver's ~9n³).

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <string>

namespace dd_opt {

/// What happens to an eigenvalue λ below the floor.
enum class EigenvalueRule {
  kClamp,     ///< λ → max(λ, floor): floor 0 gives the nearest PSD matrix
  kAbsolute,  ///< λ → max(|λ|, floor): keeps the curvature's magnitude along negative directions
};

struct PsdProjectionOptions {
  EigenvalueRule rule = EigenvalueRule::kClamp;
  /// The smallest eigenvalue the result may have (absolute, ≥ 0). A positive floor makes the
  /// result positive definite.
  double floor = 0.0;
  /// Skip the eigendecomposition when the Gershgorin bound or a Cholesky factorization of
  /// H − floor·I already proves λ_min ≥ floor.
  bool definiteness_shortcut = true;

  bool validate(std::string* error) const {
    if (!(std::isfinite(floor) && floor >= 0.0)) {
      if (error) *error = "PsdProjectionOptions::floor must be finite and >= 0, got " + std::to_string(floor);
      return false;
    }
    return true;
  }
};

/// Projects the symmetric matrix `H` (both triangles filled) in place; returns whether it
/// changed. Only the lower triangle is read; the result is exactly symmetric.
template <class Derived>
bool project_psd(Eigen::MatrixBase<Derived>& H, const PsdProjectionOptions& options = {}) {
  using Matrix = typename Derived::PlainObject;
  const Eigen::Index n = H.rows();
  if (options.definiteness_shortcut) {
    bool dominant = true;
    for (Eigen::Index i = 0; i < n && dominant; ++i) {
      double off = 0.0;
      for (Eigen::Index j = 0; j < n; ++j)
        if (j != i) off += std::abs(i > j ? H(i, j) : H(j, i));
      dominant = H(i, i) - off >= options.floor;
    }
    if (dominant || Eigen::LLT<Matrix>(H - options.floor * Matrix::Identity(n, n)).info() == Eigen::Success) {
      H.template triangularView<Eigen::StrictlyUpper>() = H.transpose();
      return false;
    }
  }
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(H, Eigen::ComputeEigenvectors);
  auto lambda = eigen.eigenvalues();
  bool changed = false;
  for (Eigen::Index i = 0; i < n; ++i) {
    double l = lambda[i];
    if (options.rule == EigenvalueRule::kAbsolute) l = std::abs(l);
    if (l < options.floor) l = options.floor;
    changed = changed || l != lambda[i];
    lambda[i] = l;
  }
  if (!changed) {
    H.template triangularView<Eigen::StrictlyUpper>() = H.transpose();
    return false;
  }
  const auto& Q = eigen.eigenvectors();
  H.derived().noalias() = Q * lambda.asDiagonal() * Q.transpose();
  H.template triangularView<Eigen::StrictlyUpper>() = H.transpose();
  return true;
}

}  // namespace dd_opt
