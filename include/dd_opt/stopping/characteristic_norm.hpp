#pragma once
/// @file
/// Stopping tests: DOT's characteristic-norm (CN) target, and the gradient, function-change,
/// stall and iteration tests every solver applies.

#include "dd_opt/core/option_record.hpp"
#include "dd_opt/core/types.hpp"

#include <cmath>
#include <stdexcept>

namespace dd_opt {

/// Inputs of DOT's characteristic-norm gradient target (Li et al. 2019): a gradient tolerance
/// that scales with the problem, so that one figure ("1e-5 CN") means the same accuracy for any
/// stiffness, mesh size, resolution and time step. The problem supplies the two scales:
/// `stiffness_scale_sq`, the squared size of its energy density's second derivative at rest
/// (for an elastic material, the squared Frobenius norm of ∂²Ψ/∂F² at F = I), and
/// `geometry_scale_sq`, the squared size of the map from that density's gradient to nodal
/// forces (for a simplicial mesh ‖l‖₂², l_v = Σ over the elements holding node v of the measure
/// of the facet opposite v).
struct CharacteristicNormInputs {
  double tolerance = 1e-5;          ///< the user's CN tolerance ("1e-5 CN")
  double stiffness_scale_sq = 0.0;  ///< the energy density's squared curvature scale (see above)
  double geometry_scale_sq = 0.0;   ///< the squared force-map scale of the mesh (see above)
  Index num_nodes = 0;              ///< n
  Index num_fixed_nodes = 1;        ///< the original counts only node 0 as fixed: (n − 1)/n
  double weight_sum = 1.0;          ///< Σ a_j over energy terms (1 for one elastic energy)
  double time_step = 1.0;           ///< h; the gradient is of the h²-scaled incremental potential
};

/// The squared target on ‖∇E‖₂², exactly as the original computes it:
///
///     tol² · stiffness_scale_sq · geometry_scale_sq · (n − n_fixed)/n · (Σ a_j)² · h⁴
inline double characteristic_norm_target_sq(const CharacteristicNormInputs& in) {
  if (in.num_nodes <= 0) throw std::invalid_argument("characteristic norm: num_nodes must be > 0");
  if (!(in.tolerance > 0.0)) throw std::invalid_argument("characteristic norm: tolerance must be > 0");
  const double free_ratio = static_cast<double>(in.num_nodes - in.num_fixed_nodes) / in.num_nodes;
  const double h2 = in.time_step * in.time_step;
  return in.tolerance * in.tolerance * in.stiffness_scale_sq * in.geometry_scale_sq * free_ratio * in.weight_sum *
         in.weight_sum * h2 * h2;
}

/// The same target on ‖∇E‖₂ (its square root), the form `SolverOptions::gradient_tolerance` takes.
inline double characteristic_norm_target(const CharacteristicNormInputs& in) {
  return std::sqrt(characteristic_norm_target_sq(in));
}

/// When a solver stops: the gradient tests (either met ends the solve as converged), the
/// function-change test, the stall test and the iteration caps. Every solver of the library, and
/// ADMM-PD / ADMM-DD of problems/elastodynamics, applies the gradient, function-change and
/// iteration tests through the solve bookkeeping (solvers/solve_book.hpp), none before
/// `min_iterations`; the stall test is the line-search solvers' and GSDD's (ADMM's iterates
/// need not lower the energy at every iteration).
struct StoppingCriteria {
  double gradient_tolerance = 1e-8;           ///< absolute: ‖g‖₂ ≤ this
  double relative_gradient_tolerance = 0.0;   ///< relative: ‖g‖₂ ≤ this · ‖g₀‖₂ (0 = off)
  /// Relative energy change: an iteration with |f_k − f_{k−1}| ≤ this · |f_{k−1}| that misses
  /// the gradient target ends the solve as `kFunctionTolerance` (not converged, the point
  /// usable). 0 = off, the default: the gradient test alone decides convergence.
  double function_tolerance = 0.0;
  /// Iterations in a row that lower neither the energy nor the gradient norm before the solve
  /// ends as `kStalled`: the gradient target is then below the rounding floor of the problem.
  int max_stalled_iterations = 3;
  int max_iterations = 10000;
  int min_iterations = 1;                     ///< DOT runs at least one iteration per solve

  /// The absolute ‖g‖₂ target given the starting gradient norm.
  double target(double initial_gradient_norm) const {
    double t = gradient_tolerance;
    if (relative_gradient_tolerance > 0.0) t = std::max(t, relative_gradient_tolerance * initial_gradient_norm);
    return t;
  }
  bool met(double gradient_norm, double initial_gradient_norm) const {
    return gradient_norm <= target(initial_gradient_norm);
  }
  bool validate(std::string* error) const {
    auto fail = [&](const char* m) { if (error) *error = m; return false; };
    // A NaN or infinite tolerance is not an option error: the solve's start refuses the
    // non-finite target (kNonFiniteValue), so a CN target that overflowed is named as such.
    if (gradient_tolerance < 0.0) return fail("gradient_tolerance must be >= 0");
    if (!(relative_gradient_tolerance >= 0.0 && relative_gradient_tolerance < 1.0))
      return fail("relative_gradient_tolerance must be in [0, 1)");
    if (gradient_tolerance == 0.0 && relative_gradient_tolerance == 0.0)
      return fail("one of gradient_tolerance and relative_gradient_tolerance must be > 0");
    if (!(function_tolerance >= 0.0 && function_tolerance < 1.0))
      return fail("function_tolerance must be in [0, 1)");
    if (max_stalled_iterations < 1) return fail("max_stalled_iterations must be >= 1");
    if (max_iterations < 0) return fail("max_iterations must be >= 0");
    if (min_iterations < 0 || min_iterations > max_iterations)
      return fail("min_iterations must be in [0, max_iterations]");
    return true;
  }

  /// Every field, named as here.
  OptionRecord record() const {
    OptionRecord r;
    r.add("gradient_tolerance", gradient_tolerance);
    r.add("relative_gradient_tolerance", relative_gradient_tolerance);
    r.add("function_tolerance", function_tolerance);
    r.add("max_stalled_iterations", max_stalled_iterations);
    r.add("max_iterations", max_iterations);
    r.add("min_iterations", min_iterations);
    return r;
  }
};

}  // namespace dd_opt
