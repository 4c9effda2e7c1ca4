#pragma once
/// @file
/// BCQN, Blended Cured Quasi-Newton (Zhu, Bridson & Kaufman 2018): L-BFGS whose initial inverse
/// Hessian is a constant proxy L (for distortion energies the rest Laplacian, factorized once),
/// with two changes that make it work on barrier energies far from their minimum.
///
/// **Blend.** Each secant pair (s, y) enters the history as (s, ŷ),
///
///     ŷ = β L s + (1 − β) y,    β = clamp(blend_scale · yᵀ L s, 0, 1).
///
/// β = 1 makes every pair (s, L s), which the two-loop recursion inverts exactly: Sobolev
/// (L-preconditioned) gradient descent. β = 0 is L-BFGS with L as its initial Hessian (L-BFGS-PD).
/// Long steps (yᵀLs large, far from the minimum) lean on the proxy, short ones on the energy's
/// own curvature. BCQN's scale is λ_max(L)/V in 2D and λ_max(L)/V^{4/3} in 3D, V the total rest
/// measure and L = 2 Σₑ Aₑ GₑGₑᵀ (`bcqn_blend_scale`); this is the authors' code's formula.
///
/// **Cure.** Along a direction that inverts elements at a unit step, a barrier energy's feasible
/// step bound shrinks the step to almost nothing ("blocked" descent). The cure replaces the
/// L-BFGS direction p by (approximately) its Euclidean projection onto the directions whose unit
/// step keeps every linearized domain constraint non-negative (det F per element,
/// `HasDomainConstraints`), {p' : c + Cᵀp' ≥ 0}: p' = p + Cλ, with λ ≥ 0 complementary to
/// π = c + Cᵀ(p + Cλ) ≥ 0, found by projected Jacobi sweeps λₜ ← max(0, λₜ − ω πₜ / ‖Cₜ‖²) from
/// λ = 0 (`cure_direction`). p' replaces p only if it is a descent direction; the line search's
/// feasible step bound still guarantees that no iterate inverts. An objective without domain
/// constraints has nothing to cure.
///
/// BCQN shares the descent loop, line search, stopping test and records of every other method
/// (descent_loop.hpp). Its line search, the authors' code's (`bcqn_default_options`): Armijo c₁ = 0.2,
/// backtracking by 0.8 in 2D and 0.5 in 3D, from min(1, ½ α_max). Its stop is the problem's
/// characteristic-norm test (stopping/characteristic_norm.hpp).

#include "dd_opt/initial_inverse/initial_inverse_hessian.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "dd_opt/solvers/bcqn_settings.hpp"
#include "dd_opt/solvers/lbfgs.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dd_opt {

struct BcqnOptions : LbfgsOptions {
  BcqnSettings bcqn;

  bool validate(std::string* error) const { return LbfgsOptions::validate(error) && bcqn.validate(error); }

  /// `LbfgsOptions::record()` and the BCQN fields under "bcqn".
  OptionRecord record() const {
    OptionRecord r = LbfgsOptions::record();
    r.add_group("bcqn", bcqn.record());
    return r;
  }
};

/// BCQN's line search (the authors' code's) for a problem of `dimension` 2 or 3 (Armijo 0.2; backtracking
/// 0.8 in 2D, 0.5 otherwise; first trial at most half the feasible step) on L-BFGS's defaults.
inline LbfgsOptions bcqn_default_options(int dimension) {
  LbfgsOptions o;
  o.line_search.armijo = 0.2;
  o.line_search.shrink = dimension == 2 ? 0.8 : 0.5;
  o.line_search.feasible_step_fraction = 0.5;
  return o;
}

/// BCQN's blend scale for a proxy `lower` (lower triangle, one coordinate) that is `factor`
/// times L = 2 Σₑ Aₑ GₑGₑᵀ, on a mesh of `dimension` 2 or 3 with total rest measure `measure`:
/// with yᵀLs = yᵀ(proxy s)/factor and λ_max(L) = λ_max(proxy)/factor, BCQN's
/// β = yᵀLs · λ_max(L) / V^p (p = 1 in 2D, 4/3 in 3D) is blend_scale · yᵀ(proxy s) with
/// blend_scale = λ_max(proxy) / (factor² V^p).
/// @throws std::invalid_argument for a dimension other than 2 or 3, a factor or measure that is
///         not finite and positive, or a proxy whose largest eigenvalue is not found or not positive.
inline double bcqn_blend_scale(const SparseMatrix& lower, double factor, double measure, int dimension) {
  if (dimension != 2 && dimension != 3)
    throw std::invalid_argument("bcqn_blend_scale: dimension must be 2 or 3, got " + std::to_string(dimension));
  if (!(factor > 0.0 && std::isfinite(factor)) || !(measure > 0.0 && std::isfinite(measure)))
    throw std::invalid_argument("bcqn_blend_scale: factor and measure must be finite and > 0");
  const std::optional<double> lambda = largest_eigenvalue(lower);
  if (!lambda || !(*lambda > 0.0))
    throw std::invalid_argument("bcqn_blend_scale: the proxy's largest eigenvalue is not positive or not found");
  return *lambda / (factor * factor * std::pow(measure, dimension == 2 ? 1.0 : 4.0 / 3.0));
}

/// What one cure did.
struct CureResult {
  int sweeps = 0;        ///< projected Jacobi sweeps run
  bool changed = false;  ///< whether p was replaced
};

/// BCQN's cure of direction `p` at a point whose domain constraints linearize to `constraints`
/// (see the file comment), with gradient `g` there: p is replaced by p + Cλ when some linearized
/// constraint is negative at p and the cured direction is still a descent direction (gᵀp' < 0).
inline CureResult cure_direction(const DomainConstraints& constraints, const Vector& g, Vector& p,
                                 const BcqnSettings& settings) {
  CureResult result;
  const SparseMatrix& C = constraints.jacobian_transpose;
  const Index m = C.cols();
  if (m == 0) return result;
  Vector pi = constraints.values;
  pi.noalias() += C.transpose() * p;
  if (!(pi.minCoeff() < 0.0)) return result;
  Vector weight(m);  // ‖Cₜ‖²
  for (Index t = 0; t < m; ++t) weight[t] = C.col(t).squaredNorm();
  Vector lambda = Vector::Zero(m), shifted(p.size());
  auto residual = [&] {  // Fischer–Burmeister: zero exactly at a complementary pair (λ, π)
    return (lambda + pi - (lambda.array().square() + pi.array().square()).sqrt().matrix()).norm();
  };
  double merit = residual();
  for (int sweep = 0; sweep < settings.cure_sweeps && merit >= settings.cure_tolerance; ++sweep) {
    for (Index t = 0; t < m; ++t)
      if (weight[t] > 0.0) lambda[t] = std::max(0.0, lambda[t] - settings.cure_relaxation * pi[t] / weight[t]);
    shifted = p;
    shifted.noalias() += C * lambda;
    pi = constraints.values;
    pi.noalias() += C.transpose() * shifted;
    ++result.sweeps;
    const double previous = merit;
    merit = residual();
    if (std::abs(previous - merit) < settings.cure_stall * previous) break;
  }
  if (result.sweeps == 0) return result;
  if (g.dot(shifted) < 0.0 && shifted.allFinite()) {
    p = shifted;
    result.changed = true;
  }
  return result;
}

namespace detail {
/// BCQN's direction strategy: L-BFGS's (lbfgs.hpp) on the proxy, its pairs blended and its
/// directions cured.
template <Objective P>
class BcqnDirection {
 public:
  BcqnDirection(FixedMatrixInverse& proxy, const BcqnOptions& options)
      : proxy_(proxy), options_(options), lbfgs_(proxy, options) {}

  void begin(const P& objective, const Vector& x, const Vector& g, PhaseTimes& t) { lbfgs_.begin(objective, x, g, t); }

  DirectionStatus direction(const P& objective, const Vector& x, double f, const Vector& g, Vector& p,
                            PhaseTimes& t) {
    DirectionStatus status = lbfgs_.direction(objective, x, f, g, p, t);
    if constexpr (HasDomainConstraints<P>) {
      if (status.ok && options_.bcqn.cure && provides_domain_constraints(objective)) {
        Stopwatch sw;
        objective.domain_constraints(x, constraints_);
        cure_direction(constraints_, g, p, options_.bcqn);
        t.direction += sw.seconds();
      }
    }
    return status;
  }

  void accepted(const Vector& s, const Vector& y) {
    if (options_.bcqn.blend == BcqnBlend::kLbfgs) {
      lbfgs_.accepted(s, y);
      return;
    }
    proxy_.multiply(s, proxy_s_);
    const double beta = options_.bcqn.blend == BcqnBlend::kSobolev
                            ? 1.0
                            : std::clamp(options_.bcqn.blend_scale * y.dot(proxy_s_), 0.0, 1.0);
    blended_ = beta * proxy_s_ + (1.0 - beta) * y;
    lbfgs_.accepted(s, blended_);
  }

  bool restart() { return lbfgs_.restart(); }

 private:
  FixedMatrixInverse& proxy_;
  const BcqnOptions& options_;
  LbfgsDirection<P, FixedMatrixInverse> lbfgs_;
  DomainConstraints constraints_;
  Vector proxy_s_, blended_;
};
}  // namespace detail

/// Minimizes `objective` from `x` (overwritten) by BCQN with the constant proxy `proxy`
/// (factorized at the first solve and kept).
template <Objective P>
SolverSummary solve_bcqn(const P& objective, Vector& x, FixedMatrixInverse& proxy, const BcqnOptions& options,
                         std::string name = "bcqn") {
  std::string error;
  if (!options.validate(&error)) return invalid_options_summary(std::move(name), std::move(error), options.record());
  const int factorizations_before = proxy.factorizations();
  detail::BcqnDirection<P> strategy(proxy, options);
  SolverSummary summary = run_descent_loop(objective, x, strategy, options, std::move(name));
  summary.factorizations = proxy.factorizations() - factorizations_before;
  summary.factor_entries = factor_entries_of(proxy);
  summary.options = options.record();
  return summary;
}

}  // namespace dd_opt
