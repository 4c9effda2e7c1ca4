#pragma once
/// @file
/// The element-energy concept: the one thing a user writes to use dd_opt.
///
/// An energy is a sum over elements. Each element has a fixed stencil of `kNodes` nodes with
/// `kDofsPerNode` DOFs each; the global DOF vector is node-major (`x[node * kDofsPerNode + k]`).
/// For one element and its local DOFs (the stencil's nodes' DOFs, stacked in stencil order)
/// the energy gives its value, its gradient and a **positive semi-definite** (projected)
/// approximation of its Hessian. The library assembles these into global quantities
/// (`assembly/element_objective.hpp`) and builds DOT's subdomain matrices from them.
///
/// Required members of a type `E` modelling `ElementEnergy`:
///
/// | member | meaning |
/// |---|---|
/// | `static constexpr int kNodes` | nodes per element (1 for per-node terms, 3 for triangles, 4 for tets) |
/// | `static constexpr int kDofsPerNode` | DOFs per node (2 or 3 for positions) |
/// | `Index num_elements() const` | number of elements |
/// | `std::array<Index, kNodes> element_nodes(Index e) const` | the stencil of element `e` |
/// | `double eval(Index e, const LocalVector& x, LocalVector* g, LocalMatrix* H) const` | value of element `e` at local DOFs `x`; writes the gradient into `*g` and the PSD-projected Hessian into `*H` when they are not null |
///
/// `eval` may return `+infinity` for a state outside the energy's domain (e.g. an inverted
/// triangle for a barrier-type distortion energy); it then need not fill `g` or `H`. It must be
/// safe to call concurrently for different elements (it is `const`).
///
/// Optional members, detected at compile time:
///
/// | member | meaning |
/// |---|---|
/// | `double max_feasible_step(Index e, const LocalVector& x, const LocalVector& dx) const` | largest `t > 0` (may be `+inf`) such that `x + s dx` stays in the domain for all `s` in `[0, t)`; line searches clamp to the minimum over elements |
/// | `bool is_valid(Index e, const LocalVector& x) const` | whether `x` is in the element's domain without evaluating it (default: `eval` is finite); used by `ElementObjective::is_feasible` |
/// | `void exact_hessian(Index e, const LocalVector& x, LocalMatrix& H) const` | the unprojected Hessian, used by the finite-difference checker |
/// | `double domain_constraint(Index e, const LocalVector& x, LocalVector* gradient) const` | a smooth function c_e of the element's DOFs that is positive exactly on its domain (det F for a barrier simplex), with its gradient into `*gradient` when not null; BCQN's cure linearizes it (solvers/bcqn.hpp) |

#include "dd_opt/core/types.hpp"

#include <array>
#include <concepts>

namespace dd_opt {

template <class E>
using ElementVector = LocalVector<E::kNodes, E::kDofsPerNode>;
template <class E>
using ElementMatrix = LocalMatrix<E::kNodes, E::kDofsPerNode>;

template <class E>
concept ElementEnergy =
    requires(const E& energy, Index e, const ElementVector<E>& x, ElementVector<E>* g,
             ElementMatrix<E>* H) {
      requires E::kNodes >= 1;
      requires E::kDofsPerNode >= 1;
      { energy.num_elements() } -> std::convertible_to<Index>;
      { energy.element_nodes(e) } -> std::convertible_to<std::array<Index, E::kNodes>>;
      { energy.eval(e, x, g, H) } -> std::convertible_to<double>;
    };

/// The energy bounds the feasible step of its elements (e.g. the largest non-inverting step).
template <class E>
concept HasMaxFeasibleStep =
    ElementEnergy<E> && requires(const E& energy, Index e, const ElementVector<E>& x) {
      { energy.max_feasible_step(e, x, x) } -> std::convertible_to<double>;
    };

/// The energy can say whether an element state is valid without evaluating it.
template <class E>
concept HasValidity = ElementEnergy<E> && requires(const E& energy, Index e, const ElementVector<E>& x) {
  { energy.is_valid(e, x) } -> std::convertible_to<bool>;
};

/// The energy's domain is {x : c_e(x) > 0} for a smooth c_e it can evaluate and differentiate.
template <class E>
concept HasDomainConstraint =
    ElementEnergy<E> && requires(const E& energy, Index e, const ElementVector<E>& x, ElementVector<E>* g) {
      { energy.domain_constraint(e, x, g) } -> std::convertible_to<double>;
    };

/// The energy exposes its exact (unprojected) Hessian, so finite differences can check it.
template <class E>
concept HasExactHessian =
    ElementEnergy<E> && requires(const E& energy, Index e, const ElementVector<E>& x, ElementMatrix<E>& H) {
      energy.exact_hessian(e, x, H);
    };

/// Gathers the local DOFs of element `e` from the global node-major vector `x`.
template <ElementEnergy E>
ElementVector<E> gather_element(const E& energy, Index e, const Vector& x) {
  constexpr int D = E::kDofsPerNode;
  ElementVector<E> local;
  const auto nodes = energy.element_nodes(e);
  for (int a = 0; a < E::kNodes; ++a)
    for (int k = 0; k < D; ++k) local[a * D + k] = x[static_cast<Eigen::Index>(nodes[a]) * D + k];
  return local;
}

}  // namespace dd_opt
