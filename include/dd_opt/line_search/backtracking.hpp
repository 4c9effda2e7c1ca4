#pragma once
/// @file
/// Backtracking line search with the Armijo condition, clamped to the feasible step.
///
/// From a start step α₀ (chosen by the solver: 1, or a quadratic-model step), the trial step is
/// first clamped to `feasible_step_fraction × t_max`, where `t_max` is the objective's largest
/// feasible step along p (objectives with a `max_feasible_step` hook, e.g. non-inverting
/// distortion energies). Then α is multiplied by `shrink` until
///
///     E(x + α p) < E(x) + armijo · α · gᵀp      and E(x + α p) is finite,
///
/// at most `max_evaluations` trials. With `armijo = 0` (the DOT default) any decrease is
/// accepted, as in the original DOT code — except that an *unchanged* energy is not taken as
/// progress by itself (the original accepts it, and can then creep along with steps that change
/// nothing); it goes to the rounding-noise rule below.
///
/// Close to a minimum the decrease predicted along p falls below the rounding error of E itself
/// and energy comparisons become meaningless. A trial whose energy is within
/// `roundoff_tolerance · max(1, |E(x)|)` of E(x) is therefore also accepted when its gradient
/// norm is smaller than at x (a gradient evaluation unless the trial came with one, for at most
/// `max_gradient_checks` trials of a search, only in that regime).
///
/// A solver needs the gradient at the accepted point. With `gradient_with_first_trial` (and a
/// `trial_gradient` vector to put it in) the first trial evaluates energy and gradient together,
/// so that a first trial accepted — the common case of a quasi-Newton direction — costs one
/// evaluation of the objective instead of an energy and then an energy and gradient; the later
/// trials of a search evaluate the energy only. `LineSearchResult::gradient_evaluated` says
/// whether `trial_gradient` holds the accepted point's gradient, and `accepted_gradient_seconds`
/// how long that evaluation took (a solver books it as its gradient, not as line search). The
/// energies compared are the same numbers either way when `value` and `value_gradient` return the
/// same bits, as dd_opt's assembled objectives do (their isotropic energies compute σ alike on
/// both paths), so the option then changes no step.

#include "dd_opt/core/option_record.hpp"
#include "dd_opt/core/timing.hpp"
#include "dd_opt/objective/objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace dd_opt {

struct LineSearchOptions {
  double armijo = 0.0;                   ///< sufficient-decrease constant c₁ ∈ [0, 1)
  double shrink = 0.5;                   ///< step reduction factor ∈ (0, 1)
  int max_evaluations = 64;              ///< energy trials per line search
  double feasible_step_fraction = 0.9;   ///< fraction of the max feasible step tried first ∈ (0, 1]
  double roundoff_tolerance = 1e-13;     ///< relative energy band treated as rounding noise (0 = off)
  int max_gradient_checks = 4;           ///< trials per search checked by their gradient in that band
  bool gradient_with_first_trial = true;  ///< evaluate the first trial with its gradient (see above)

  bool validate(std::string* error) const {
    auto fail = [&](const char* m) { if (error) *error = m; return false; };
    if (!(armijo >= 0.0 && armijo < 1.0)) return fail("line_search.armijo must be in [0, 1)");
    if (!(shrink > 0.0 && shrink < 1.0)) return fail("line_search.shrink must be in (0, 1)");
    if (max_evaluations < 1) return fail("line_search.max_evaluations must be >= 1");
    if (!(feasible_step_fraction > 0.0 && feasible_step_fraction <= 1.0))
      return fail("line_search.feasible_step_fraction must be in (0, 1]");
    if (!(roundoff_tolerance >= 0.0 && roundoff_tolerance < 1e-3))
      return fail("line_search.roundoff_tolerance must be in [0, 1e-3)");
    return true;
  }

  /// Every field, named as here.
  OptionRecord record() const {
    OptionRecord r;
    r.add("armijo", armijo);
    r.add("shrink", shrink);
    r.add("max_evaluations", max_evaluations);
    r.add("feasible_step_fraction", feasible_step_fraction);
    r.add("roundoff_tolerance", roundoff_tolerance);
    r.add("max_gradient_checks", max_gradient_checks);
    r.add("gradient_with_first_trial", gradient_with_first_trial);
    return r;
  }
};

enum class LineSearchStatus {
  kSuccess,
  kNotDescent,       ///< gᵀp ≥ 0: p is not a descent direction
  kMaxEvaluations,   ///< no acceptable step within max_evaluations trials
  kNoFeasibleStep,   ///< the feasible step bound is 0 (already on the boundary)
};

struct LineSearchResult {
  LineSearchStatus status = LineSearchStatus::kSuccess;
  double step = 0.0;            ///< accepted α (0 on failure)
  double value = 0.0;           ///< E(x + α p) (E(x) on failure)
  int evaluations = 0;          ///< energy trials
  bool accepted_by_gradient = false;  ///< accepted in the rounding-noise band on a smaller gradient
  bool gradient_evaluated = false;    ///< `trial_gradient` holds the gradient at the accepted point
  double accepted_gradient_seconds = 0.0;  ///< time of the evaluation that gave it (0 unless gradient_evaluated)
  double max_feasible_step = std::numeric_limits<double>::infinity();
  std::string message;
  bool ok() const { return status == LineSearchStatus::kSuccess; }
};

/// Searches along `p` from `x` (energy `f0`, gradient `g0`), writing the accepted point into
/// `x_new`. On failure `x_new == x`. `trial_gradient`, where given, holds the gradients the
/// search evaluates (the first trial's, and those of trials in the rounding-noise band), so that
/// a solver's iteration allocates no vector for them; afterwards it holds the accepted point's
/// gradient when `gradient_evaluated` says so, else something unspecified. It must not be `x`,
/// `g0`, `p` or `x_new`.
template <Objective P>
LineSearchResult backtracking_line_search(const P& objective, const Vector& x, double f0, const Vector& g0,
                                          const Vector& p, double initial_step, const LineSearchOptions& options,
                                          Vector& x_new, Vector* trial_gradient = nullptr) {
  LineSearchResult result;
  result.value = f0;
  const double slope = g0.dot(p);
  if (!(slope < 0.0)) {
    result.status = LineSearchStatus::kNotDescent;
    result.message = "direction is not a descent direction (g'p = " + std::to_string(slope) + ")";
    x_new = x;
    return result;
  }
  double alpha = initial_step;
  if constexpr (HasStepBound<P>) {
    if (bounds_steps(objective)) {
      result.max_feasible_step = objective.max_feasible_step(x, p);
      if (!(result.max_feasible_step > 0.0)) {
        result.status = LineSearchStatus::kNoFeasibleStep;
        result.message = "the feasible step along the direction is 0";
        x_new = x;
        return result;
      }
      alpha = std::min(alpha, options.feasible_step_fraction * result.max_feasible_step);
    }
  }
  const double noise = options.roundoff_tolerance * std::max(1.0, std::abs(f0));
  const double g0_norm_sq = g0.squaredNorm();
  int gradient_checks = 0;
  for (int k = 0; k < options.max_evaluations; ++k) {
    x_new = x + alpha * p;
    const bool with_gradient = k == 0 && options.gradient_with_first_trial && trial_gradient;
    const Stopwatch evaluation;
    const double f = with_gradient ? objective.value_gradient(x_new, *trial_gradient) : objective.value(x_new);
    const double evaluation_seconds = evaluation.seconds();
    ++result.evaluations;
    if (std::isfinite(f) && f < f0 + options.armijo * alpha * slope) {
      result.step = alpha;
      result.value = f;
      result.gradient_evaluated = with_gradient;
      if (with_gradient) result.accepted_gradient_seconds = evaluation_seconds;
      return result;
    }
    if (gradient_checks < options.max_gradient_checks && std::isfinite(f) && std::abs(f - f0) <= noise) {
      ++gradient_checks;
      Vector local;
      Vector& g_trial = trial_gradient ? *trial_gradient : local;
      // The energy that comes with the gradient is the one a solver goes on with: `value` may
      // compute it another way (e.g. from singular values alone), a rounding apart.
      const Stopwatch check;
      const double fg = with_gradient ? f : objective.value_gradient(x_new, g_trial);
      const double check_seconds = with_gradient ? evaluation_seconds : check.seconds();
      if (g_trial.squaredNorm() < g0_norm_sq) {
        result.step = alpha;
        result.value = trial_gradient ? fg : f;
        result.accepted_by_gradient = true;
        result.gradient_evaluated = trial_gradient != nullptr;
        if (trial_gradient) result.accepted_gradient_seconds = check_seconds;
        return result;
      }
    }
    alpha *= options.shrink;
  }
  result.status = LineSearchStatus::kMaxEvaluations;
  result.message = "no acceptable step in " + std::to_string(options.max_evaluations) +
                   " trials (last step " + std::to_string(alpha / options.shrink) + ")";
  x_new = x;
  return result;
}

}  // namespace dd_opt
