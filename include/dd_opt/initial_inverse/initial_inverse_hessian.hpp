#pragma once
/// @file
/// Initial inverse-Hessian operators H₀⁻¹ for L-BFGS — the plug DOT is built on — and the
/// concept `InitialInverseHessian` they model.
///
/// `solve_lbfgs` (solvers/lbfgs.hpp) calls `prepare` once at the start of every solve, `apply`
/// inside every two-loop recursion, `update` with every accepted pair (s, y), and reads
/// `model_hessian()` for the quadratic-model first step, and, where the operator has it,
/// `end_solve(iterations)` at the end of every solve (a lagged operator's `HessianRefresh`
/// schedule counts the iterations of its solves). An operator built on a lagged matrix
/// that can be recomputed mid-solve also models `RefreshableOperator`; L-BFGS then honours
/// `LbfgsOptions::in_solve_refresh`. An operator with a `shift()` member (the relative diagonal
/// shift of its current factorization, linear/shifted_factorization.hpp) has it recorded in
/// every iteration built on it. An operator with `long long factor_entries() const` (the entries
/// of the factors one `apply` back-solves with, summed over its solves) has it reported in the
/// summary (`SolverSummary::factor_entries`).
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
#include <cmath>
#include <concepts>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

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

/// `op.factor_entries()` where the operator has that member, else 0.
template <class Op>
long long factor_entries_of(const Op& op) {
  if constexpr (requires { { op.factor_entries() } -> std::convertible_to<long long>; })
    return op.factor_entries();
  else
    return 0;
}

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
    component_q_.resize(n);  // kept: after the first apply, none allocates
    component_r_.resize(n);
    for (int c = 0; c < components_; ++c) {
      for (Eigen::Index i = 0; i < n; ++i) component_q_[i] = q[i * components_ + c];
      solver_.solve(component_q_, component_r_);
      for (Eigen::Index i = 0; i < n; ++i) r[i * components_ + c] = component_r_[i];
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
  /// One back-solve per coordinate, each with the whole factor.
  long long factor_entries() const { return factorized_ ? components_ * solver_.factor_entries() : 0; }

 private:
  SparseMatrix matrix_;
  int components_;
  Vector component_q_, component_r_;
  SparseCholesky solver_;
  bool factorized_ = false;
  int factorizations_ = 0;
};

/// When a lagged operator recomputes and refactorizes its matrix at the start of a solve (its
/// factorization schedule across solves; `InSolveRefresh` adds refreshes inside one). A refresh
/// is due at the start of a solve when the operator holds no valid factorization, when the
/// objective's fixed set differs from the one the factors were made for (factors of another
/// fixed set would move fixed DOFs), or when one of these triggers fires:
///
/// - `period` P > 0: the current factors have served P solves (the solve under way when they
///   were made counts as their first; a `refresh()` between solves makes the next one the first).
///   P = 1 refreshes at the start of every solve, also of one that follows a `refresh()`.
/// - `iteration_growth` r > 0: the previous solve took more than r × the iterations of the first
///   solve on the current factors (at least 1), a sign that the lagged matrix models the problem
///   worse than when it was made. For factors made inside a solve (`InSolveRefresh`), that
///   solve's iterations, those before the refresh included, are the first's.
///
/// Both 0 is the manual schedule: only `refresh()` (e.g. at the end of each time step, as the
/// original DOT does) and the two conditions above refresh. An operator learns the iterations of
/// a solve from its `end_solve(iterations)`, which `solve_lbfgs`, `solve_gsdd` and `solve_aqp`
/// call; under a solver that does not, the growth trigger never fires.
struct HessianRefresh {
  int period = 1;
  double iteration_growth = 0.0;

  static const HessianRefresh kEverySolve;  ///< {1, 0}: at the start point of every solve (the default)
  static const HessianRefresh kManual;      ///< {0, 0}: only when `refresh()` is called

  bool operator==(const HessianRefresh&) const = default;

  bool validate(std::string* error) const {
    auto fail = [&](const char* m) {
      if (error) *error = m;
      return false;
    };
    if (period < 0) return fail("refresh.period must be >= 0");
    if (!(iteration_growth == 0.0 || (iteration_growth >= 1.0 && std::isfinite(iteration_growth))))
      return fail("refresh.iteration_growth must be 0 (off) or finite and >= 1");
    return true;
  }

  /// Every field, named as here.
  OptionRecord record() const {
    OptionRecord r;
    r.add("period", period);
    r.add("iteration_growth", iteration_growth);
    return r;
  }
};
inline constexpr HessianRefresh HessianRefresh::kEverySolve{1, 0.0};
inline constexpr HessianRefresh HessianRefresh::kManual{0, 0.0};

/// A lagged operator's factors as a checkpoint keeps them: the point the lagged matrix was
/// evaluated at and how long the factors have served. An operator restored from it (a refresh
/// at `point`, then the counts) continues its schedule as the saved one would have, bit for
/// bit where the objective's Hessian at a point is the same after the restart (as a time
/// step's is: the masses and the elastic Hessian). An empty `point`: nothing to restore (no
/// valid factors, or factors whose period is over, which the next solve's start refreshes
/// anyway).
struct LaggedFactorState {
  Vector point;
  int solves = 0;             ///< solves begun on the factors
  int first_iterations = -1;  ///< iterations of the first solve on them (-1: none ended yet)
  int last_iterations = -1;   ///< iterations of the latest solve on them
};

/// How long a lagged operator's current factors have served, for its `HessianRefresh`
/// schedule: the solves begun on them, the iterations of the first and of the latest solve on
/// them, the point and the fixed set they were made for. An operator calls `due` in `prepare`,
/// `refreshed` after every refresh and `solve_ended` from its `end_solve`.
class LaggedFactorAge {
 public:
  /// Whether a refresh is due at the start of a solve on `objective` (see `HessianRefresh`),
  /// given whether the operator holds a valid factorization. Counts the solve as one on the
  /// current factors when none is due.
  template <class P>
  bool due(const HessianRefresh& rule, const P& objective, bool valid) {
    in_solve_ = true;
    const bool growth = rule.iteration_growth > 0.0 && first_iterations_ >= 0 &&
                        last_iterations_ > rule.iteration_growth * std::max(first_iterations_, 1);
    const bool is_due = !valid || fixed_set_changed(objective) || period_over(rule) || growth;
    if (!is_due) ++solves_;
    return is_due;
  }
  /// After a refresh at `x` and `objective`'s current fixed set: new factors, serving the
  /// solve under way if there is one.
  template <class P>
  void refreshed(const P& objective, const Vector& x) {
    solves_ = in_solve_ ? 1 : 0;
    first_iterations_ = last_iterations_ = -1;
    point_ = x;
    fixed_.clear();
    if constexpr (HasFixedDofs<P>)
      if (provides_fixed_dofs(objective))
        for (const auto f : objective.fixed_dofs()) fixed_.push_back(f != 0);
  }
  /// At the end of a solve that took `iterations` iterations (nothing if no solve was begun:
  /// one that ended before it prepared the operator).
  void solve_ended(int iterations) {
    if (!in_solve_) return;
    in_solve_ = false;
    if (first_iterations_ < 0) first_iterations_ = iterations;
    last_iterations_ = iterations;
  }
  /// Solves begun on the current factors.
  int solves() const { return solves_; }

  /// The state a restart needs under `rule` for an operator whose factors are `valid` (empty
  /// point where it needs none: invalid factors, or a period that is over, so that the next
  /// solve's start refreshes them anyway).
  LaggedFactorState state(const HessianRefresh& rule, bool valid) const {
    if (!valid || period_over(rule)) return {};
    return {point_, solves_, first_iterations_, last_iterations_};
  }
  /// Restores saved factors: `refresh(state.point, times)` (the operator's refresh), then
  /// their counts. Nothing for an empty point.
  template <class Refresh>
  LinearSolverStatus restore(const LaggedFactorState& state, Refresh&& refresh) {
    if (state.point.size() == 0) return LinearSolverStatus::kSuccess;
    PhaseTimes t;
    const LinearSolverStatus s = refresh(state.point, t);
    solves_ = state.solves;
    first_iterations_ = state.first_iterations;
    last_iterations_ = state.last_iterations;
    return s;
  }

 private:
  /// Whether `rule`'s period asks for new factors at the next solve's start.
  bool period_over(const HessianRefresh& rule) const {
    return rule.period == 1 || (rule.period > 1 && solves_ >= rule.period);
  }

  template <class P>
  bool fixed_set_changed(const P& objective) const {
    if constexpr (HasFixedDofs<P>) {
      if (!provides_fixed_dofs(objective)) return !fixed_.empty();
      const auto& fixed = objective.fixed_dofs();
      return !std::equal(fixed_.begin(), fixed_.end(), fixed.begin(), fixed.end(),
                         [](std::uint8_t a, auto b) { return a == (b != 0); });
    } else {
      return false;
    }
  }

  int solves_ = 0;
  int first_iterations_ = -1, last_iterations_ = -1;
  bool in_solve_ = false;
  Vector point_;                     ///< where the factors' matrix was evaluated
  std::vector<std::uint8_t> fixed_;  ///< 1 for a DOF fixed when the factors were made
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
  /// @throws std::invalid_argument if `refresh` or `fallback` does not validate.
  explicit LaggedHessianInverse(HessianRefresh refresh = HessianRefresh::kEverySolve,
                                LinearSolverType type = LinearSolverType::kCholmodSupernodal,
                                FallbackOptions fallback = {})
      : refresh_(refresh), solver_(type), fallback_(fallback) {
    std::string error;
    if (!refresh_.validate(&error) || !fallback_.validate(&error))
      throw std::invalid_argument("LaggedHessianInverse: " + error);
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
    age_.refreshed(objective, x);
    return s;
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
  void apply(const Vector& q, Vector& r, PhaseTimes&) { solver_.solve(q, r); }
  void update(const Vector&, const Vector&) {}
  std::string name() const { return "lagged-hessian"; }
  const SparseMatrix* model_hessian() const { return valid_ ? &H_ : nullptr; }
  int factorizations() const { return factorizations_; }
  long long factor_entries() const { return valid_ ? solver_.factor_entries() : 0; }
  /// Relative diagonal shift of the current factorization (0: unshifted or none).
  double shift() const { return shift_; }

 private:
  HessianRefresh refresh_;
  LaggedFactorAge age_;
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
