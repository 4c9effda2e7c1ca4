#pragma once
/// @file
/// Geometric queries shared by the problems: the bounding-box border slabs that the DOT scripts
/// and deformation handles select, the facet measure behind the characteristic-norm stopping
/// target, and the count of inverted simplices (UV maps, deformations).

#include <dd_opt/core/types.hpp>

#include <Eigen/Dense>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace dd_opt::mesh {

/// Border slabs along the first coordinate (the original DOT code's handles): left = nodes with
/// x < x_min + r·Δx, right = nodes with x > x_max − r·Δx that are not left; both in increasing
/// node index. Empty for an empty point set.
std::pair<std::vector<Index>, std::vector<Index>> select_border_slabs(const Eigen::MatrixXd& rest_positions,
                                                                      double handle_ratio);

/// ‖l‖₂² with l_v = Σ_{e∋v} the area of e's face opposite v (tetrahedra: 4 columns of
/// `elements`, 3 of `positions`) or the length of the edge opposite v (triangles: 3 columns of
/// `elements`, positions in any dimension, so a surface mesh in 3D too): the mesh term of the
/// characteristic-norm target. std::invalid_argument for other element shapes.
double opposite_facet_norm_sq(const Eigen::MatrixXd& positions, const Eigen::MatrixXi& elements);

/// The number of simplices that are not positively oriented at `positions` (a row per vertex,
/// d = 2 or 3 columns; `elements` rows of d + 1 vertex indices): det[p₁ − p₀, …, p_d − p₀] is
/// not > 0, so inverted, degenerate and non-finite elements all count. Takes any Eigen matrix
/// expression, e.g. a row-major Map of a node-major DOF vector, without copying it.
/// std::invalid_argument when `elements` does not have d + 1 columns.
template <class Positions>
Index count_inverted(const Eigen::MatrixBase<Positions>& positions, const Eigen::MatrixXi& elements) {
  const Eigen::Index d = positions.cols();
  if ((d != 2 && d != 3) || elements.cols() != d + 1)
    throw std::invalid_argument("count_inverted: " + std::to_string(d) + " coordinates per vertex and " +
                                std::to_string(elements.cols()) +
                                " vertices per element (triangles in 2D or tetrahedra in 3D expected)");
  // A fixed column count (a Map of DOFs) compiles only its own branch.
  constexpr int kCols = Positions::ColsAtCompileTime;
  Index inverted = 0;
  for (Eigen::Index e = 0; e < elements.rows(); ++e) {
    double det = 0.0;
    if constexpr (kCols == 2 || kCols == Eigen::Dynamic) {
      if (d == 2) {
        Eigen::Matrix2d D;
        for (int k = 0; k < 2; ++k) D.col(k) = (positions.row(elements(e, k + 1)) - positions.row(elements(e, 0))).transpose();
        det = D.determinant();
      }
    }
    if constexpr (kCols == 3 || kCols == Eigen::Dynamic) {
      if (d == 3) {
        Eigen::Matrix3d D;
        for (int k = 0; k < 3; ++k) D.col(k) = (positions.row(elements(e, k + 1)) - positions.row(elements(e, 0))).transpose();
        det = D.determinant();
      }
    }
    if (!(det > 0.0)) ++inverted;
  }
  return inverted;
}

}  // namespace dd_opt::mesh
