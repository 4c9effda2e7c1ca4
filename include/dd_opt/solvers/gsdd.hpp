#pragma once
/// @file
/// GSDD (a baseline of the original DOT code): multiplicative (Gauss–Seidel) block-preconditioned
/// gradient descent over DOT's overlapping decomposition, with DOT's lagged subdomain matrices
/// Hᵢ = Pᵢ H Pᵢᵀ.
///
/// One iteration is one **sweep** over the subdomains in order i = 0, 1, …:
///
///     gᵢ = Pᵢ ∇E(x)                       (the gradient at the current x)
///     p  = −Pᵢᵀ Hᵢ⁻¹ gᵢ                    (on Sᵢ, 0 elsewhere)
///     x ← x + α p,   α from the shared backtracking line search started at α₀ = 1
///
/// The subdomain matrices, their factorizations and the refresh policy are those of
/// `DecomposedInverse` (initial_inverse/decomposed_inverse.hpp), which GSDD uses through its per-subdomain
/// back-solve `solve_subdomain`; nothing of DOT's machinery is duplicated. By default the lagged
/// Hessian is refreshed at the start point of every solve; its `HessianRefresh` may keep it
/// across solves, or refresh it only on `refresh()` (`kManual`; the original: at the end of
/// each time step).
///
/// Differences from the original, on purpose:
/// * The gradient is the **full** gradient, evaluated once after every accepted subdomain step
///   (the gradient at the end of a subdomain step is the one the next subdomain restricts); the
///   original extracts a local gradient per subdomain from the subdomain's elements and those
///   touching its interface, which gives the same gᵢ. The line search evaluates the full
///   energy, as in the original.
/// * Once one subdomain's line search fails, the original skips the line searches of all later
///   subdomains. Here a subdomain whose line search fails (or whose restricted gradient is
///   zero, so it has no descent direction) is **skipped**, and the sweep continues with the
///   next subdomain. The solve stops with `kLineSearchFailed` only if a whole sweep
///   accepts no step at all.
///
/// Stopping, records and summary are those of every other solver (solve_book.hpp): the same
/// gradient test after each sweep (after `min_iterations` sweeps), the iteration cap counted in
/// sweeps, `kStalled` after `stopping.max_stalled_iterations` sweeps in a row that change
/// neither E nor ‖∇E‖, the function-change test, the same callback. Per sweep the record holds the energy and gradient norm after the sweep, the line-search
/// evaluations of all its subdomains summed, `step` = the smallest accepted α of the sweep (0 if
/// none), `step_norm` = ‖x_after − x_before‖, and `directional_derivative` = Σᵢ gᵢᵀpᵢ (each at
/// its own point).

#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/solvers/descent_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace dd_opt {

/// Options of GSDD: the shared stopping test, line search (first trial step always 1) and
/// callback, and refreshes of the subdomain matrices inside a solve (counted in sweeps).
struct GsddOptions : SolverOptions {
  InSolveRefresh in_solve_refresh;

  bool validate(std::string* error) const {
    return SolverOptions::validate(error) && in_solve_refresh.validate(error);
  }

  /// `SolverOptions::record()` and the in-solve refreshes, named as here.
  OptionRecord record() const {
    OptionRecord r = SolverOptions::record();
    r.add_group("in_solve_refresh", in_solve_refresh.record());
    return r;
  }
};

/// Minimizes `objective` from `x` (overwritten with the result) by GSDD over `op`'s
/// decomposition and lagged subdomain factors. `op` keeps its state between solves.
///
/// The sweep visits the subdomains one after the other (each step starts from the previous
/// one's result), so there is no per-subdomain loop to run concurrently; the sweep's global
/// reductions (the gradient norms) run on `op`'s backend.
template <SecondOrderObjective P, SubdomainBackend Backend>
SolverSummary solve_gsdd(const P& objective, Vector& x, DecomposedInverse<P, Backend>& op,
                         const GsddOptions& options = {}, std::string name = "GSDD") {
  SolveBook book(std::move(name), options.stopping, options.callback, options.keep_records);
  book.summary.options = options.record();
  if (!validate_solve(options, objective, x, book.summary)) return book.summary;
  const int factorizations_before = op.factorizations();
  auto finish = [&]() {
    book.summary.factorizations = op.factorizations() - factorizations_before;
    book.summary.factor_entries = op.factor_entries();
    SolverSummary summary = book.finish();
    op.end_solve(summary.iterations);
    return summary;
  };
  Vector g, g_new, x_new, x_before, p_local;
  double f;
  if (!book.start(objective, x, g, f)) return finish();
  {
    const LinearSolverStatus s = op.prepare(objective, x, book.summary.time);
    if (s != LinearSolverStatus::kSuccess) {
      book.stop(TerminationType::kLinearSolverFailed,
                "subdomain matrices (" + op.name() + "): " + std::string(to_string(s)));
      return finish();
    }
  }

  const Decomposition& dec = op.decomposition();
  const Index num_subdomains = dec.num_subdomains();
  Vector p = Vector::Zero(x.size());  // kept zero outside the current subdomain
  RefreshSchedule schedule;
  for (int it = 1; book.running(it); ++it) {
    Stopwatch iteration_time;
    IterationRecord rec;
    rec.iteration = it;
    PhaseTimes& t = rec.time;
    if (schedule.due(options.in_solve_refresh, f)) {
      const LinearSolverStatus s = op.refresh(objective, x, t);
      if (s != LinearSolverStatus::kSuccess) {
        book.fail(it, rec, iteration_time.seconds(), TerminationType::kLinearSolverFailed,
                  "refresh of the subdomain matrices (" + op.name() + "): " + std::string(to_string(s)));
        break;
      }
    }
    schedule.advance();
    x_before = x;
    const double f_before = f;
    const Backend& backend = op.backend();
    const double g_before_sq = backend.dot(g, g);
    int accepted = 0, failed = 0, no_direction = 0;
    double min_step = std::numeric_limits<double>::infinity();
    std::optional<TerminationType> failure;
    std::string failure_message;
    for (Index s = 0; s < num_subdomains; ++s) {
      const auto& dofs = dec.subdomains[s].dofs;
      if (dofs.empty()) continue;
      {
        Stopwatch sw;
        const LinearSolverStatus st = op.solve_subdomain(s, g, p_local);
        t.direction += sw.seconds();
        if (st != LinearSolverStatus::kSuccess) {
          failure = TerminationType::kLinearSolverFailed;
          failure_message = "back-solve of subdomain " + std::to_string(s) + " failed: " + std::string(to_string(st));
          break;
        }
      }
      double gp = 0.0;
      for (size_t k = 0; k < dofs.size(); ++k) {
        p[dofs[k]] = -p_local[k];
        gp -= g[dofs[k]] * p_local[k];
      }
      LineSearchResult ls;
      if (gp < 0.0) {
        Stopwatch sw;
        ls = backtracking_line_search(objective, x, f, g, p, 1.0, options.line_search, x_new, &g_new);
        t.line_search += sw.seconds() - ls.accepted_gradient_seconds;
        t.gradient += ls.accepted_gradient_seconds;
        rec.line_search_evaluations += ls.evaluations;
      } else {
        ls.status = LineSearchStatus::kNotDescent;  // gᵢ = 0: nothing to do on this subdomain
      }
      for (Index dof : dofs) p[dof] = 0.0;
      if (!ls.ok()) {
        (ls.status == LineSearchStatus::kNotDescent ? no_direction : failed) += 1;
        continue;  // skip this subdomain, go on with the sweep (the original takes no further step)
      }
      double f_new = ls.value;
      if (!ls.gradient_evaluated) {
        Stopwatch sw;
        f_new = objective.value_gradient(x_new, g_new);
        t.gradient += sw.seconds();
      }
      if (!std::isfinite(f_new) || !g_new.allFinite()) {
        failure = TerminationType::kNonFiniteValue;
        failure_message = "the gradient at an accepted point is not finite (subdomain " + std::to_string(s) + ")";
        break;
      }
      rec.directional_derivative += gp;
      min_step = std::min(min_step, ls.step);
      ++accepted;
      x.swap(x_new);
      g.swap(g_new);
      f = f_new;
    }
    rec.step = accepted > 0 ? min_step : 0.0;
    rec.step_norm = (x - x_before).norm();
    if (failure) {
      // The point reached so far is kept (every accepted step decreased E or ‖∇E‖).
      book.summary.final_energy = f;
      book.summary.final_gradient_norm = std::sqrt(backend.dot(g, g));
      book.fail(it, rec, iteration_time.seconds(), *failure, std::move(failure_message));
      break;
    }
    const double g_sq = backend.dot(g, g);
    const bool stalled = book.stalled(f < f_before || g_sq < g_before_sq);
    if (!book.record(rec, f, std::sqrt(g_sq), iteration_time.seconds())) {
      if (accepted == 0)
        book.stop(TerminationType::kLineSearchFailed,
                  "sweep " + std::to_string(it) + " accepted no subdomain step (" + std::to_string(failed) +
                      " line searches failed, " + std::to_string(no_direction) +
                      " subdomains without a descent direction)");
      else if (stalled)
        book.stop_stalled("sweeps");
    }
    book.notify(rec, x);
  }
  return finish();
}

}  // namespace dd_opt
