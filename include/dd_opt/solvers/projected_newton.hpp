#pragma once
/// @file
/// Projected Newton (PN): each iteration assembles the PSD-projected Hessian at the current
/// point, factorizes it (symbolic analysis once per solve), and steps along p = −H⁻¹g with the
/// shared line search from α = 1.
///
/// With `fallback.enabled` (linear/shifted_factorization.hpp) a factorization that fails, or a direction
/// that is not a descent direction (gᵀp ≥ 0), is retried with the Hessian's diagonal raised by
/// a geometrically growing relative shift (regularized Newton), and if every shift fails the
/// iteration steps along −g (gradient descent). Each iteration's shift or −g is in its record,
/// and the summary counts both. This is what lets PN minimize an energy whose Hessian (exact,
/// or projected but only semi-definite) is not positive definite everywhere; without it PN ends
/// with `kLinearSolverFailed` at the first such Hessian.

#include "dd_opt/linear/sparse_cholesky.hpp"
#include "dd_opt/solvers/descent_loop.hpp"
#include "dd_opt/linear/shifted_factorization.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace dd_opt {

struct ProjectedNewtonOptions : SolverOptions {
  LinearSolverType linear_solver = LinearSolverType::kCholmodSupernodal;
  FallbackOptions fallback;  ///< off by default: a failed factorization ends the solve

  bool validate(std::string* error) const { return SolverOptions::validate(error) && fallback.validate(error); }

  /// `SolverOptions::record()`, the linear solver and the fallback chain, named as here.
  OptionRecord record() const {
    OptionRecord r = SolverOptions::record();
    r.add("linear_solver", dd_opt::to_string(linear_solver));
    r.add_group("fallback", fallback.record());
    return r;
  }
};

namespace detail {
template <SecondOrderObjective P>
class NewtonDirection {
 public:
  explicit NewtonDirection(LinearSolverType type, FallbackOptions fallback = {})
      : solver_(type), fallback_(fallback) {}
  void begin(const P& objective, const Vector&, const Vector&, PhaseTimes& t) {
    Stopwatch sw;
    H_ = objective.hessian_pattern();
    analyzed_ = solver_.analyze(H_) == LinearSolverStatus::kSuccess;
    start_level_ = 0;
    t.factorization += sw.seconds();
  }
  DirectionStatus direction(const P& objective, const Vector& x, double, const Vector& g, Vector& p, PhaseTimes& t) {
    if (fallback_.enabled) return fallback_direction(objective, x, g, p, t);
    DirectionStatus status;
    if (!analyzed_) return {false, TerminationType::kLinearSolverFailed, "symbolic analysis failed"};
    {
      Stopwatch sw;
      objective.value_gradient_hessian(x, scratch_, H_);
      t.hessian += sw.seconds();
    }
    {
      Stopwatch sw;
      const LinearSolverStatus s = solver_.factorize(H_);
      t.factorization += sw.seconds();
      ++factorizations;
      if (s != LinearSolverStatus::kSuccess)
        return {false, TerminationType::kLinearSolverFailed, "factorization failed: " + std::string(to_string(s))};
    }
    Stopwatch sw;
    const LinearSolverStatus s = solver_.solve(-g, p);
    t.direction += sw.seconds();
    if (s != LinearSolverStatus::kSuccess)
      return {false, TerminationType::kLinearSolverFailed, "back-solve failed: " + std::string(to_string(s))};
    return status;
  }
  void accepted(const Vector&, const Vector&) {}
  bool restart() { return false; }
  long long factor_entries() const { return solver_.factor_entries(); }
  int factorizations = 0;

 private:
  /// Newton → regularized Newton → gradient descent (see the file comment).
  DirectionStatus fallback_direction(const P& objective, const Vector& x, const Vector& g, Vector& p, PhaseTimes& t) {
    DirectionStatus status;
    std::string why = "symbolic analysis failed";
    if (analyzed_) {
      {
        Stopwatch sw;
        objective.value_gradient_hessian(x, scratch_, H_);
        t.hessian += sw.seconds();
      }
      LinearSolverStatus solve_status = LinearSolverStatus::kSuccess;
      auto descent = [&] {
        Stopwatch sw;
        solve_status = solver_.solve(-g, p);
        t.direction += sw.seconds();
        return solve_status == LinearSolverStatus::kSuccess && g.dot(p) < 0.0;
      };
      Stopwatch sw;
      const ShiftedFactorization f =
          factorize_with_fallback(solver_, H_, true, fallback_, start_level_, shifted_, descent);
      t.factorization += sw.seconds();
      factorizations += f.factorizations;
      if (f.accepted) {
        // The next iteration starts one level below the shift that worked: a Hessian that needed
        // a shift here likely needs a similar one there, and starting unshifted would cost a
        // failed factorization per level every iteration; lowering it after every success
        // returns to pure Newton steps (and their quadratic convergence) once the Hessian is
        // positive definite again, as near a minimum.
        start_level_ = std::max(0, f.level - 1);
        status.hessian_shift = f.shift;
        return status;
      }
      start_level_ = 0;
      why = f.status != LinearSolverStatus::kSuccess ? "factorization failed: " + std::string(to_string(f.status))
            : solve_status != LinearSolverStatus::kSuccess ? "back-solve failed: " + std::string(to_string(solve_status))
                                                           : std::string("not a descent direction");
      if (f.level > 0) {
        char buf[96];
        std::snprintf(buf, sizeof buf, " (with a diagonal shift up to %.1e)", f.shift);
        why += buf;
      }
    }
    if (!fallback_.gradient_descent_last) return {false, TerminationType::kLinearSolverFailed, why};
    // Steepest descent, from the Cauchy step −gᵀg / gᵀHg along the (unshifted) Hessian where it
    // curves upwards along g, else from a step of unit length: the line search backtracks and is
    // clamped to the feasible step either way.
    Stopwatch sw;
    p = -g;
    status.gradient_descent = true;
    const double gg = g.squaredNorm();
    double curvature = 0.0;
    if (analyzed_) {
      symmetric_lower_multiply(H_, g, Hg_);
      curvature = g.dot(Hg_);
    }
    status.initial_step = curvature > 0.0 && std::isfinite(curvature) ? gg / curvature : 1.0 / std::sqrt(gg);
    t.direction += sw.seconds();
    return status;
  }

  SparseCholesky solver_;
  FallbackOptions fallback_;
  SparseMatrix H_, shifted_;
  Vector scratch_, Hg_;
  bool analyzed_ = false;
  int start_level_ = 0;  ///< shift level the next fallback factorization starts from
};
}  // namespace detail

/// Minimizes `objective` from `x` (overwritten with the result) by projected Newton.
template <SecondOrderObjective P>
SolverSummary solve_projected_newton(const P& objective, Vector& x, const ProjectedNewtonOptions& options = {},
                                     std::string name = "PN") {
  std::string error;
  if (!options.validate(&error)) return invalid_options_summary(std::move(name), std::move(error), options.record());
  detail::NewtonDirection<P> strategy(options.linear_solver, options.fallback);
  SolverSummary summary = run_descent_loop(objective, x, strategy, options, std::move(name));
  summary.factorizations = strategy.factorizations;
  summary.factor_entries = strategy.factor_entries();
  summary.options = options.record();
  return summary;
}

}  // namespace dd_opt
