#pragma once
/// @file
/// AQP, the Accelerated Quadratic Proxy of Kovalsky, Galun & Lipman (2016): gradient descent
/// preconditioned by a constant proxy matrix (for distortion energies the rest Laplacian,
/// factorized once), with Nesterov-style momentum.
///
/// Per iteration, from xₖ with the previous step sₖ₋₁ = xₖ − xₖ₋₁:
///
///     θ_eff = min(θ, ½ α_max(xₖ, sₖ₋₁))        α_max: the objective's largest feasible step
///     y     = xₖ + θ_eff sₖ₋₁                    (skipped on the first iteration)
///     p     = −H₀⁻¹ ∇E(y)                        H₀ the proxy (any initial-inverse operator)
///     xₖ₊₁  = y + α p                            the shared line search from y
///
/// with θ = (1 − √(1/κ)) / (1 + √(1/κ)) from an estimate κ of the proxy-preconditioned
/// condition number (κ = 1000 gives θ ≈ 0.939, the published value for symmetric Dirichlet;
/// κ = 100 gives 0.818, for ARAP). Half the feasible step keeps y strictly feasible, so a
/// barrier energy never sees an inverted element at y either.
///
/// y may be uphill of xₖ, and so may the point the line search accepts from it. Such a step is
/// discarded and the iteration redone from xₖ without momentum (the shared loop's function
/// restart, as when the line search from y fails), so E(xₖ₊₁) < E(xₖ) at every iteration:
/// on non-convex energies unrestarted momentum can climb for hundreds of iterations. The
/// stopping test is the shared one, on ∇E(xₖ₊₁), so an AQP iteration costs two gradient
/// evaluations (three when it restarts).
/// With κ = 1 (θ = 0) AQP is proxy-preconditioned (Sobolev) gradient descent.

#include "dd_opt/solvers/descent_loop.hpp"
#include "dd_opt/initial_inverse/initial_inverse_hessian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dd_opt {

struct AqpOptions : SolverOptions {
  /// Estimate κ ≥ 1 of the condition number of the proxy-preconditioned problem.
  double condition_estimate = 1000.0;

  /// θ = (1 − √(1/κ)) / (1 + √(1/κ)).
  double momentum() const {
    const double r = std::sqrt(1.0 / condition_estimate);
    return (1.0 - r) / (1.0 + r);
  }

  bool validate(std::string* error) const {
    if (!SolverOptions::validate(error)) return false;
    if (!(condition_estimate >= 1.0) || !std::isfinite(condition_estimate)) {
      if (error) *error = "condition_estimate must be finite and >= 1";
      return false;
    }
    return true;
  }

  /// `SolverOptions::record()` and κ, named as here.
  OptionRecord record() const {
    OptionRecord r = SolverOptions::record();
    r.add("condition_estimate", condition_estimate);
    return r;
  }
};

namespace detail {
template <Objective P, class Op>
class AqpDirection {
 public:
  AqpDirection(Op& op, const AqpOptions& options) : op_(op), theta_(options.momentum()) {}

  void begin(const P& objective, const Vector& x, const Vector&, PhaseTimes& t) {
    previous_step_.resize(0);
    prepare_status_ = op_.prepare(objective, x, t);
  }

  bool extrapolate(const P& objective, const Vector& x, Vector& y, PhaseTimes& t) {
    if (previous_step_.size() == 0 || theta_ <= 0.0) return false;
    Stopwatch sw;
    double theta = theta_;
    if constexpr (HasStepBound<P>)
      if (bounds_steps(objective)) theta = std::min(theta, 0.5 * objective.max_feasible_step(x, previous_step_));
    if (!(theta > 0.0)) return false;
    y = x + theta * previous_step_;
    t.direction += sw.seconds();
    return true;
  }

  DirectionStatus direction(const P&, const Vector&, double, const Vector& g, Vector& p, PhaseTimes& t) {
    if (prepare_status_ != LinearSolverStatus::kSuccess)
      return {false, TerminationType::kLinearSolverFailed,
              "AQP proxy (" + op_.name() + "): " + std::string(to_string(prepare_status_))};
    Stopwatch sw;
    minus_g_ = -g;
    op_.apply(minus_g_, p, t);
    if (!(g.dot(p) < 0.0)) p = -g;  // a proxy that is not SPD on this subspace
    t.direction += sw.seconds();
    return {};
  }

  void accepted(const Vector& s, const Vector&) { previous_step_ = s; }

  bool restart() {
    if (previous_step_.size() == 0) return false;
    previous_step_.resize(0);
    return true;
  }

 private:
  Op& op_;
  double theta_;
  Vector previous_step_, minus_g_;
  LinearSolverStatus prepare_status_ = LinearSolverStatus::kNotAnalyzed;
};
}  // namespace detail

/// Minimizes `objective` from `x` (overwritten) by AQP with proxy inverse `op` (an initial
/// inverse-Hessian operator of initial_inverse_hessian.hpp, typically `FixedMatrixInverse`
/// of the rest Laplacian, factorized once and kept across solves).
template <Objective P, class Op>
SolverSummary solve_aqp(const P& objective, Vector& x, Op& op, const AqpOptions& options = {},
                        std::string name = "aqp") {
  SolverSummary summary;
  summary.solver = name;
  summary.options = options.record();
  if (!validate_solve(options, objective, x, summary)) return summary;
  const int factorizations_before = op.factorizations();
  detail::AqpDirection<P, Op> strategy(op, options);
  summary = run_descent_loop(objective, x, strategy, options, std::move(name));
  if constexpr (requires { op.end_solve(summary.iterations); }) op.end_solve(summary.iterations);
  summary.factorizations = op.factorizations() - factorizations_before;
  summary.factor_entries = factor_entries_of(op);
  summary.options = options.record();
  return summary;
}

}  // namespace dd_opt
