#pragma once
/// @file
/// Initial inverse-Hessian operators H₀⁻¹ for L-BFGS — the plug DOT is built on — and the
/// concept `InitialInverseHessian` they model.
///
/// `solve_lbfgs` (solvers/lbfgs.hpp) calls `prepare` once at the start of every solve, `apply`
/// inside every two-loop recursion, `update` with every accepted pair (s, y), and reads
/// `model_hessian()` for the quadratic-model first step. An operator built on a lagged matrix
/// that can be recomputed mid-solve also models `RefreshableOperator`; L-BFGS then honours
/// `LbfgsOptions::in_solve_refresh`. An operator with a `shift()` member (the relative diagonal
/// shift of its current factorization, linear/shifted_factorization.hpp) has it recorded in
/// every iteration built on it.
///
/// This file holds the operators of plain L-BFGS (`ScaledIdentityInverse`), L-BFGS-PD
/// (`FixedMatrixInverse`) and L-BFGS-H (`LaggedHessianInverse`); the incomplete Cholesky
/// (incomplete_cholesky_inverse.hpp) and the domain-decomposed one of DOT
/// (decomposed_inverse.hpp) live beside it.

#include "dd_opt/core/option_record.hpp"
#include "dd_opt/core/timing.hpp"
#include "dd_opt/linear/shifted_factorization.hpp"
#include "dd_opt/linear/sparse_cholesky.hpp"
#include "dd_opt/objective/objective.hpp"

#include <algorithm>
#include <concepts>
#include <stdexcept>
#include <string>

namespace dd_opt {

/// An initial inverse-Hessian operator for objectives of type `P`:
///
///     LinearSolverStatus prepare(const P& objective, const Vector& x0, PhaseTimes& t);
///         at the start of a solve from x0: build or refresh whatever the operator lags
///         (anything but kSuccess ends the solve with kLinearSolverFailed)
///     void apply(const Vector& q, Vector& r, PhaseTimes& t);
///         r = H₀⁻¹ q; must map vectors that vanish on fixed DOFs to vectors that vanish on them
///     void update(const Vector& s, const Vector& y);   after each accepted pair, s = Δx, y = Δg
///     std::string name() const;                        for the summary ("L-BFGS(name)")
///     const SparseMatrix* model_hessian() const;
///         lower triangle of a matrix B for the first trial step α₀ = −gᵀp / pᵀBp, or nullptr
///     int factorizations() const;                      cumulative count, for the summary
///
/// Example: a diagonal H₀⁻¹ = diag(d)⁻¹,
///
///     struct DiagonalInverse {
///       Vector d;
///       template <class P> LinearSolverStatus prepare(const P&, const Vector&, PhaseTimes&) {
///         return LinearSolverStatus::kSuccess;
///       }
///       void apply(const Vector& q, Vector& r, PhaseTimes&) { r = q.cwiseQuotient(d); }
///       void update(const Vector&, const Vector&) {}
///       std::string name() const { return "diagonal"; }
///       const SparseMatrix* model_hessian() const { return nullptr; }
///       int factorizations() const { return 0; }
///     };
///     static_assert(InitialInverseHessian<DiagonalInverse, MyObjective>);
template <class Op, class P>
concept InitialInverseHessian =
    requires(Op& op, const Op& cop, const P& objective, const Vector& x, Vector& r, PhaseTimes& t) {
      { op.prepare(objective, x, t) } -> std::same_as<LinearSolverStatus>;
      op.apply(x, r, t);
      op.update(x, x);
      { cop.name() } -> std::convertible_to<std::string>;
      { cop.model_hessian() } -> std::convertible_to<const SparseMatrix*>;
      { cop.factorizations() } -> std::convertible_to<int>;
    };

/// H₀⁻¹ = γ I with γ = sᵀy / yᵀy of the newest pair (1 before the first pair): plain L-BFGS.
class ScaledIdentityInverse {
 public:
  template <class P>
  LinearSolverStatus prepare(const P&, const Vector&, PhaseTimes&) {
    gamma_ = 1.0;
    return LinearSolverStatus::kSuccess;
  }
  void apply(const Vector& q, Vector& r, PhaseTimes&) const { r = gamma_ * q; }
  void update(const Vector& s, const Vector& y) {
    const double yy = y.squaredNorm();
    const double sy = s.dot(y);
    if (yy > 0.0 && sy > 0.0) gamma_ = sy / yy;
  }
  std::string name() const { return "scaled-identity"; }
  const SparseMatrix* model_hessian() const { return nullptr; }
  int factorizations() const { return 0; }

 private:
  double gamma_ = 1.0;
};

/// H₀ = a fixed SPD matrix, factorized once (e.g. M + h²L for L-BFGS-PD). With `components = D`
/// the matrix is n×n and is applied to each of the D interleaved coordinates of the node-major
/// DOF vector (one factorization, D back-solves).
class FixedMatrixInverse {
 public:
  FixedMatrixInverse(SparseMatrix lower, int components = 1,
                     LinearSolverType type = LinearSolverType::kCholmodSupernodal)
      : matrix_(std::move(lower)), components_(components), solver_(type) {}

  /// Replaces the matrix (e.g. after the fixed set changed); refactorized at the next prepare.
  void set_matrix(SparseMatrix lower) {
    matrix_ = std::move(lower);
    factorized_ = false;
  }

  template <class P>
  LinearSolverStatus prepare(const P& objective, const Vector&, PhaseTimes& t) {
    if (matrix_.rows() * components_ != objective.num_dofs()) return LinearSolverStatus::kInvalidInput;
    if (factorized_) return LinearSolverStatus::kSuccess;
    Stopwatch sw;
    const LinearSolverStatus s = solver_.compute(matrix_);
    t.factorization += sw.seconds();
    ++factorizations_;
    factorized_ = s == LinearSolverStatus::kSuccess;
    return s;
  }
  void apply(const Vector& q, Vector& r, PhaseTimes&) {
    if (components_ == 1) {
      solver_.solve(q, r);
      return;
    }
    const Eigen::Index n = matrix_.rows();
    r.resize(q.size());
    Vector qc(n), rc(n);
    for (int c = 0; c < components_; ++c) {
      for (Eigen::Index i = 0; i < n; ++i) qc[i] = q[i * components_ + c];
      solver_.solve(qc, rc);
      for (Eigen::Index i = 0; i < n; ++i) r[i * components_ + c] = rc[i];
    }
  }
  void update(const Vector&, const Vector&) {}
  std::string name() const { return "fixed-matrix"; }

  /// The matrix (lower triangle, one coordinate) and the number of interleaved coordinates it
  /// applies to.
  const SparseMatrix& matrix() const { return matrix_; }
  int components() const { return components_; }
  /// r = A q, the matrix applied to each coordinate of q.
  void multiply(const Vector& q, Vector& r) const {
    r.resize(q.size());
    const Eigen::Index n = matrix_.rows();
    Eigen::Map<const Eigen::MatrixXd> Q(q.data(), components_, n);  // column i: node i's coordinates
    Eigen::Map<Eigen::MatrixXd> R(r.data(), components_, n);
    R.noalias() = Q * matrix_.template selfadjointView<Eigen::Lower>();  // (A Qᵀ)ᵀ, A symmetric
  }
  const SparseMatrix* model_hessian() const { return nullptr; }
  int factorizations() const { return factorizations_; }

 private:
  SparseMatrix matrix_;
  int components_;
  SparseCholesky solver_;
  bool factorized_ = false;
  int factorizations_ = 0;
};

/// When a lagged Hessian is (re)computed at the start of a solve.
enum class HessianRefresh {
  kEverySolve,  ///< at the start point of every solve (default)
  kManual,      ///< only when `refresh()` is called (e.g. at the end of each time step)
};

/// Refreshes of a lagged operator *inside* one solve, on top of `HessianRefresh`: before the
/// next direction, at the current iterate, once `interval` iterations have passed since the
/// last refresh, or once the energy has fallen below (1 − `energy_drop`) × its value at the
/// last refresh. A static problem that starts far from its minimum (UV maps, deformations)
/// needs this: the Hessian of the start describes the minimum poorly. The L-BFGS history is
/// dropped with each refresh. 0 switches a trigger off; both off (the default) is the
/// original's schedule.
struct InSolveRefresh {
  int interval = 0;
  double energy_drop = 0.0;

  bool enabled() const { return interval > 0 || energy_drop > 0.0; }
  /// Whether a refresh is due after `iterations` iterations since the last one, at energy `f`
  /// against `f_at_refresh`.
  bool due(int iterations, double f, double f_at_refresh) const {
    if (iterations == 0) return false;
    return (interval > 0 && iterations >= interval) || (energy_drop > 0.0 && f < (1.0 - energy_drop) * f_at_refresh);
  }
  bool validate(std::string* error) const {
    auto fail = [&](const char* m) {
      if (error) *error = m;
      return false;
    };
    if (interval < 0) return fail("refresh interval must be >= 0");
    if (!(energy_drop >= 0.0 && energy_drop < 1.0)) return fail("refresh energy drop must be in [0, 1)");
    return true;
  }

  /// Every field, named as here.
  OptionRecord record() const {
    OptionRecord r;
    r.add("interval", interval);
    r.add("energy_drop", energy_drop);
    return r;
  }
};

/// Where a solve stands in an `InSolveRefresh` schedule: the iterations since the last refresh
/// and the energy it was made at (the start energy before the first).
class RefreshSchedule {
 public:
  /// Starts the schedule for a new solve.
  void reset() { iterations_ = 0; }
  /// Counts an accepted iteration.
  void advance() { ++iterations_; }
  /// Whether `rule` asks for a refresh now, at energy `f`; if so the schedule restarts at `f`.
  /// Before the first iteration it records `f` as the energy drops are measured from.
  bool due(const InSolveRefresh& rule, double f) {
    if (iterations_ == 0) {
      energy_ = f;
      return false;
    }
    if (!rule.due(iterations_, f, energy_)) return false;
    iterations_ = 0;
    energy_ = f;
    return true;
  }

 private:
  int iterations_ = 0;
  double energy_ = 0.0;
};

/// An operator whose lagged matrix can be recomputed at a given point.
template <class Op, class P>
concept RefreshableOperator = requires(Op& op, const P& objective, const Vector& x, PhaseTimes& t) {
  { op.refresh(objective, x, t) } -> std::same_as<LinearSolverStatus>;
};

/// H₀ = the PSD-projected Hessian at a lagged point, factorized once per refresh (L-BFGS-H).
///
/// With `fallback.enabled`, a refresh whose factorization fails is retried with the diagonal
/// shifted (linear/shifted_factorization.hpp), from unshifted at every refresh; `shift()` is the shift of
/// the current factorization, which every direction built on it records. Every attempt counts
/// as a factorization. When all shifts fail, the refresh returns the failure status.
template <SecondOrderObjective P>
class LaggedHessianInverse {
 public:
  /// @throws std::invalid_argument if `fallback` does not validate.
  explicit LaggedHessianInverse(HessianRefresh refresh = HessianRefresh::kEverySolve,
                                LinearSolverType type = LinearSolverType::kCholmodSupernodal,
                                FallbackOptions fallback = {})
      : refresh_(refresh), solver_(type), fallback_(fallback) {
    std::string error;
    if (!fallback_.validate(&error)) throw std::invalid_argument("LaggedHessianInverse: " + error);
  }

  /// Evaluates and factorizes the Hessian at `x` now.
  LinearSolverStatus refresh(const P& objective, const Vector& x, PhaseTimes& t) {
    {
      Stopwatch sw;
      objective.value_gradient_hessian(x, scratch_, H_);
      t.hessian += sw.seconds();
    }
    Stopwatch sw;
    LinearSolverStatus s;
    shift_ = 0.0;
    if (fallback_.enabled) {
      const detail::ShiftedFactorization f =
          detail::factorize_with_fallback(solver_, H_, analyzed_, fallback_, 0, shifted_, [] { return true; });
      s = f.status;
      shift_ = f.accepted ? f.shift : 0.0;
      factorizations_ += f.factorizations;
    } else {
      s = analyzed_ ? solver_.factorize(H_) : solver_.compute(H_);
      ++factorizations_;
    }
    analyzed_ = true;
    t.factorization += sw.seconds();
    valid_ = s == LinearSolverStatus::kSuccess;
    return s;
  }
  LinearSolverStatus prepare(const P& objective, const Vector& x0, PhaseTimes& t) {
    if (refresh_ == HessianRefresh::kEverySolve || !valid_) return refresh(objective, x0, t);
    return LinearSolverStatus::kSuccess;
  }
  void apply(const Vector& q, Vector& r, PhaseTimes&) { solver_.solve(q, r); }
  void update(const Vector&, const Vector&) {}
  std::string name() const { return "lagged-hessian"; }
  const SparseMatrix* model_hessian() const { return valid_ ? &H_ : nullptr; }
  int factorizations() const { return factorizations_; }
  /// Relative diagonal shift of the current factorization (0: unshifted or none).
  double shift() const { return shift_; }

 private:
  HessianRefresh refresh_;
  SparseCholesky solver_;
  FallbackOptions fallback_;
  double shift_ = 0.0;
  SparseMatrix H_, shifted_;
  Vector scratch_;
  bool analyzed_ = false;
  bool valid_ = false;
  int factorizations_ = 0;
};

/// `LaggedHessianInverse` for `objective`'s type, without spelling it.
template <SecondOrderObjective P>
LaggedHessianInverse<P> make_lagged_hessian_inverse(const P&, HessianRefresh refresh = HessianRefresh::kEverySolve,
                                                    LinearSolverType type = LinearSolverType::kCholmodSupernodal,
                                                    FallbackOptions fallback = {}) {
  return LaggedHessianInverse<P>(refresh, type, fallback);
}

}  // namespace dd_opt
