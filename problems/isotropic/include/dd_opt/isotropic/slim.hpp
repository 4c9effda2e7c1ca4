#pragma once
/// @file
/// SLIM, Scalable Locally Injective Mappings (Rabinovich, Poranne, Panozzo & Sorkine-Hornung
/// 2017), as a method of a distortion problem's registry.
///
/// SLIM's local-global iteration minimizes, from the current map, the surrogate
/// Σₑ wₑ ‖Wₑ(Fₑ − Rₑ)‖² whose weights Wₑ come from the current singular values: its global
/// step is one sparse solve with the surrogate's Hessian, and the surrogate's gradient at the
/// current map equals the energy's. That step is the projected-Newton step on the objective
/// whose element Hessians are SLIM's surrogate Hessians (`Projection::kSlim`), so `slim` is the
/// library's projected Newton run on such an objective, with SLIM's flip-avoiding line search
/// (first trial at most 0.8 of the largest non-inverting step, halving, plain decrease). The
/// problem sets `Projection::kSlim` on its `SimplexEnergy` terms when it runs `slim`.

#include "dd_opt/solvers/registry.hpp"

namespace dd_opt::isotropic {

/// SLIM's line search on L-BFGS's option defaults (the fields PN uses).
inline LbfgsOptions slim_default_options() {
  LbfgsOptions o;
  o.line_search.armijo = 0.0;
  o.line_search.shrink = 0.5;
  o.line_search.feasible_step_fraction = 0.8;
  return o;
}

/// Registers `slim` on `registry` (see the file comment).
template <SecondOrderObjective P>
void add_slim_method(MethodRegistry<P>& registry) {
  registry.add(
      "slim",
      "SLIM (Rabinovich et al. 2017): one solve with the reweighted local-global surrogate Hessian per "
      "iteration, flip-avoiding line search",
      [](const MethodContext<P>& c) { return make_newton_method(c, "slim", "SLIM"); }, slim_default_options(),
      newton_unused_fields());
}

}  // namespace dd_opt::isotropic
