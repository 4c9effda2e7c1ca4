#pragma once
/// @file
/// The fallback chain of second-order directions: when a factorization fails (the matrix is not
/// positive definite, or rounding breaks the Cholesky of a merely semi-definite one) or, for
/// projected Newton, when the resulting direction is not a descent direction, the matrix is
/// refactorized with its diagonal raised by a relative shift δ that grows geometrically,
///
///     Aᵢᵢ ← Aᵢᵢ (1 + δ)                  where Aᵢᵢ > 0,
///     Aᵢᵢ ← Aᵢᵢ + δ max(|Aᵢᵢ|, τ)        elsewhere, τ = mean over j of |Aⱼⱼ| ≠ 0,
///
/// i.e. D^½(D^-½ A D^-½ + δ I)D^½ with D the (floored where not positive) |diag A| —
/// scale-free, and O(δ) away from A. Once δ > 1 a negative diagonal entry turns positive; by
/// Gershgorin the scaled matrix is positive definite once δ exceeds its largest off-diagonal
/// row sum, so a cap of δ ≈ 10² covers a matrix with a few dozen couplings per row whose
/// diagonal is not much smaller than its rows. (A positive diagonal entry far smaller than its
/// row's couplings is not floored, so that a positive semi-definite matrix with a tiny but
/// positive diagonal — a UV map's Hessian — gets exactly D^½(D^-½ A D^-½ + δ I)D^½; an
/// indefinite one of that kind may exhaust the shifts.) If every shift fails, projected Newton
/// takes the steepest-descent direction −g for that iteration (`gradient_descent_last`).
///
/// Off (the default), nothing of this runs and every solver behaves exactly as without it.

#include "dd_opt/core/option_record.hpp"
#include "dd_opt/core/types.hpp"
#include "dd_opt/linear/sparse_cholesky.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace dd_opt {

/// Options of the fallback chain (see the file comment). Part of `ProjectedNewtonOptions` and of
/// the lagged operators (`LaggedHessianInverse`, `DecomposedInverseOptions`).
struct FallbackOptions {
  bool enabled = false;
  /// The first relative diagonal shift δ₀ (1e-9: the semi-definite Hessians of a UV map's Tutte
  /// start factorize with it).
  double initial_shift = 1e-9;
  /// δₖ₊₁ = growth · δₖ.
  double growth = 10.0;
  /// Shifts tried after the unshifted matrix, δ₀ … δ₀·growth^(max_shifts−1) (default: 1e-9 … 100).
  int max_shifts = 12;
  /// Projected Newton only: when every shift fails, step along −g for that iteration instead of
  /// ending the solve with `kLinearSolverFailed`. A lagged operator whose every shift fails
  /// returns the factorization's status, as without fallbacks.
  bool gradient_descent_last = true;

  bool validate(std::string* error) const {
    auto fail = [&](const char* m) {
      if (error) *error = m;
      return false;
    };
    if (!(initial_shift > 0.0) || !std::isfinite(initial_shift)) return fail("fallback initial_shift must be finite and > 0");
    if (!(growth > 1.0) || !std::isfinite(growth)) return fail("fallback growth must be finite and > 1");
    if (max_shifts < 1) return fail("fallback max_shifts must be >= 1");
    if (!std::isfinite(largest_shift())) return fail("fallback initial_shift * growth^(max_shifts - 1) overflows");
    return true;
  }

  /// δ of shift level `level` (1-based: level 1 is `initial_shift`); 0 for level 0 (unshifted).
  double shift(int level) const { return level <= 0 ? 0.0 : initial_shift * std::pow(growth, level - 1); }
  double largest_shift() const { return shift(max_shifts); }

  /// Every field, named as here.
  OptionRecord record() const {
    OptionRecord r;
    r.add("enabled", enabled);
    r.add("initial_shift", initial_shift);
    r.add("growth", growth);
    r.add("max_shifts", max_shifts);
    r.add("gradient_descent_last", gradient_descent_last);
    return r;
  }
};

namespace detail {

/// Raises the diagonal of the lower triangle `A` by the relative shift δ (see the file comment).
/// Columns without a stored diagonal entry are left alone.
inline void shift_diagonal(SparseMatrix& A, double delta) {
  double* values = A.valuePtr();
  const Index* inner = A.innerIndexPtr();
  const Index* outer = A.outerIndexPtr();
  auto diagonal = [&](Index j) -> Index {
    for (Index k = outer[j]; k < outer[j + 1]; ++k)
      if (inner[k] == j) return k;
    return -1;
  };
  double sum = 0.0;
  Index count = 0;
  for (Index j = 0; j < A.outerSize(); ++j)
    if (const Index k = diagonal(j); k >= 0 && values[k] != 0.0) {
      sum += std::abs(values[k]);
      ++count;
    }
  const double floor = count > 0 ? sum / count : 1.0;
  for (Index j = 0; j < A.outerSize(); ++j) {
    const Index k = diagonal(j);
    if (k < 0) continue;
    double& v = values[k];
    // Written as a product so that δ₀ on a positive diagonal is exactly Aᵢᵢ (1 + δ₀).
    v = v > 0.0 ? v * (1.0 + delta) : v + delta * std::max(-v, floor);
  }
}

/// Whether a factorization status is one a diagonal shift may cure.
inline bool shift_may_help(LinearSolverStatus s) {
  return s == LinearSolverStatus::kNotPositiveDefinite || s == LinearSolverStatus::kNumericalIssue;
}

/// The outcome of `factorize_with_fallback`.
struct ShiftedFactorization {
  LinearSolverStatus status = LinearSolverStatus::kNotAnalyzed;
  int level = 0;          ///< shift level of the accepted (or last tried) factorization
  double shift = 0.0;     ///< its δ (0: unshifted)
  int factorizations = 0; ///< numeric factorizations made
  bool accepted = false;  ///< a factorization succeeded and `accept` approved it
};

/// Factorizes `A` (symbolic analysis first unless `analyzed`) from shift level `first_level`
/// (0: unshifted), growing the shift while the factorization fails with a status a shift may
/// cure or `accept()` (called after each successful factorization) rejects it, up to
/// `options.max_shifts`. `scratch` holds the shifted copy of `A`.
template <class Accept>
ShiftedFactorization factorize_with_fallback(SparseCholesky& solver, const SparseMatrix& A, bool analyzed,
                                             const FallbackOptions& options, int first_level, SparseMatrix& scratch,
                                             Accept&& accept) {
  ShiftedFactorization r;
  for (int level = first_level;; ++level) {
    const SparseMatrix* M = &A;
    if (level > 0) {
      scratch = A;
      shift_diagonal(scratch, options.shift(level));
      M = &scratch;
    }
    r.status = analyzed ? solver.factorize(*M) : solver.compute(*M);
    analyzed = analyzed || r.status != LinearSolverStatus::kNotAnalyzed;
    ++r.factorizations;
    r.level = level;
    r.shift = options.shift(level);
    if (r.status == LinearSolverStatus::kSuccess && accept()) {
      r.accepted = true;
      return r;
    }
    if (r.status != LinearSolverStatus::kSuccess && !shift_may_help(r.status)) return r;
    if (level >= options.max_shifts) return r;
  }
}

}  // namespace detail
}  // namespace dd_opt
