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
/// different threads concurrently (DOT factors its subdomains in parallel).

#include "dd_opt/core/types.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <memory>
#include <vector>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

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
class SparseCholesky {
 public:
  explicit SparseCholesky(LinearSolverType type = LinearSolverType::kCholmodSupernodal) : type_(type) {}
  SparseCholesky(SparseCholesky&&) noexcept = default;
  SparseCholesky& operator=(SparseCholesky&&) noexcept = default;

  LinearSolverType type() const { return type_; }

  /// Symbolic analysis (fill-reducing ordering) of `lower`'s pattern. Needed once per pattern.
  LinearSolverStatus analyze(const SparseMatrix& lower) {
    if (lower.rows() != lower.cols()) return status_ = LinearSolverStatus::kInvalidInput;
    rows_ = lower.rows();
    nonzeros_ = lower.nonZeros();
    outer_.assign(lower.outerIndexPtr(), lower.outerIndexPtr() + lower.cols() + 1);
    inner_.assign(lower.innerIndexPtr(), lower.innerIndexPtr() + lower.nonZeros());
    factorized_ = false;
    if (type_ == LinearSolverType::kCholmodSupernodal) {
      cholmod_ = std::make_unique<Cholmod>();
      cholmod_->cholmod().print = 0;  // report through the status, not stderr
      cholmod_->analyzePattern(lower);
      ldlt_.reset();
      return status_ = (cholmod_->info() == Eigen::Success ? LinearSolverStatus::kSuccess
                                                          : LinearSolverStatus::kNumericalIssue);
    }
    ldlt_ = std::make_unique<Ldlt>();
    ldlt_->analyzePattern(lower);
    cholmod_.reset();
    return status_ = (ldlt_->info() == Eigen::Success ? LinearSolverStatus::kSuccess
                                                     : LinearSolverStatus::kNumericalIssue);
  }

  /// Numeric factorization of `lower`, which must have the analyzed pattern.
  LinearSolverStatus factorize(const SparseMatrix& lower) {
    factorized_ = false;
    if (!cholmod_ && !ldlt_) return status_ = LinearSolverStatus::kNotAnalyzed;
    if (!same_pattern(lower)) return status_ = LinearSolverStatus::kInvalidInput;
    if (cholmod_) {
      cholmod_->factorize(lower);
      status_ = cholmod_->info() == Eigen::Success ? LinearSolverStatus::kSuccess
                                                   : LinearSolverStatus::kNotPositiveDefinite;
    } else {
      ldlt_->factorize(lower);
      if (ldlt_->info() != Eigen::Success)
        status_ = LinearSolverStatus::kNotPositiveDefinite;
      else if (rows_ > 0 && !(ldlt_->vectorD().minCoeff() > 0.0))
        status_ = LinearSolverStatus::kNotPositiveDefinite;
      else
        status_ = LinearSolverStatus::kSuccess;
    }
    factorized_ = status_ == LinearSolverStatus::kSuccess;
    return status_;
  }

  /// analyze (if nothing was analyzed or the pattern changed) + factorize.
  LinearSolverStatus compute(const SparseMatrix& lower) {
    if ((!cholmod_ && !ldlt_) || !same_pattern(lower)) {
      if (analyze(lower) != LinearSolverStatus::kSuccess) return status_;
    }
    return factorize(lower);
  }

  /// x = A⁻¹ b with the last successful factorization. `x` may alias `b`.
  LinearSolverStatus solve(const Vector& b, Vector& x) const {
    if (!factorized_) return LinearSolverStatus::kNotAnalyzed;
    if (b.size() != rows_) return LinearSolverStatus::kInvalidInput;
    if (cholmod_)
      x = cholmod_->solve(b);
    else
      x = ldlt_->solve(b);
    return x.allFinite() ? LinearSolverStatus::kSuccess : LinearSolverStatus::kNumericalIssue;
  }

  LinearSolverStatus status() const { return status_; }
  bool factorized() const { return factorized_; }
  Index rows() const { return static_cast<Index>(rows_); }

 private:
  bool same_pattern(const SparseMatrix& lower) const {
    return lower.rows() == rows_ && lower.nonZeros() == nonzeros_ && lower.isCompressed() &&
           std::equal(outer_.begin(), outer_.end(), lower.outerIndexPtr()) &&
           std::equal(inner_.begin(), inner_.end(), lower.innerIndexPtr());
  }
  using Cholmod = Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower>;
  using Ldlt = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<Index>>;
  LinearSolverType type_;
  std::unique_ptr<Cholmod> cholmod_;
  std::unique_ptr<Ldlt> ldlt_;
  Eigen::Index rows_ = -1;
  Eigen::Index nonzeros_ = -1;
  std::vector<Index> outer_, inner_;  // the analyzed pattern
  bool factorized_ = false;
  LinearSolverStatus status_ = LinearSolverStatus::kNotAnalyzed;
};

}  // namespace dd_opt
