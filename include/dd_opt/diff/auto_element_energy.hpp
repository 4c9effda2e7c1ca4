#pragma once
/// @file
/// `AutoElementEnergy`: an `ElementEnergy` from the element's value alone. The gradient and the
/// Hessian come from forward-mode automatic differentiation (`diff/dual.hpp`), the Hessian is
/// projected onto the PSD cone (`diff/psd_projection.hpp`), and the exact Hessian is exposed to
/// the finite-difference checker.
///
/// ```cpp
/// // A spring of rest length ℓ between two 2D nodes: ½ k (|x₁ − x₀| − ℓ)².
/// auto springs = dd_opt::make_auto_energy<2, 2>(edges, [&](const auto& x, dd_opt::Index e) {
///   const auto d = (x.template tail<2>() - x.template head<2>()).eval();
///   const auto r = d.norm() - rest[e];
///   return 0.5 * k * r * r;
/// });
/// ```
///
/// **The value function** is called with the element's variables `u` as an
/// `Eigen::Matrix<T, Variables, 1>` and the element index, for `T = double` (line searches),
/// `Dual<Variables, false>` (gradients) and `Dual<Variables, true>` (Hessians), so it must be
/// generic over `T`: a generic lambda `(const auto& u, Index e)`, or an object with
/// `template <class T> T value(const Eigen::Matrix<T, Variables, 1>& u, Index e) const`. It may
/// return `+infinity` (or any non-finite value) outside the energy's domain; `eval` then
/// returns `+infinity`. A state where the value is finite but its derivatives are not (a spring
/// of zero length: |d|'s gradient at d = 0) is treated the same way when derivatives are asked
/// for, so that no NaN reaches the assembly; the solver then reports the non-finite gradient.
/// It is called concurrently for different elements.
///
/// **Variables.** By default the variables are the element's local DOFs (`Variables =
/// kNodes · kDofsPerNode`, node-major). With per-element matrices `maps` (`Variables ×` local
/// DOFs) the variables are `u = maps[e] · x` instead — for instance the entries of a simplex's
/// deformation gradient F = D_s D_m⁻¹, a linear function of its vertices. Then derivatives are
/// taken with respect to fewer variables and chained back (g = Aᵀ ∇ψ, H = Aᵀ [∇²ψ]₊ A), and the
/// projection acts on ∇²ψ, which is how hand-written isotropic energies project too
/// (Aᵀ M A is PSD whenever M is). One map may serve all elements (`maps.size() == 1`).
///
/// **Optional member forwarded**: an object value function with
/// `double max_feasible_step(Index e, const LocalVector& x, const LocalVector& dx) const` makes
/// the energy model `HasMaxFeasibleStep` (barrier energies).

#include "dd_opt/core/types.hpp"
#include "dd_opt/diff/dual.hpp"
#include "dd_opt/diff/psd_projection.hpp"
#include "dd_opt/energy/element_energy.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace dd_opt {

struct AutoEnergyOptions {
  /// Project each element Hessian onto the PSD cone (what Cholesky-based solvers need). Off,
  /// `eval` returns the exact Hessian, which may be indefinite.
  bool project_hessian = true;
  PsdProjectionOptions projection;

  bool validate(std::string* error) const { return projection.validate(error); }
};

namespace detail {
template <class F, class T, int V>
concept ObjectValueFunction = requires(const F& f, const Eigen::Matrix<T, V, 1>& u, Index e) {
  { f.template value<T>(u, e) };
};
}  // namespace detail

template <int Nodes, int DofsPerNode, class ValueFunction, int Variables = Nodes * DofsPerNode>
class AutoElementEnergy {
 public:
  static constexpr int kNodes = Nodes;
  static constexpr int kDofsPerNode = DofsPerNode;
  static constexpr int kLocalDofs = Nodes * DofsPerNode;
  static constexpr int kVariables = Variables;
  using Stencil = std::array<Index, Nodes>;
  using ElementVector = LocalVector<Nodes, DofsPerNode>;
  using ElementMatrix = LocalMatrix<Nodes, DofsPerNode>;
  using VariableMap = Eigen::Matrix<double, Variables, kLocalDofs>;
  using Variable = Eigen::Matrix<double, Variables, 1>;

  /// Variables = the local DOFs.
  /// @throws std::invalid_argument for invalid options.
  AutoElementEnergy(std::vector<Stencil> elements, ValueFunction value, AutoEnergyOptions options = {})
    requires(Variables == kLocalDofs)
      : AutoElementEnergy(std::move(elements), {}, std::move(value), options) {}

  /// Variables u = maps[e] · x (one map per element, or one for all; empty: the identity, which
  /// needs `Variables == kNodes · kDofsPerNode`).
  /// @throws std::invalid_argument for a wrong number of maps or invalid options.
  AutoElementEnergy(std::vector<Stencil> elements, std::vector<VariableMap> maps, ValueFunction value,
                    AutoEnergyOptions options = {})
      : elements_(std::move(elements)), maps_(std::move(maps)), value_(std::move(value)), options_(options) {
    std::string error;
    if (!options_.validate(&error)) throw std::invalid_argument("AutoElementEnergy: " + error);
    if (maps_.empty() && Variables != kLocalDofs)
      throw std::invalid_argument("AutoElementEnergy: " + std::to_string(Variables) +
                                  " variables need maps from the " + std::to_string(kLocalDofs) + " local DOFs");
    if (maps_.size() > 1 && maps_.size() != elements_.size())
      throw std::invalid_argument("AutoElementEnergy: " + std::to_string(maps_.size()) + " maps for " +
                                  std::to_string(elements_.size()) + " elements (give one per element, or one)");
  }

  Index num_elements() const { return static_cast<Index>(elements_.size()); }
  Stencil element_nodes(Index e) const { return elements_[static_cast<std::size_t>(e)]; }
  const AutoEnergyOptions& options() const { return options_; }
  const ValueFunction& value_function() const { return value_; }

  /// Value, and gradient / projected Hessian when asked for; +∞ (nothing written) where the
  /// value function is not finite.
  double eval(Index e, const ElementVector& x, ElementVector* g, ElementMatrix* H) const {
    if (H) {
      const auto [f, grad, hess] = derivatives<true>(e, x);
      if (!std::isfinite(f) || !grad.allFinite() || !hess.allFinite()) return std::numeric_limits<double>::infinity();
      Eigen::Matrix<double, Variables, Variables> M = hess;
      if (options_.project_hessian) project_psd(M, options_.projection);
      chain(e, grad, M, g, H);
      return f;
    }
    if (g) {
      const auto [f, grad, unused] = derivatives<false>(e, x);
      if (!std::isfinite(f) || !grad.allFinite()) return std::numeric_limits<double>::infinity();
      chain(e, grad, nullptr, g, nullptr);
      return f;
    }
    const double f = call(variables<double>(e, x), e);
    return std::isfinite(f) ? f : std::numeric_limits<double>::infinity();
  }

  /// The exact (unprojected) Hessian, for the finite-difference checker.
  void exact_hessian(Index e, const ElementVector& x, ElementMatrix& H) const {
    const auto [f, grad, hess] = derivatives<true>(e, x);
    chain(e, grad, hess, nullptr, &H);
  }

  double max_feasible_step(Index e, const ElementVector& x, const ElementVector& dx) const
    requires requires(const ValueFunction& v) {
      { v.max_feasible_step(e, x, dx) } -> std::convertible_to<double>;
    }
  {
    return value_.max_feasible_step(e, x, dx);
  }

 private:
  template <bool kHessian>
  struct Derivatives {
    double value;
    Variable gradient;
    std::conditional_t<kHessian, Eigen::Matrix<double, Variables, Variables>, Eigen::Matrix<double, 0, 0>> hessian;
  };

  const VariableMap* map(Index e) const {
    if (maps_.empty()) return nullptr;
    return maps_.size() == 1 ? &maps_.front() : &maps_[static_cast<std::size_t>(e)];
  }

  template <class T>
  Eigen::Matrix<T, Variables, 1> variables(Index e, const ElementVector& x) const {
    const VariableMap* A = map(e);
    if constexpr (Variables == kLocalDofs) {
      if (!A) return make_variables<T, Variables>(x);
    }
    return make_variables<T, Variables>(Variable(*A * x));
  }

  template <class T>
  T call(const Eigen::Matrix<T, Variables, 1>& u, Index e) const {
    if constexpr (detail::ObjectValueFunction<ValueFunction, T, Variables>)
      return T(value_.template value<T>(u, e));
    else
      return T(value_(u, e));
  }

  template <bool kHessian>
  Derivatives<kHessian> derivatives(Index e, const ElementVector& x) const {
    using D = Dual<Variables, kHessian>;
    const D f = call(variables<D>(e, x), e);
    Derivatives<kHessian> out{f.value(), f.gradient(), {}};
    if constexpr (kHessian) out.hessian = f.hessian();
    return out;
  }

  /// g = Aᵀ ∇ψ, H = Aᵀ M A (A = the identity without maps).
  void chain(Index e, const Variable& grad, const Eigen::Matrix<double, Variables, Variables>* M, ElementVector* g,
             ElementMatrix* H) const {
    const VariableMap* A = map(e);
    if (g) {
      if (A)
        g->noalias() = A->transpose() * grad;
      else
        *g = grad.template head<kLocalDofs>();
    }
    if (H && M) {
      if (A)
        H->noalias() = A->transpose() * (*M * *A);
      else
        *H = M->template topLeftCorner<kLocalDofs, kLocalDofs>();
    }
  }
  void chain(Index e, const Variable& grad, const Eigen::Matrix<double, Variables, Variables>& M, ElementVector* g,
             ElementMatrix* H) const {
    chain(e, grad, &M, g, H);
  }

  std::vector<Stencil> elements_;
  std::vector<VariableMap> maps_;
  ValueFunction value_;
  AutoEnergyOptions options_;
};

/// `AutoElementEnergy` over the local DOFs, with the value function's type deduced.
template <int Nodes, int DofsPerNode, class ValueFunction>
AutoElementEnergy<Nodes, DofsPerNode, ValueFunction> make_auto_energy(std::vector<std::array<Index, Nodes>> elements,
                                                                      ValueFunction value,
                                                                      AutoEnergyOptions options = {}) {
  return {std::move(elements), std::move(value), options};
}

/// `AutoElementEnergy` over the variables u = maps[e] · x, with the value function's type deduced.
template <int Nodes, int DofsPerNode, int Variables, class ValueFunction>
AutoElementEnergy<Nodes, DofsPerNode, ValueFunction, Variables> make_auto_energy(
    std::vector<std::array<Index, Nodes>> elements,
    std::vector<Eigen::Matrix<double, Variables, Nodes * DofsPerNode>> maps, ValueFunction value,
    AutoEnergyOptions options = {}) {
  return {std::move(elements), std::move(maps), std::move(value), options};
}

}  // namespace dd_opt
