#pragma once
/// @file
/// The iteration shared by every line-search method (PN, the L-BFGS family, DOT): evaluate,
/// test for convergence, ask a *direction strategy* for a search direction, line-search along
/// it, record, call back. Solvers differ only in their strategy, so stopping, line search,
/// records, timings and failure handling are the same for all of them — comparisons are fair.
///
/// A direction strategy `S` provides:
///
///     void begin(const P& objective, const Vector& x, const Vector& g, PhaseTimes& t);
///     DirectionStatus direction(const P& objective, const Vector& x, double f, const Vector& g,
///                               Vector& p, PhaseTimes& t);      // fills p and p's initial step
///     void accepted(const Vector& s, const Vector& y);            // s = x⁺ − x, y = g⁺ − g
///     bool restart();   // drop any history; true if a fresh direction may differ (retry)
///
/// and optionally, for accelerated (momentum) methods such as AQP:
///
///     bool extrapolate(const P& objective, const Vector& x, Vector& y, PhaseTimes& t);
///
/// which may move the line search's base point from x to a feasible y (returning true); the
/// direction is then computed, and the line search run, at y, and the accepted point is
/// y + α p. A retry after `restart()` starts from x again, and an extrapolated iteration that
/// lowers neither the energy nor the gradient norm calls `restart()` (dropping the momentum)
/// instead of counting towards the stall test.

#include "dd_opt/line_search/backtracking.hpp"
#include "dd_opt/objective/objective.hpp"
#include "dd_opt/solvers/summary.hpp"
#include "dd_opt/stopping/characteristic_norm.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <string>

namespace dd_opt {

/// What a callback returns after each iteration.
enum class CallbackResult { kContinue, kAbort, kStopSuccess };

/// Called after every iteration with its record and the current point.
using IterationCallback = std::function<CallbackResult(const IterationRecord&, const Vector& x)>;

/// Options shared by every line-search solver.
struct SolverOptions {
  StoppingCriteria stopping;
  LineSearchOptions line_search;
  IterationCallback callback;   ///< optional; solvers never print
  bool keep_records = true;     ///< store every IterationRecord in the summary

  bool validate(std::string* error) const { return stopping.validate(error) && line_search.validate(error); }
};

/// Result of a strategy's direction computation.
struct DirectionStatus {
  bool ok = true;
  TerminationType failure = TerminationType::kLinearSolverFailed;  ///< meaningful when !ok
  std::string message;
  double initial_step = 1.0;  ///< line search start step for this direction
};

namespace detail {
template <class S, class P>
concept ExtrapolatingStrategy = requires(S& s, const P& p, const Vector& x, Vector& y, PhaseTimes& t) {
  { s.extrapolate(p, x, y, t) } -> std::convertible_to<bool>;
};

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
 private:
  std::chrono::steady_clock::time_point start_;
};
/// Checks a solve's options and the size of `x`. On failure the summary says why (termination
/// kInvalidOptions) and the result is false.
template <class Options, Objective P>
bool validate_solve(const Options& options, const P& objective, const Vector& x, SolverSummary& summary) {
  std::string error;
  if (!options.validate(&error)) {
    summary.termination = TerminationType::kInvalidOptions;
    summary.message = error;
    return false;
  }
  if (x.size() != objective.num_dofs()) {
    summary.termination = TerminationType::kInvalidOptions;
    summary.message = "x has " + std::to_string(x.size()) + " entries, the objective " +
                      std::to_string(objective.num_dofs());
    return false;
  }
  return true;
}

/// Evaluates the starting point into `g` and records it in the summary: initial and final
/// energy and gradient norm, the gradient target, and records[0]. Returns the energy.
template <Objective P>
double record_start(const P& objective, const Vector& x, const StoppingCriteria& stopping, Vector& g,
                    SolverSummary& summary) {
  double f;
  {
    Stopwatch sw;
    f = objective.value_gradient(x, g);
    summary.time.gradient += sw.seconds();
  }
  summary.initial_energy = summary.final_energy = f;
  summary.initial_gradient_norm = summary.final_gradient_norm = g.norm();
  summary.gradient_target = stopping.target(summary.initial_gradient_norm);
  IterationRecord start;
  start.energy = f;
  start.gradient_norm = summary.initial_gradient_norm;
  summary.records.push_back(start);
  return f;
}
}  // namespace detail

/// Runs the shared loop from `x` (overwritten with the result).
template <Objective P, class Strategy>
SolverSummary run_descent_loop(const P& objective, Vector& x, Strategy& strategy, const SolverOptions& options,
                               std::string solver_name) {
  SolverSummary summary;
  summary.solver = std::move(solver_name);
  if (!detail::validate_solve(options, objective, x, summary)) return summary;
  detail::Stopwatch total;
  Vector g, g_new, x_new, p;
  Vector y, g_y;  // extrapolated base point and its gradient (accelerated strategies only)
  double f = detail::record_start(objective, x, options.stopping, g, summary);
  if (!std::isfinite(f) || !g.allFinite()) {
    summary.termination = TerminationType::kNonFiniteValue;
    summary.message = "the energy or gradient at the starting point is not finite";
    summary.time.total = total.seconds();
    return summary;
  }
  strategy.begin(objective, x, g, summary.time);

  const StoppingCriteria& stop = options.stopping;
  summary.termination = TerminationType::kMaxIterations;
  summary.message = "reached max_iterations = " + std::to_string(stop.max_iterations);
  auto converged = [&](int iterations, double gnorm) {
    return iterations >= stop.min_iterations && gnorm <= summary.gradient_target;
  };
  if (converged(0, summary.initial_gradient_norm)) {
    summary.termination = TerminationType::kConverged;
    summary.message = "the starting point meets the gradient target";
  }
  int stalled = 0;  // consecutive iterations that changed neither f nor ‖g‖
  constexpr int kMaxStalled = 3;
  for (int it = 1; it <= stop.max_iterations && summary.termination == TerminationType::kMaxIterations; ++it) {
    detail::Stopwatch iteration_time;
    IterationRecord rec;
    rec.iteration = it;
    PhaseTimes& t = rec.time;

    // The line search's base point: x, or the strategy's extrapolation of it.
    const Vector* base = &x;
    const Vector* base_g = &g;
    double base_f = f;
    if constexpr (detail::ExtrapolatingStrategy<Strategy, P>) {
      if (strategy.extrapolate(objective, x, y, t)) {
        detail::Stopwatch sw;
        const double fy = objective.value_gradient(y, g_y);
        t.gradient += sw.seconds();
        if (std::isfinite(fy) && g_y.allFinite()) {
          base = &y;
          base_g = &g_y;
          base_f = fy;
        }
      }
    }
    DirectionStatus dir = strategy.direction(objective, *base, base_f, *base_g, p, t);
    LineSearchResult ls;
    if (dir.ok) {
      detail::Stopwatch sw;
      ls = backtracking_line_search(objective, *base, base_f, *base_g, p, dir.initial_step, options.line_search, x_new);
      t.line_search += sw.seconds();
      rec.line_search_evaluations += ls.evaluations;
      // A direction that is not descent, or along which no step is accepted, gets one retry
      // from x with the strategy's history dropped.
      if (!ls.ok() && ls.status != LineSearchStatus::kNoFeasibleStep && strategy.restart()) {
        rec.restarted = true;
        ++summary.restarts;
        base = &x;
        base_g = &g;
        base_f = f;
        dir = strategy.direction(objective, x, f, g, p, t);
        if (dir.ok) {
          detail::Stopwatch sw2;
          ls = backtracking_line_search(objective, x, f, g, p, dir.initial_step, options.line_search, x_new);
          t.line_search += sw2.seconds();
          rec.line_search_evaluations += ls.evaluations;
        }
      }
    }
    summary.line_search_evaluations += rec.line_search_evaluations;
    if (!dir.ok) {
      summary.termination = dir.failure;
      summary.message = dir.message;
      summary.iterations = it - 1;
      break;
    }
    if (!ls.ok()) {
      summary.termination = TerminationType::kLineSearchFailed;
      summary.message = ls.message;
      summary.iterations = it - 1;
      break;
    }
    rec.directional_derivative = base_g->dot(p);
    double f_new;
    {
      detail::Stopwatch sw;
      f_new = objective.value_gradient(x_new, g_new);
      t.gradient += sw.seconds();
    }
    if (!std::isfinite(f_new) || !g_new.allFinite()) {
      summary.termination = TerminationType::kNonFiniteValue;
      summary.message = "the gradient at an accepted point is not finite";
      summary.iterations = it - 1;
      break;
    }
    {
      detail::Stopwatch sw;
      strategy.accepted(x_new - x, g_new - g);
      t.direction += sw.seconds();
    }
    rec.step = ls.step;
    rec.step_norm = base == &x ? ls.step * p.norm() : (x_new - x).norm();
    const bool progress = f_new < f || g_new.squaredNorm() < g.squaredNorm();
    if (progress)
      stalled = 0;
    else if (base != &x)
      strategy.restart();  // an extrapolation that overshot: drop the momentum, not a stall
    else
      ++stalled;
    x.swap(x_new);
    g.swap(g_new);
    f = f_new;
    rec.energy = f;
    rec.gradient_norm = g.norm();
    t.total = iteration_time.seconds();
    summary.iterations = it;
    summary.final_energy = f;
    summary.final_gradient_norm = rec.gradient_norm;
    summary.time += t;
    if (options.keep_records) summary.records.push_back(rec);
    if (converged(it, rec.gradient_norm)) {
      summary.termination = TerminationType::kConverged;
      summary.message = "gradient norm below target";
    } else if (stalled >= kMaxStalled) {
      summary.termination = TerminationType::kStalled;
      summary.message = "no progress in " + std::to_string(kMaxStalled) +
                        " iterations: the gradient target is below the rounding floor of this problem";
    }
    if (options.callback) {
      const CallbackResult r = options.callback(rec, x);
      if (r == CallbackResult::kAbort) {
        summary.termination = TerminationType::kUserAbort;
        summary.message = "stopped by the callback";
      } else if (r == CallbackResult::kStopSuccess) {
        summary.termination = TerminationType::kUserSuccess;
        summary.message = "the callback declared success";
      }
    }
  }
  summary.time.total = total.seconds();
  // Per-iteration phase times are summed above; the start-up evaluation is in time.gradient.
  return summary;
}

}  // namespace dd_opt
