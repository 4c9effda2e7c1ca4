#pragma once
/// @file
/// L-BFGS-HI's initial inverse Hessian (a baseline of the original DOT code): an incomplete
/// Cholesky factor of the lagged, PSD-projected Hessian.
///
///     H₀⁻¹ q = (S⁻¹ L Lᵀ S⁻¹)⁻¹ q      with  L Lᵀ ≈ S H S  (S = diagonal scaling, AMD ordering)
///
/// computed by `Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>>` with
/// its defaults: Lin–Moré fill (keep as many entries per column as the matrix has), diagonal
/// scaling, and the automatic shift (an initial shift of 1e-3, doubled until the factorization
/// succeeds). L has a positive diagonal, so H₀⁻¹ is symmetric positive definite and every
/// L-BFGS direction built on it is a descent direction.
///
/// Same operator contract and refresh policy as `LaggedHessianInverse`
/// (initial_inverse_hessian.hpp): by default the Hessian is evaluated and refactorized at the
/// start point of every solve (`HessianRefresh::kEverySolve`); with `kManual` only on
/// `refresh()`. The fill-reducing ordering is computed once (the Hessian pattern never changes);
/// every refresh is a numeric factorization.
///
/// **Decoupled DOFs.** Fixed DOFs have identity rows and columns in H, but the assembled pattern
/// still holds their couplings as explicit zeros. Eigen 3.4's `IncompleteCholesky` does not keep
/// such a DOF decoupled: on the spring net of tests/core a fixed DOF picked up couplings of
/// size 4e-2 in L (apparently its left-looking column update reuses the slot of a dropped fill
/// entry of the previous column), so H₀⁻¹ moved fixed DOFs and L-BFGS stalled. The matrix handed
/// to the factorization therefore omits every structural entry of a *decoupled* DOF (one whose
/// off-diagonal values are all exactly zero — fixed DOFs, and any isolated DOF), as the
/// original's matrices, whose pattern has no couplings to fixed nodes at all. Such a DOF is then
/// a 1×1 block of the factor, and `apply` keeps vectors that vanish on fixed DOFs vanishing there.
/// The reduced pattern is re-analysed only when it changes (i.e. when the fixed set does).

#include "dd_opt/initial_inverse/initial_inverse_hessian.hpp"

#include <Eigen/IterativeLinearSolvers>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

namespace dd_opt {

template <SecondOrderObjective P>
class IncompleteCholeskyInverse {
 public:
  using Factorization = Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<Index>>;

  /// @throws std::invalid_argument if `refresh` does not validate.
  explicit IncompleteCholeskyInverse(HessianRefresh refresh = HessianRefresh::kEverySolve) : refresh_(refresh) {
    if (std::string error; !refresh_.validate(&error)) throw std::invalid_argument("IncompleteCholeskyInverse: " + error);
  }

  /// Evaluates the Hessian at `x` and computes its incomplete factorization now.
  LinearSolverStatus refresh(const P& objective, const Vector& x, PhaseTimes& t) {
    {
      Stopwatch sw;
      objective.value_gradient_hessian(x, scratch_, H_);
      t.hessian += sw.seconds();
    }
    Stopwatch sw;
    const bool new_pattern = drop_decoupled();
    if (!ic_ || new_pattern) {
      ic_ = std::make_unique<Factorization>();
      ic_->analyzePattern(A_);
    }
    const bool finite = Eigen::Map<const Vector>(A_.valuePtr(), A_.nonZeros()).allFinite();
    if (finite) ic_->factorize(A_);
    t.factorization += sw.seconds();
    ++factorizations_;
    valid_ = finite && ic_->info() == Eigen::Success;
    age_.refreshed(objective, x);
    return valid_ ? LinearSolverStatus::kSuccess : LinearSolverStatus::kNumericalIssue;
  }
  LinearSolverStatus prepare(const P& objective, const Vector& x0, PhaseTimes& t) {
    if (age_.due(refresh_, objective, valid_)) return refresh(objective, x0, t);
    return LinearSolverStatus::kSuccess;
  }
  void end_solve(int iterations) { age_.solve_ended(iterations); }
  /// The factors' state for a checkpoint, and their restoration from one (`LaggedFactorState`).
  LaggedFactorState factor_state() const { return age_.state(refresh_, valid_); }
  LinearSolverStatus restore_factor_state(const P& objective, const LaggedFactorState& state) {
    return age_.restore(state, [&](const Vector& x, PhaseTimes& t) { return refresh(objective, x, t); });
  }
  /// r = H₀⁻¹ q (two sparse triangular solves).
  void apply(const Vector& q, Vector& r, PhaseTimes&) const { r = ic_->solve(q); }
  void update(const Vector&, const Vector&) {}
  std::string name() const { return "incomplete-cholesky"; }
  const SparseMatrix* model_hessian() const { return valid_ ? &H_ : nullptr; }
  int factorizations() const { return factorizations_; }
  /// Nonzeros of the incomplete factor L (each apply solves with L and Lᵀ).
  long long factor_entries() const { return valid_ ? static_cast<long long>(ic_->matrixL().nonZeros()) : 0; }

  /// The lagged Hessian of the last refresh (lower triangle) and its factorization (valid after
  /// the first refresh).
  const SparseMatrix& lagged_hessian() const { return H_; }
  const Factorization& factorization() const { return *ic_; }

 private:
  /// A_ = H_ without the off-diagonal entries of decoupled DOFs. Returns whether A_'s pattern
  /// differs from the previous one.
  bool drop_decoupled() {
    const Index n = static_cast<Index>(H_.rows());
    const Index* op = H_.outerIndexPtr();
    const Index* ip = H_.innerIndexPtr();
    const double* vp = H_.valuePtr();
    coupled_.assign(static_cast<size_t>(n), 0);
    for (Index c = 0; c < n; ++c)
      for (Index k = op[c]; k < op[c + 1]; ++k)
        if (ip[k] != c && vp[k] != 0.0) coupled_[c] = coupled_[ip[k]] = 1;
    outer_.assign(static_cast<size_t>(n) + 1, 0);
    inner_.clear();
    values_.clear();
    for (Index c = 0; c < n; ++c) {
      for (Index k = op[c]; k < op[c + 1]; ++k)
        if (ip[k] == c || (coupled_[c] && coupled_[ip[k]])) {
          inner_.push_back(ip[k]);
          values_.push_back(vp[k]);
        }
      outer_[c + 1] = static_cast<Index>(inner_.size());
    }
    const bool same = A_.rows() == n && A_.nonZeros() == static_cast<Eigen::Index>(inner_.size()) &&
                      std::equal(outer_.begin(), outer_.end(), A_.outerIndexPtr()) &&
                      std::equal(inner_.begin(), inner_.end(), A_.innerIndexPtr());
    if (!same) {
      A_.resize(n, n);
      A_.resizeNonZeros(static_cast<Eigen::Index>(inner_.size()));
      std::copy(outer_.begin(), outer_.end(), A_.outerIndexPtr());
      std::copy(inner_.begin(), inner_.end(), A_.innerIndexPtr());
    }
    std::copy(values_.begin(), values_.end(), A_.valuePtr());
    return !same;
  }

  HessianRefresh refresh_;
  LaggedFactorAge age_;
  std::unique_ptr<Factorization> ic_;  // (Eigen's IncompleteCholesky is neither copyable nor movable)
  SparseMatrix H_;  // the lagged Hessian (model Hessian for the initial step)
  SparseMatrix A_;  // what is factorized: H_ without the couplings of decoupled DOFs
  std::vector<char> coupled_;
  std::vector<Index> outer_, inner_;
  std::vector<double> values_;
  Vector scratch_;
  bool valid_ = false;
  int factorizations_ = 0;
};

}  // namespace dd_opt
