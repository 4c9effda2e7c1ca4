#pragma once
/// @file
/// The iteration shared by every line-search method (PN, the L-BFGS family, DOT): evaluate,
/// test for convergence, ask a *direction strategy* for a search direction, line-search along
/// it, record, call back. Solvers differ only in their strategy, so stopping, line search,
/// records, timings and failure handling are the same for all of them — comparisons are fair.
///
/// A direction strategy models `DirectionStrategy` (below) and optionally, for accelerated (momentum) methods such as AQP:
///
///     bool extrapolate(const P& objective, const Vector& x, Vector& y, PhaseTimes& t);
///
/// which may move the line search's base point from x to a feasible y (returning true); the
/// direction is then computed, and the line search run, at y, and the accepted point is
/// y + α p. An extrapolated iteration whose accepted point is not below E(x) is discarded: the
/// momentum is dropped (`restart()`) and the iteration redone from x — the function restart of
/// O'Donoghue & Candès (2015) — so every method of this loop decreases the energy at every
/// iteration, accelerated or not. Without it a momentum step on a non-convex energy can trade
/// energy for gradient norm iteration after iteration and climb.
///
/// At most one retry from x is made per iteration, after either that restart or a failed line
/// search (a direction that is not descent, or no acceptable step) with the history dropped.

#include "dd_opt/line_search/backtracking.hpp"
#include "dd_opt/objective/objective.hpp"
#include "dd_opt/solvers/solve_book.hpp"
#include "dd_opt/solvers/summary.hpp"
#include "dd_opt/stopping/characteristic_norm.hpp"

#include <cmath>
#include <string>

namespace dd_opt {

/// Options shared by every line-search solver.
struct SolverOptions {
  StoppingCriteria stopping;
  LineSearchOptions line_search;
  IterationCallback callback;   ///< optional; solvers never print
  bool keep_records = true;     ///< store every IterationRecord in the summary

  bool validate(std::string* error) const { return stopping.validate(error) && line_search.validate(error); }

  /// Every field, named as in the structs (the callback as whether one is set): what a
  /// solve records in `SolverSummary::options`.
  OptionRecord record() const {
    OptionRecord r;
    r.add_group("stopping", stopping.record());
    r.add_group("line_search", line_search.record());
    r.add("callback", static_cast<bool>(callback));
    r.add("keep_records", keep_records);
    return r;
  }
};

/// Result of a strategy's direction computation.
struct DirectionStatus {
  bool ok = true;
  TerminationType failure = TerminationType::kLinearSolverFailed;  ///< meaningful when !ok
  std::string message;
  double initial_step = 1.0;  ///< line search start step for this direction
  /// How the direction was obtained (linear/shifted_factorization.hpp), copied into the iteration's record:
  /// the relative diagonal shift of its matrix (0: none), and whether it is the fallback −g.
  double hessian_shift = 0.0;
  bool gradient_descent = false;
  int krylov_iterations = 0;  ///< PCG steps the direction took (linear/krylov.hpp), 0: none
};

/// A direction strategy for objectives of type `P`, what `run_descent_loop` asks for a direction:
///
///     void begin(const P& objective, const Vector& x, const Vector& g, PhaseTimes& t);
///         at the start point of a solve (a lagged operator refreshes here)
///     DirectionStatus direction(const P& objective, const Vector& x, double f, const Vector& g,
///                               Vector& p, PhaseTimes& t);
///         fills p (a descent direction, gᵀp < 0) and the line search's first step; !ok ends the
///         solve with the status's failure and message
///     void accepted(const Vector& s, const Vector& y);   s = x⁺ − x, y = g⁺ − g
///     bool restart();   drops any history; true if a fresh direction may differ (worth a retry)
///
/// Example: steepest descent,
///
///     struct SteepestDescent {
///       template <class P> void begin(const P&, const Vector&, const Vector&, PhaseTimes&) {}
///       template <class P>
///       DirectionStatus direction(const P&, const Vector&, double, const Vector& g, Vector& p, PhaseTimes&) {
///         p = -g;
///         return {};
///       }
///       void accepted(const Vector&, const Vector&) {}
///       bool restart() { return false; }
///     };
///     SteepestDescent strategy;
///     SolverSummary summary = run_descent_loop(objective, x, strategy, SolverOptions{}, "steepest-descent");
template <class S, class P>
concept DirectionStrategy =
    requires(S& strategy, const P& objective, const Vector& x, double f, Vector& p, PhaseTimes& t) {
      strategy.begin(objective, x, x, t);
      { strategy.direction(objective, x, f, x, p, t) } -> std::same_as<DirectionStatus>;
      strategy.accepted(x, x);
      { strategy.restart() } -> std::convertible_to<bool>;
    };

namespace detail {
template <class S, class P>
concept ExtrapolatingStrategy = requires(S& s, const P& p, const Vector& x, Vector& y, PhaseTimes& t) {
  { s.extrapolate(p, x, y, t) } -> std::convertible_to<bool>;
};

}  // namespace detail

/// Runs the shared loop from `x` (overwritten with the result).
template <Objective P, DirectionStrategy<P> Strategy>
SolverSummary run_descent_loop(const P& objective, Vector& x, Strategy& strategy, const SolverOptions& options,
                               std::string solver_name) {
  SolveBook book(std::move(solver_name), options.stopping, options.callback, options.keep_records);
  if (!validate_solve(options, objective, x, book.summary)) return book.summary;
  Vector g, g_new, x_new, p;
  Vector y, g_y;  // extrapolated base point and its gradient (accelerated strategies only)
  Vector step, gradient_change;  // s = x⁺ − x and g⁺ − g, kept so that they are not reallocated each iteration
  double f;
  if (!book.start(objective, x, g, f)) return book.finish();
  strategy.begin(objective, x, g, book.summary.time);

  for (int it = 1; book.running(it); ++it) {
    Stopwatch iteration_time;
    IterationRecord rec;
    rec.iteration = it;
    PhaseTimes& t = rec.time;

    // The line search's base point: x, or the strategy's extrapolation of it.
    const Vector* base = &x;
    const Vector* base_g = &g;
    double base_f = f;
    if constexpr (detail::ExtrapolatingStrategy<Strategy, P>) {
      if (strategy.extrapolate(objective, x, y, t)) {
        Stopwatch sw;
        const double fy = objective.value_gradient(y, g_y);
        t.gradient += sw.seconds();
        if (std::isfinite(fy) && g_y.allFinite()) {
          base = &y;
          base_g = &g_y;
          base_f = fy;
        }
      }
    }
    DirectionStatus dir;
    LineSearchResult ls;
    double f_new = 0.0;
    bool finite = true;
    for (bool retried = false;; retried = true) {
      dir = strategy.direction(objective, *base, base_f, *base_g, p, t);
      if (dir.ok) {
        Stopwatch sw;
        ls = backtracking_line_search(objective, *base, base_f, *base_g, p, dir.initial_step, options.line_search,
                                      x_new, &g_new);  // g_new: the gradient at the accepted point
        // The evaluation that gave the accepted point's gradient is the iteration's gradient.
        t.line_search += sw.seconds() - ls.accepted_gradient_seconds;
        t.gradient += ls.accepted_gradient_seconds;
        rec.line_search_evaluations += ls.evaluations;
      }
      if (dir.ok && ls.ok()) {
        if (ls.gradient_evaluated) {
          f_new = ls.value;
        } else {
          Stopwatch sw;
          f_new = objective.value_gradient(x_new, g_new);
          t.gradient += sw.seconds();
        }
        finite = std::isfinite(f_new) && g_new.allFinite();
      }
      // Retry from x, with the strategy's history dropped, when the line search failed for a
      // reason other than infeasibility, or when an extrapolated step ended uphill of x.
      const bool search_failed = dir.ok && !ls.ok() && ls.status != LineSearchStatus::kNoFeasibleStep;
      const bool uphill = dir.ok && ls.ok() && finite && base != &x && !(f_new < f);
      if (retried || !(search_failed || uphill) || !strategy.restart()) break;
      rec.restarted = true;
      ++book.summary.restarts;
      base = &x;
      base_g = &g;
      base_f = f;
    }
    if (!dir.ok) {
      book.fail(it, rec, iteration_time.seconds(), dir.failure, dir.message);
      break;
    }
    if (!ls.ok()) {
      book.fail(it, rec, iteration_time.seconds(), TerminationType::kLineSearchFailed, ls.message);
      break;
    }
    rec.directional_derivative = base_g->dot(p);
    if (!finite) {
      book.fail(it, rec, iteration_time.seconds(), TerminationType::kNonFiniteValue,
                "the gradient at an accepted point is not finite");
      break;
    }
    {
      Stopwatch sw;
      step = x_new - x;
      gradient_change = g_new - g;
      strategy.accepted(step, gradient_change);
      t.direction += sw.seconds();
    }
    rec.step = ls.step;
    rec.hessian_shift = dir.hessian_shift;
    rec.gradient_descent = dir.gradient_descent;
    rec.krylov_iterations = dir.krylov_iterations;
    if (dir.hessian_shift > 0.0) ++book.summary.regularized_iterations;
    if (dir.gradient_descent) ++book.summary.gradient_descent_iterations;
    rec.step_norm = base == &x ? ls.step * p.norm() : (x_new - x).norm();
    const bool stalled = book.stalled(f_new < f || g_new.squaredNorm() < g.squaredNorm());
    x.swap(x_new);
    g.swap(g_new);
    f = f_new;
    if (!book.record(rec, f, g.norm(), iteration_time.seconds()) && stalled) book.stop_stalled("iterations");
    book.notify(rec, x);
  }
  // Per-iteration phase times are summed by the book; the start-up evaluation is in time.gradient.
  return book.finish();
}

}  // namespace dd_opt
