#include "dd_opt/uv/initial_map.hpp"

#include "dd_opt/isotropic/distortion_models.hpp"
#include "dd_opt/isotropic/laplacian.hpp"
#include "dd_opt/isotropic/simplex_energy.hpp"
#include "dd_opt/linear/sparse_cholesky.hpp"
#include "dd_opt/uv/disk.hpp"

#include <Eigen/SparseCore>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace dd_opt::uv {

namespace {

/// Solves L_II u_I = −L_IB u_B per coordinate, L given as its lower triangle over all vertices.
Eigen::MatrixXd dirichlet_solve(const SparseMatrix& lower, const std::vector<Index>& boundary,
                                const Eigen::MatrixXd& boundary_uv) {
  const Index n = static_cast<Index>(lower.rows());
  std::vector<Index> interior_index(static_cast<size_t>(n), -1);
  std::vector<char> on_boundary(static_cast<size_t>(n), 0);
  Eigen::MatrixXd uv = Eigen::MatrixXd::Zero(n, 2);
  for (size_t k = 0; k < boundary.size(); ++k) {
    on_boundary[boundary[k]] = 1;
    uv.row(boundary[k]) = boundary_uv.row(static_cast<Eigen::Index>(k));
  }
  Index ni = 0;
  for (Index v = 0; v < n; ++v)
    if (!on_boundary[v]) interior_index[v] = ni++;
  if (ni == 0) return uv;
  std::vector<Eigen::Triplet<double, Index>> triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(ni, 2);
  for (Index j = 0; j < lower.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(lower, j); it; ++it) {
      const Index i = static_cast<Index>(it.row());
      const double w = it.value();
      const Index a = interior_index[i], b = interior_index[j];
      if (a >= 0 && b >= 0)
        triplets.emplace_back(std::max(a, b), std::min(a, b), w);
      else if (a >= 0)
        rhs.row(a) -= w * uv.row(j);
      else if (b >= 0)
        rhs.row(b) -= w * uv.row(i);
    }
  SparseMatrix A(ni, ni);
  A.setFromTriplets(triplets.begin(), triplets.end());
  SparseCholesky solver;
  if (solver.compute(A) != LinearSolverStatus::kSuccess)
    throw std::runtime_error("initial map: the Laplace system could not be factorized (" +
                             std::string(to_string(solver.status())) + ")");
  for (int c = 0; c < 2; ++c) {
    Vector b = rhs.col(c), x;
    if (solver.solve(b, x) != LinearSolverStatus::kSuccess)
      throw std::runtime_error("initial map: the Laplace solve failed");
    for (Index v = 0; v < n; ++v)
      if (interior_index[v] >= 0) uv(v, c) = x[interior_index[v]];
  }
  return uv;
}

/// Lower triangle of the graph Laplacian with unit edge weights (Tutte).
SparseMatrix uniform_laplacian(const Eigen::MatrixXi& F, Index n) {
  std::vector<Eigen::Triplet<double, Index>> triplets;
  for (Eigen::Index t = 0; t < F.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Index a = F(t, k), b = F(t, (k + 1) % 3);
      // Each half-edge adds half of its edge: interior edges (the only ones at interior
      // vertices, whose rows are solved for) get weight 1 in all.
      triplets.emplace_back(std::max(a, b), std::min(a, b), -0.5);
      triplets.emplace_back(a, a, 0.5);
      triplets.emplace_back(b, b, 0.5);
    }
  SparseMatrix L(n, n);
  L.setFromTriplets(triplets.begin(), triplets.end());
  return L;
}

}  // namespace

InitialMap harmonic_initial_map(const mesh::SurfaceMesh& mesh, const std::vector<Index>& boundary,
                                InitialWeights weights) {
  const Index n = static_cast<Index>(mesh.vertices.rows());
  const Eigen::MatrixXi& F = mesh.faces;
  std::vector<double> areas;
  std::vector<Eigen::Matrix2d> frames = rest_frames(mesh, areas);
  double total_area = 0.0;
  for (double a : areas) total_area += a;

  // Boundary on the circle of the surface's area, by cumulative arc length. The loop follows the
  // faces' orientation, so the interior lies to its left: counter-clockwise keeps faces positive.
  const size_t nb = boundary.size();
  std::vector<double> arc(nb + 1, 0.0);
  for (size_t k = 0; k < nb; ++k)
    arc[k + 1] = arc[k] + (mesh.vertices.row(boundary[(k + 1) % nb]) - mesh.vertices.row(boundary[k])).norm();
  const double radius = std::sqrt(total_area / std::numbers::pi);
  Eigen::MatrixXd circle(static_cast<Eigen::Index>(nb), 2);
  for (size_t k = 0; k < nb; ++k) {
    const double theta = 2.0 * std::numbers::pi * arc[k] / arc[nb];
    circle.row(static_cast<Eigen::Index>(k)) << radius * std::cos(theta), radius * std::sin(theta);
  }

  auto orient = [&](Eigen::MatrixXd& uv) {
    // Mirror if most faces came out clockwise (a loop traversed against the faces' order).
    if (2 * count_flipped(F, uv) > F.rows()) uv.col(1) *= -1.0;
  };

  InitialMap result;
  if (weights == InitialWeights::kCotan) {
    std::vector<isotropic::SimplexEnergy<isotropic::SymmetricDirichlet, 2>::Simplex> simplices(
        static_cast<size_t>(F.rows()));
    for (Eigen::Index t = 0; t < F.rows(); ++t) simplices[t] = {F(t, 0), F(t, 1), F(t, 2)};
    const isotropic::SimplexEnergy<isotropic::SymmetricDirichlet, 2> shape(std::move(simplices), frames, areas,
                                                                        isotropic::SymmetricDirichlet{});
    Eigen::MatrixXd uv = dirichlet_solve(isotropic::rest_laplacian(shape, n), boundary, circle);
    orient(uv);
    result.cotan_flipped = count_flipped(F, uv);
    if (result.cotan_flipped == 0 && uv.allFinite()) {
      result.uv = std::move(uv);
      result.weights = InitialWeights::kCotan;
      return result;
    }
  }
  Eigen::MatrixXd uv = dirichlet_solve(uniform_laplacian(F, n), boundary, circle);
  orient(uv);
  if (const Index flipped = count_flipped(F, uv); flipped != 0 || !uv.allFinite())
    throw std::runtime_error("initial map: the Tutte map flips " + std::to_string(flipped) +
                             " faces");
  result.uv = std::move(uv);
  result.weights = InitialWeights::kUniform;
  return result;
}

}  // namespace dd_opt::uv
