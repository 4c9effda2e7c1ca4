#pragma once
/// @file
/// Warm starts: the initial guess of each time step's solve, by name, and its computation.

#include "dd_opt/core/types.hpp"

#include <Eigen/Core>

#include <optional>
#include <stdexcept>
#include <string_view>

namespace dd_opt::elastodynamics {

/// The initial guess of each time step's solve, from the last positions xⁿ, the
/// velocities vⁿ, the predictor x̃ = xⁿ + h vⁿ + h² g and the last step's elastic displacement
/// Δx_elastic = xⁿ − x̃ⁿ⁻¹ (what the solve added to its own predictor). Fixed nodes always start
/// at the script's positions. The numbers are the original DOT code's `warmStart` integers.
enum class WarmStart : int {
  kPrevious = 0,              ///< xⁿ: the last step's positions ("previous")
  kExplicitEuler = 1,         ///< xⁿ + h vⁿ ("explicit_euler")
  kPredictor = 2,             ///< x̃ (inertia and gravity; the default, and always ADMM-PD's) ("predictor")
  kPredictorElastic = 3,      ///< x̃ + Δx_elastic ("predictor_elastic")
  kPredictorHalfElastic = 4,  ///< x̃ + ½ Δx_elastic ("predictor_half_elastic")
  kJacobi = 5,                ///< xⁿ + one Jacobi step on the projected Hessian's diagonal at xⁿ ("jacobi")
};
/// The JSON names above ("previous", ..., "jacobi").
std::string_view to_string(WarmStart w);
std::optional<WarmStart> parse_warm_start(std::string_view s);
/// The original's `warmStart` integer (0..5) as a WarmStart; nullopt outside 0..5.
std::optional<WarmStart> warm_start_from_original(long long value);
/// The original's integer of a WarmStart (its enumerator value).
constexpr int to_original(WarmStart w) { return static_cast<int>(w); }

/// Whether `w` is one of the six WarmStart values (a value cast from an integer may not be).
constexpr bool is_valid(WarmStart w) { return to_original(w) >= 0 && to_original(w) <= 5; }

/// Sets the free DOFs of `x` to the warm start `w`'s guess (the fixed DOFs of `objective`, at the
/// script's positions for this step, stay as they are). `x_n`: the last positions; `x_tilde`:
/// the predictor; `h_velocity`: h vⁿ; `dx_elastic`: the last step's elastic displacement.
/// `kJacobi` evaluates the objective's (projected) Hessian at xⁿ with the handles moved.
/// @throws std::invalid_argument if `w` is not a WarmStart value.
template <class Objective>
void apply_warm_start(WarmStart w, const Objective& objective, const Eigen::VectorXd& x_n,
                      const Eigen::VectorXd& x_tilde, const Eigen::VectorXd& h_velocity,
                      const Eigen::VectorXd& dx_elastic, Eigen::VectorXd& x) {
  const auto& fixed = objective.fixed_dofs();
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(x.size());
  switch (w) {
    case WarmStart::kPrevious: break;
    case WarmStart::kExplicitEuler: delta = h_velocity; break;
    case WarmStart::kPredictor: delta = x_tilde - x_n; break;
    case WarmStart::kPredictorElastic: delta = x_tilde - x_n + dx_elastic; break;
    case WarmStart::kPredictorHalfElastic: delta = x_tilde - x_n + 0.5 * dx_elastic; break;
    case WarmStart::kJacobi: {
      Eigen::VectorXd x0 = x, g;
      for (Eigen::Index i = 0; i < x.size(); ++i)
        if (!fixed[i]) x0[i] = x_n[i];
      SparseMatrix H;
      objective.value_gradient_hessian(x0, g, H);
      const Eigen::VectorXd diag = H.diagonal();
      for (Eigen::Index i = 0; i < x.size(); ++i) delta[i] = diag[i] > 0.0 ? -g[i] / diag[i] : 0.0;
      break;
    }
    default: throw std::invalid_argument("warm_start must be a WarmStart (0..5)");
  }
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!fixed[i]) x[i] = x_n[i] + delta[i];
}

}  // namespace dd_opt::elastodynamics
