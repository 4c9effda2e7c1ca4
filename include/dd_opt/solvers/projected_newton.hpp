#pragma once
/// @file
/// Projected Newton (PN): each iteration assembles the PSD-projected Hessian at the current
/// point, factorizes it (symbolic analysis once per solve), and steps along p = −H⁻¹g with the
/// shared line search from α = 1.

#include "dd_opt/linear/sparse_cholesky.hpp"
#include "dd_opt/solvers/descent_loop.hpp"

namespace dd_opt {

struct ProjectedNewtonOptions : SolverOptions {
  LinearSolverType linear_solver = LinearSolverType::kCholmodSupernodal;
};

namespace detail {
template <SecondOrderObjective P>
class NewtonDirection {
 public:
  explicit NewtonDirection(LinearSolverType type) : solver_(type) {}
  void begin(const P& objective, const Vector&, const Vector&, PhaseTimes& t) {
    Stopwatch sw;
    H_ = objective.hessian_pattern();
    analyzed_ = solver_.analyze(H_) == LinearSolverStatus::kSuccess;
    t.factorization += sw.seconds();
  }
  DirectionStatus direction(const P& objective, const Vector& x, double, const Vector& g, Vector& p, PhaseTimes& t) {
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
  int factorizations = 0;

 private:
  SparseCholesky solver_;
  SparseMatrix H_;
  Vector scratch_;
  bool analyzed_ = false;
};
}  // namespace detail

/// Minimizes `objective` from `x` (overwritten with the result) by projected Newton.
template <SecondOrderObjective P>
SolverSummary solve_projected_newton(const P& objective, Vector& x, const ProjectedNewtonOptions& options = {}) {
  detail::NewtonDirection<P> strategy(options.linear_solver);
  SolverSummary summary = run_descent_loop(objective, x, strategy, options, "PN");
  summary.factorizations = strategy.factorizations;
  return summary;
}

}  // namespace dd_opt
