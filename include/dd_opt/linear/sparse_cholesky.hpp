#pragma once
/// @file
/// Sparse symmetric positive-definite solvers behind one interface: analyze a pattern once,
/// factorize numerically as often as the values change, solve, and report a status.
///
/// Backends: CHOLMOD's supernodal LLᵀ (default; BLAS-backed, fast for 3D meshes) and Eigen's
/// SimplicialLDLT (no BLAS, the fallback). Matrices are the **lower triangle** of a symmetric
/// column-major matrix (`dd_opt::SparseMatrix`), the same convention as the assemblers.
/// A matrix that is not positive definite is reported as `kNotPositiveDefinite`, never a crash.
/// Each instance owns its own factorization and CHOLMOD workspace, so instances may be used from
/// different threads concurrently (DOT factors its subdomains in parallel); one instance must
/// not be used by two threads at once.
///
/// Part of `dd_opt::linear` (compiled; links CHOLMOD privately): including this header needs
/// neither CHOLMOD's nor SuiteSparse's headers.

#include "dd_opt/core/types.hpp"

#include <algorithm>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dd_opt {

enum class LinearSolverType {
  kCholmodSupernodal,    ///< CHOLMOD supernodal LLᵀ
  kEigenSimplicialLDLT,  ///< Eigen::SimplicialLDLT, AMD ordering
};

enum class LinearSolverStatus {
  kSuccess,
  kNotAnalyzed,          ///< factorize/solve before analyze/factorize
  kNotPositiveDefinite,  ///< factorization found a non-positive pivot
  kNumericalIssue,       ///< any other failure reported by the backend
  kInvalidInput,         ///< wrong sizes, or a pattern other than the analyzed one
};

inline std::string_view to_string(LinearSolverStatus s) {
  switch (s) {
    case LinearSolverStatus::kSuccess: return "success";
    case LinearSolverStatus::kNotAnalyzed: return "not analyzed";
    case LinearSolverStatus::kNotPositiveDefinite: return "matrix not positive definite";
    case LinearSolverStatus::kNumericalIssue: return "numerical issue";
    case LinearSolverStatus::kInvalidInput: return "invalid input";
  }
  return "unknown";
}

inline std::string_view to_string(LinearSolverType t) {
  return t == LinearSolverType::kCholmodSupernodal ? "cholmod-supernodal" : "eigen-simplicial-ldlt";
}

/// Parses "cholmod-supernodal" / "eigen-simplicial-ldlt"; nullopt otherwise.
inline std::optional<LinearSolverType> linear_solver_from_string(std::string_view name) {
  if (name == "cholmod-supernodal" || name == "cholmod") return LinearSolverType::kCholmodSupernodal;
  if (name == "eigen-simplicial-ldlt" || name == "eigen-ldlt") return LinearSolverType::kEigenSimplicialLDLT;
  return std::nullopt;
}

/// Cholesky-type factorization of a sparse SPD matrix given by its lower triangle.
///
/// The backends (CHOLMOD, Eigen's SimplicialLDLT) live behind a pointer to an implementation
/// compiled into `dd_opt::linear`, so this header pulls in neither CHOLMOD's headers nor its
/// link dependencies. Movable, not copyable; a moved-from instance behaves as a newly
/// constructed one of the same type (nothing analyzed).
class SparseCholesky {
 public:
  explicit SparseCholesky(LinearSolverType type = LinearSolverType::kCholmodSupernodal);
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  LinearSolverType type() const { return type_; }

  /// Symbolic analysis (fill-reducing ordering) of `lower`'s pattern. Needed once per pattern.
  LinearSolverStatus analyze(const SparseMatrix& lower);

  /// Numeric factorization of `lower`, which must have the analyzed pattern.
  /// CHOLMOD: a failed factorization is kNotPositiveDefinite. Eigen's LDLT: so is a
  /// factorization whose diagonal D has an entry that is not > 0.
  LinearSolverStatus factorize(const SparseMatrix& lower);

  /// analyze (if nothing was analyzed or the pattern changed) + factorize.
  LinearSolverStatus compute(const SparseMatrix& lower);

  /// x = A⁻¹ b with the last successful factorization. `x` may alias `b`. CHOLMOD's solution
  /// and workspace are kept in the instance from its first solve after an analysis, through
  /// refactorizations, until the next analysis: later solves allocate nothing (nor does the
  /// copy into `x` when `x` already has the system's size). So one instance solves one system
  /// at a time; different instances may solve concurrently. kNumericalIssue leaves `x` at the
  /// system's size with a non-finite entry (NaN where CHOLMOD fails); kNotAnalyzed and
  /// kInvalidInput leave it untouched.
  LinearSolverStatus solve(const Vector& b, Vector& x) const;

  LinearSolverStatus status() const;
  bool factorized() const;
  Index rows() const;
  /// Entries of the factor a solve reads, once in its forward and once in its backward sweep:
  /// CHOLMOD's supernodal factor counts every stored entry of its dense supernode blocks
  /// (explicit zeros included), Eigen's LDLᵀ the nonzeros of L plus the diagonal D. 0 without
  /// a successful factorization.
  long long factor_entries() const;

 private:
  struct Impl;  // src/linear/sparse_cholesky.cpp
  LinearSolverType type_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dd_opt
