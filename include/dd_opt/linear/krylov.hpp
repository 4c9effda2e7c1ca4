#pragma once
/// @file
/// Preconditioned conjugate gradients on a sparse symmetric matrix: the Krylov acceleration of
/// DOT's decomposed operator (initial_inverse/decomposed_inverse.hpp) and the linear solver of
/// Newton–Krylov (solvers/newton_krylov.hpp).
///
/// Part of `dd_opt::linear` (compiled once): the iteration is Eigen's `ConjugateGradient` on the
/// matrix's self-adjoint view, with the caller's preconditioner behind a function.

#include "dd_opt/core/option_record.hpp"
#include "dd_opt/core/types.hpp"

#include <cmath>
#include <functional>
#include <string>

namespace dd_opt {

/// The stopping test and cap of one PCG solve of H x = b from x = 0.
struct KrylovOptions {
  /// PCG steps at most (≥ 1), each one product with H and one preconditioner application (a
  /// solve that reaches the cap unconverged applies the preconditioner once more: Eigen's
  /// iteration prepares the next step before it tests the count).
  int max_iterations = 100;
  /// The solve stops once ‖b − H x‖₂ ≤ relative_tolerance · ‖b‖₂ (in (0, 1)). For Newton–Krylov
  /// this is the largest forcing term; Eisenstat–Walker's choose smaller ones near the minimum.
  double relative_tolerance = 1e-2;
  /// Newton–Krylov only: forcing terms η_k of Eisenstat & Walker (1996, choice 2:
  /// η_k = 0.9 (‖g_k‖ / ‖g_{k−1}‖)², not below 0.9 η_{k−1}² when that exceeds 0.1, at most
  /// `relative_tolerance`), so that the solves are loose far from the minimum and tighten as
  /// the gradient falls (superlinear convergence without oversolving). false: every solve to
  /// `relative_tolerance`.
  bool eisenstat_walker = true;

  bool validate(std::string* error) const {
    auto fail = [&](const char* m) {
      if (error) *error = m;
      return false;
    };
    if (max_iterations < 1) return fail("krylov.max_iterations must be >= 1");
    if (!(relative_tolerance > 0.0 && relative_tolerance < 1.0))
      return fail("krylov.relative_tolerance must be in (0, 1)");
    return true;
  }
  OptionRecord record() const {
    OptionRecord r;
    r.add("max_iterations", max_iterations);
    r.add("relative_tolerance", relative_tolerance);
    r.add("eisenstat_walker", eisenstat_walker);
    return r;
  }
};

/// What one PCG solve did.
struct KrylovResult {
  int iterations = 0;               ///< PCG steps, ≤ the cap (0: b = 0, x = 0 returned)
  double relative_residual = 0.0;   ///< ‖b − H x‖₂ / ‖b‖₂ at the returned x (recursively updated)
  bool converged = false;           ///< relative_residual ≤ the tolerance asked for
  bool finite = true;               ///< x is finite (a preconditioner or matrix giving NaN: false)
};

/// r ↦ z ≈ H⁻¹ r, symmetric positive definite (PCG's theory needs both). Sizes: those of H.
using Preconditioner = std::function<void(const Vector& r, Vector& z)>;

/// Solves H x = b by PCG from x = 0, where `lower` is the lower triangle of a symmetric positive
/// (semi-)definite H, preconditioned by `preconditioner`, with at most `max_iterations` steps
/// and the relative residual test `relative_tolerance`. x is the
/// last iterate whether or not the test was met; every iterate minimizes ½xᵀHx − bᵀx over its
/// Krylov space, so for b = −g each is a descent direction of that quadratic model.
KrylovResult preconditioned_cg(const SparseMatrix& lower, const Vector& b, Vector& x,
                               const Preconditioner& preconditioner, int max_iterations,
                               double relative_tolerance);

}  // namespace dd_opt
