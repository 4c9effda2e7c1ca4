#pragma once
/// @file
/// A per-node quadratic term ½ Σᵢ wᵢ ‖xᵢ − tᵢ‖², e.g. lumped inertia ½ Σ mᵢ ‖xᵢ − x̃ᵢ‖².

#include "dd_opt/energy/element_energy.hpp"

#include <stdexcept>
#include <vector>

namespace dd_opt {

/// One "element" per node: a stencil of one node with `D` DOFs. The weights and targets are
/// public so a time stepper can update the targets (the predictor x̃) between solves.
template <int D>
class NodalQuadratic {
 public:
  static constexpr int kNodes = 1;
  static constexpr int kDofsPerNode = D;

  NodalQuadratic() = default;
  /// @param weights one weight per node (e.g. lumped masses); must be ≥ 0.
  /// @param targets node-major targets, `D * weights.size()` values.
  NodalQuadratic(std::vector<double> weights, Vector targets)
      : weights_(std::move(weights)), targets_(std::move(targets)) {
    if (targets_.size() != static_cast<Eigen::Index>(weights_.size()) * D)
      throw std::invalid_argument("NodalQuadratic: targets must have D values per node");
  }

  Index num_elements() const { return static_cast<Index>(weights_.size()); }
  std::array<Index, 1> element_nodes(Index e) const { return {e}; }

  double eval(Index e, const LocalVector<1, D>& x, LocalVector<1, D>* g, LocalMatrix<1, D>* H) const {
    const double w = weights_[e];
    const LocalVector<1, D> r = x - targets_.template segment<D>(static_cast<Eigen::Index>(e) * D);
    if (g) *g = w * r;
    if (H) *H = w * LocalMatrix<1, D>::Identity();
    return 0.5 * w * r.squaredNorm();
  }
  void exact_hessian(Index e, const LocalVector<1, D>&, LocalMatrix<1, D>& H) const {
    H = weights_[e] * LocalMatrix<1, D>::Identity();
  }

  const std::vector<double>& weights() const { return weights_; }
  std::vector<double>& weights() { return weights_; }
  const Vector& targets() const { return targets_; }
  Vector& targets() { return targets_; }

 private:
  std::vector<double> weights_;
  Vector targets_;
};

}  // namespace dd_opt
