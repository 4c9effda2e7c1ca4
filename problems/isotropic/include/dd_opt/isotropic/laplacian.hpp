#pragma once
/// @file
/// The rest-shape stiffness Laplacian of a simplex mesh: L = Σₑ wₑ GₑGₑᵀ, with Gₑ the
/// (d+1) × d gradients of the barycentric coordinates on element e's rest shape and wₑ its
/// weight (rest measure × scale). On triangles this is the cotangent Laplacian (times the
/// weights' scale); on tetrahedra its 3D analogue.
///
/// It is the per-coordinate constant matrix of L-BFGS-PD, of the Laplacian-initialized L-BFGS
/// of the distortion literature and of AQP's proxy (each up to a stiffness factor), and the
/// harmonic map's system matrix.
#include "dd_opt/core/types.hpp"
#include "dd_opt/isotropic/simplex_energy.hpp"

#include <Eigen/SparseCore>

#include <vector>

namespace dd_opt::isotropic {

/// Per-node Laplacian (`num_nodes` × `num_nodes`, lower triangle as the library's solvers take
/// it) of `energy`'s simplices, each weighted by `energy.weight(e)`.
///
/// Rows and columns of nodes with `fixed_nodes[v] != 0` (when given, one flag per node) hold
/// only `fixed_diagonal` on the diagonal, so the matrix stays SPD on the free subspace.
template <class Model, int d>
SparseMatrix rest_laplacian(const SimplexEnergy<Model, d>& energy, Index num_nodes,
                            const std::vector<char>* fixed_nodes = nullptr, double fixed_diagonal = 1.0) {
  auto is_fixed = [&](Index v) { return fixed_nodes && (*fixed_nodes)[static_cast<size_t>(v)] != 0; };
  std::vector<Eigen::Triplet<double, Index>> triplets;
  triplets.reserve(static_cast<size_t>(energy.num_elements()) * (d + 1) * (d + 2) / 2 + num_nodes);
  for (Index v = 0; v < num_nodes; ++v)
    if (is_fixed(v)) triplets.emplace_back(v, v, fixed_diagonal);
  for (Index e = 0; e < energy.num_elements(); ++e) {
    const Mat<d>& B = energy.rest_edge_inverse(e);  // Dₘ⁻¹: row i is ∇ of barycentric coordinate i+1
    Eigen::Matrix<double, d + 1, d> G;
    G.template bottomRows<d>() = B;
    G.row(0) = -B.colwise().sum();
    const Eigen::Matrix<double, d + 1, d + 1> K = energy.weight(e) * G * G.transpose();
    const auto nodes = energy.element_nodes(e);
    for (int a = 0; a <= d; ++a)
      for (int b = 0; b <= d; ++b) {
        const Index va = nodes[a], vb = nodes[b];
        if (va >= vb && !is_fixed(va) && !is_fixed(vb)) triplets.emplace_back(va, vb, K(a, b));
      }
  }
  SparseMatrix L(num_nodes, num_nodes);
  L.setFromTriplets(triplets.begin(), triplets.end());
  return L;
}

}  // namespace dd_opt::isotropic
