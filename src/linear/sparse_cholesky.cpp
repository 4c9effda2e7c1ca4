// SparseCholesky's backends: CHOLMOD's supernodal LLᵀ through Eigen's CholmodSupernodalLLT and
// Eigen's SimplicialLDLT (include/dd_opt/linear/sparse_cholesky.hpp). Only this file sees CHOLMOD.
#include "dd_opt/linear/sparse_cholesky.hpp"

#include "metis_lock.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <limits>
#include <type_traits>
#include <vector>

namespace dd_opt {

std::mutex& detail::metis_mutex() {
  static std::mutex m;
  return m;
}

struct SparseCholesky::Impl {
  /// Eigen's CHOLMOD wrapper, with its factor exposed for `cholmod_solve2`.
  struct Cholmod final : Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> {
    cholmod_factor* factor() const { return this->m_cholmodFactor; }
  };
  using Ldlt = Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<Index>>;
  static_assert(std::is_same_v<SparseMatrix::StorageIndex, int>, "the solve below calls CHOLMOD's int interface");

  explicit Impl(LinearSolverType t) : type(t) {}
  ~Impl() { release_solve_workspace(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  /// The solution and workspace of `cholmod_solve2`, kept between solves so that a solve
  /// allocates nothing (Eigen's `solve` calls `cholmod_solve`, which allocates and frees all
  /// three every time). Freed through the `cholmod_common` that allocated them.
  void release_solve_workspace() {
    if (!cholmod) return;
    for (cholmod_dense** d : {&solution, &solve_y, &solve_e})
      if (*d) cholmod_free_dense(d, &cholmod->cholmod());
  }

  bool same_pattern(const SparseMatrix& lower) const {
    return lower.rows() == rows && lower.nonZeros() == nonzeros && lower.isCompressed() &&
           std::equal(outer.begin(), outer.end(), lower.outerIndexPtr()) &&
           std::equal(inner.begin(), inner.end(), lower.innerIndexPtr());
  }

  LinearSolverStatus analyze(const SparseMatrix& lower) {
    if (lower.rows() != lower.cols()) return status = LinearSolverStatus::kInvalidInput;
    rows = lower.rows();
    nonzeros = lower.nonZeros();
    outer.assign(lower.outerIndexPtr(), lower.outerIndexPtr() + lower.cols() + 1);
    inner.assign(lower.innerIndexPtr(), lower.innerIndexPtr() + lower.nonZeros());
    factorized = false;
    release_solve_workspace();
    if (type == LinearSolverType::kCholmodSupernodal) {
      cholmod = std::make_unique<Cholmod>();
      cholmod->cholmod().print = 0;  // report through the status, not stderr
      // CHOLMOD's ordering may call METIS (metis_lock.hpp): DOT analyzes its subdomains at the
      // same time, and without the lock their orderings changed from run to run.
      const std::lock_guard lock(detail::metis_mutex());
      cholmod->analyzePattern(lower);
      ldlt.reset();
      return status = (cholmod->info() == Eigen::Success ? LinearSolverStatus::kSuccess
                                                         : LinearSolverStatus::kNumericalIssue);
    }
    ldlt = std::make_unique<Ldlt>();
    ldlt->analyzePattern(lower);
    cholmod.reset();
    return status = (ldlt->info() == Eigen::Success ? LinearSolverStatus::kSuccess
                                                    : LinearSolverStatus::kNumericalIssue);
  }

  LinearSolverStatus factorize(const SparseMatrix& lower) {
    factorized = false;
    if (!cholmod && !ldlt) return status = LinearSolverStatus::kNotAnalyzed;
    if (!same_pattern(lower)) return status = LinearSolverStatus::kInvalidInput;
    if (cholmod) {
      cholmod->factorize(lower);
      status = cholmod->info() == Eigen::Success ? LinearSolverStatus::kSuccess
                                                 : LinearSolverStatus::kNotPositiveDefinite;
    } else {
      ldlt->factorize(lower);
      if (ldlt->info() != Eigen::Success)
        status = LinearSolverStatus::kNotPositiveDefinite;
      else if (rows > 0 && !(ldlt->vectorD().minCoeff() > 0.0))
        status = LinearSolverStatus::kNotPositiveDefinite;
      else
        status = LinearSolverStatus::kSuccess;
    }
    factorized = status == LinearSolverStatus::kSuccess;
    return status;
  }

  LinearSolverStatus compute(const SparseMatrix& lower) {
    if ((!cholmod && !ldlt) || !same_pattern(lower)) {
      if (analyze(lower) != LinearSolverStatus::kSuccess) return status;
    }
    return factorize(lower);
  }

  LinearSolverStatus solve(const Vector& b, Vector& x) const {
    if (!factorized) return LinearSolverStatus::kNotAnalyzed;
    if (b.size() != rows) return LinearSolverStatus::kInvalidInput;
    if (rows == 0) {  // CHOLMOD takes no empty right-hand side (its data pointer is null)
      x.resize(0);
      return LinearSolverStatus::kSuccess;
    }
    if (cholmod) {
      // A view of b (CHOLMOD only reads it); the solution lands in the kept `solution`.
      cholmod_dense rhs{};
      rhs.nrow = rhs.nzmax = rhs.d = static_cast<size_t>(rows);
      rhs.ncol = 1;
      rhs.x = const_cast<double*>(b.data());
      rhs.xtype = CHOLMOD_REAL;
      rhs.dtype = CHOLMOD_DOUBLE;
      if (!cholmod_solve2(CHOLMOD_A, cholmod->factor(), &rhs, nullptr, &solution, nullptr, &solve_y, &solve_e,
                          &cholmod->cholmod())) {
        // x as a failed solve leaves it everywhere else: the system's size, visibly not finite.
        x.setConstant(rows, std::numeric_limits<double>::quiet_NaN());
        return LinearSolverStatus::kNumericalIssue;
      }
      x = Eigen::Map<const Vector>(static_cast<const double*>(solution->x), rows);
    } else {
      x = ldlt->solve(b);
    }
    return x.allFinite() ? LinearSolverStatus::kSuccess : LinearSolverStatus::kNumericalIssue;
  }

  long long factor_entries() const {
    if (!factorized) return 0;
    // CholmodSupernodalLLT keeps its factor supernodal: xsize values in dense supernode blocks.
    if (cholmod) return static_cast<long long>(cholmod->factor()->xsize);
    return static_cast<long long>(ldlt->matrixL().nestedExpression().nonZeros()) + rows;
  }

  LinearSolverType type;
  std::unique_ptr<Cholmod> cholmod;
  std::unique_ptr<Ldlt> ldlt;
  mutable cholmod_dense* solution = nullptr;  ///< `cholmod_solve2`'s X, Y and E (release_solve_workspace)
  mutable cholmod_dense* solve_y = nullptr;
  mutable cholmod_dense* solve_e = nullptr;
  Eigen::Index rows = -1;
  Eigen::Index nonzeros = -1;
  std::vector<Index> outer, inner;  // the analyzed pattern
  bool factorized = false;
  LinearSolverStatus status = LinearSolverStatus::kNotAnalyzed;
};

SparseCholesky::SparseCholesky(LinearSolverType type) : type_(type), impl_(std::make_unique<Impl>(type)) {}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&& other) noexcept : type_(other.type_), impl_(std::move(other.impl_)) {}
SparseCholesky& SparseCholesky::operator=(SparseCholesky&& other) noexcept {
  type_ = other.type_;
  impl_ = std::move(other.impl_);
  return *this;
}

// A moved-from instance has no Impl: it is recreated on the next analyze/compute, and reads as
// "nothing analyzed" until then.
LinearSolverStatus SparseCholesky::analyze(const SparseMatrix& lower) {
  if (!impl_) impl_ = std::make_unique<Impl>(type_);
  return impl_->analyze(lower);
}
LinearSolverStatus SparseCholesky::factorize(const SparseMatrix& lower) {
  return impl_ ? impl_->factorize(lower) : LinearSolverStatus::kNotAnalyzed;
}
LinearSolverStatus SparseCholesky::compute(const SparseMatrix& lower) {
  if (!impl_) impl_ = std::make_unique<Impl>(type_);
  return impl_->compute(lower);
}
LinearSolverStatus SparseCholesky::solve(const Vector& b, Vector& x) const {
  return impl_ ? impl_->solve(b, x) : LinearSolverStatus::kNotAnalyzed;
}
LinearSolverStatus SparseCholesky::status() const {
  return impl_ ? impl_->status : LinearSolverStatus::kNotAnalyzed;
}
bool SparseCholesky::factorized() const { return impl_ && impl_->factorized; }
Index SparseCholesky::rows() const { return static_cast<Index>(impl_ ? impl_->rows : -1); }
long long SparseCholesky::factor_entries() const { return impl_ ? impl_->factor_entries() : 0; }

}  // namespace dd_opt
