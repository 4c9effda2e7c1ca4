#pragma once
/// @file
/// The bookkeeping every iterative solve shares, whatever its iteration is (the line-search
/// loop of descent_loop.hpp, GSDD's sweeps, the ADMM solvers of the problems): option and size
/// validation, the evaluation and record of the start point, the iteration cap, the gradient
/// test, per-iteration records and phase times, termination reasons and the user's callback.
/// A solver written on `SolveBook` reports exactly like every other one, so their summaries
/// compare field by field.
///
/// The shape of a solve:
///
///     SolveBook book("name", options.stopping, options.callback, options.keep_records);
///     if (!validate_solve(options, objective, x, book.summary)) return book.summary;
///     Vector g; double f;
///     if (!book.start(objective, x, g, f)) return book.finish();
///     for (int it = 1; book.running(it); ++it) {
///       Stopwatch iteration_time;
///       IterationRecord rec; rec.iteration = it;
///       ... a failure:  book.fail(it, rec, iteration_time.seconds(), why, message); break;
///       ... accepted:   x, g, f updated;
///       if (!book.record(rec, f, g.norm(), iteration_time.seconds()) && solver_specific_stop)
///         book.stop(reason, message);
///       book.notify(rec, x);
///     }
///     return book.finish();

#include "dd_opt/core/timing.hpp"
#include "dd_opt/core/types.hpp"
#include "dd_opt/objective/objective.hpp"
#include "dd_opt/solvers/summary.hpp"
#include "dd_opt/stopping/characteristic_norm.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>

namespace dd_opt {

/// What a callback returns after each iteration.
enum class CallbackResult { kContinue, kAbort, kStopSuccess };

/// Called after every iteration with its record and the current point.
using IterationCallback = std::function<CallbackResult(const IterationRecord&, const Vector& x)>;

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

/// The summary of one solve under construction (see the file comment). The wall clock of the
/// solve runs from construction to `finish()`.
class SolveBook {
 public:
  SolveBook(std::string solver, const StoppingCriteria& stopping, const IterationCallback& callback,
            bool keep_records)
      : stopping_(stopping), callback_(callback), keep_records_(keep_records) {
    summary.solver = std::move(solver);
  }

  SolverSummary summary;

  /// Evaluates the start point into `f`, `g`; records it (initial = final energy and gradient
  /// norm, the gradient target, records[0]); sets the termination to kMaxIterations, or to
  /// kConverged when the start already meets the target. False (kNonFiniteValue, the message
  /// naming which) when the start point, energy, gradient or its norm, or the gradient target is
  /// not finite.
  template <Objective P>
  bool start(const P& objective, const Vector& x, Vector& g, double& f) {
    {
      Stopwatch sw;
      f = objective.value_gradient(x, g);
      summary.time.gradient += sw.seconds();
    }
    summary.initial_energy = summary.final_energy = f;
    previous_energy_ = f;
    summary.initial_gradient_norm = summary.final_gradient_norm = g.norm();
    summary.gradient_target = stopping_.target(summary.initial_gradient_norm);
    IterationRecord first;
    first.energy = f;
    first.gradient_norm = summary.initial_gradient_norm;
    summary.records.push_back(first);
    if (!x.allFinite()) {
      stop(TerminationType::kNonFiniteValue, "the starting point is not finite");
      return false;
    }
    if (!std::isfinite(f)) {
      stop(TerminationType::kNonFiniteValue, "the energy at the starting point is not finite (" + figure(f) + ")");
      return false;
    }
    if (!g.allFinite()) {
      stop(TerminationType::kNonFiniteValue, "the gradient at the starting point is not finite");
      return false;
    }
    if (!std::isfinite(summary.initial_gradient_norm)) {
      stop(TerminationType::kNonFiniteValue, "the gradient norm at the starting point is not finite (" +
                                                 figure(summary.initial_gradient_norm) + ")");
      return false;
    }
    if (!std::isfinite(summary.gradient_target)) {
      stop(TerminationType::kNonFiniteValue,
           "the gradient target is not finite (" + figure(summary.gradient_target) + ")");
      return false;
    }
    stop(TerminationType::kMaxIterations, "reached max_iterations = " + std::to_string(stopping_.max_iterations));
    if (meets_target(0, summary.initial_gradient_norm))
      stop(TerminationType::kConverged, "the starting point meets the gradient target");
    return true;
  }

  /// Whether iteration `it` (1-based) is to be run: below the cap and nothing has ended the solve.
  bool running(int it) const {
    return it <= stopping_.max_iterations && summary.termination == TerminationType::kMaxIterations;
  }

  /// The gradient test after `iterations` iterations.
  bool meets_target(int iterations, double gradient_norm) const {
    return iterations >= stopping_.min_iterations && gradient_norm <= summary.gradient_target;
  }

  /// Closes iteration `rec.iteration`, whose step was taken, at energy `f` and gradient norm
  /// `gradient_norm`: fills the record, adds it to the summary and runs the gradient test.
  /// Returns true if the solve has ended: converged, or (kNonFiniteValue) `f` or `gradient_norm`
  /// is not finite, which never counts as converged.
  bool record(IterationRecord& rec, double f, double gradient_norm, double seconds) {
    rec.energy = f;
    rec.gradient_norm = gradient_norm;
    rec.time.total = seconds;
    summary.iterations = rec.iteration;
    summary.final_energy = f;
    summary.final_gradient_norm = gradient_norm;
    summary.time += rec.time;
    summary.line_search_evaluations += rec.line_search_evaluations;
    summary.krylov_iterations += rec.krylov_iterations;
    if (keep_records_) summary.records.push_back(rec);
    if (!std::isfinite(f) || !std::isfinite(gradient_norm)) {
      stop(TerminationType::kNonFiniteValue, std::string(std::isfinite(f) ? "the gradient norm" : "the energy") +
                                                 " after iteration " + std::to_string(rec.iteration) +
                                                 " is not finite (" + figure(std::isfinite(f) ? gradient_norm : f) +
                                                 ")");
      return true;
    }
    const double previous = previous_energy_;
    previous_energy_ = f;
    if (meets_target(rec.iteration, gradient_norm)) {
      stop(TerminationType::kConverged, "gradient norm below target");
      return true;
    }
    const double tol = stopping_.function_tolerance;
    if (tol > 0.0 && rec.iteration >= stopping_.min_iterations && std::abs(f - previous) <= tol * std::abs(previous)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "relative energy change %.3e below function_tolerance = %.3e",
                    previous != 0.0 ? std::abs(f - previous) / std::abs(previous) : 0.0, tol);
      stop(TerminationType::kFunctionTolerance, buf);
      return true;
    }
    return false;
  }

  /// Counts the iterations in a row that made no progress (lowered neither the energy nor the
  /// gradient norm, as the solver judges it); true once `StoppingCriteria::max_stalled_iterations`
  /// have come. Call once per accepted iteration, before `record`.
  bool stalled(bool progressed) {
    stalled_ = progressed ? 0 : stalled_ + 1;
    return stalled_ >= stopping_.max_stalled_iterations;
  }
  /// Ends the solve as kStalled; `unit` names the solver's iterations ("iterations", "sweeps").
  void stop_stalled(const std::string& unit) {
    stop(TerminationType::kStalled, "no progress in " + std::to_string(stopping_.max_stalled_iterations) + " " + unit +
                                        ": the gradient target is below the rounding floor of this problem");
  }

  /// Ends the solve in iteration `it`, which is not counted: its time and line-search
  /// evaluations are added, the point of the previous iteration stands.
  void fail(int it, IterationRecord& rec, double seconds, TerminationType why, std::string message) {
    rec.time.total = seconds;
    summary.time += rec.time;
    summary.line_search_evaluations += rec.line_search_evaluations;
    summary.iterations = it - 1;
    stop(why, std::move(message));
  }

  /// Sets the termination reason (a solver's own test, after `record`).
  void stop(TerminationType why, std::string message) {
    summary.termination = why;
    summary.message = std::move(message);
  }

  /// Calls the user's callback, which may end the solve (but not turn a non-finite end into a
  /// success).
  void notify(const IterationRecord& rec, const Vector& x) {
    if (!callback_) return;
    const CallbackResult r = callback_(rec, x);
    if (summary.termination == TerminationType::kNonFiniteValue) return;
    if (r == CallbackResult::kAbort)
      stop(TerminationType::kUserAbort, "stopped by the callback");
    else if (r == CallbackResult::kStopSuccess)
      stop(TerminationType::kUserSuccess, "the callback declared success");
  }

  /// The summary, with the total wall-clock time of the solve (the book's last use).
  SolverSummary finish() {
    summary.time.total = total_.seconds();
    return std::move(summary);
  }

 private:
  static std::string figure(double v) { return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf"; }

  const StoppingCriteria& stopping_;
  const IterationCallback& callback_;
  bool keep_records_;
  double previous_energy_ = 0.0;  ///< energy of the last recorded point (function-change test)
  int stalled_ = 0;               ///< iterations in a row without progress
  Stopwatch total_;
};

}  // namespace dd_opt
