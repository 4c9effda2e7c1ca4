#pragma once
/// @file
/// Geometric queries on rest positions shared by the problems: the bounding-box border slabs
/// that the DOT scripts and deformation handles select, and the facet measure behind the
/// characteristic-norm stopping target.

#include <dd_opt/core/types.hpp>

#include <Eigen/Dense>

#include <utility>
#include <vector>

namespace dd_opt::mesh {

/// Border slabs along the first coordinate (the DOT reference §5.1): left = nodes with
/// x < x_min + r·Δx, right = nodes with x > x_max − r·Δx that are not left; both in increasing
/// node index. Empty for an empty point set.
std::pair<std::vector<Index>, std::vector<Index>> select_border_slabs(const Eigen::MatrixXd& rest_positions,
                                                                      double handle_ratio);

/// ‖l‖₂² with l_v = Σ_{e∋v} the area of e's face opposite v (tetrahedra: 4 columns of
/// `elements`, 3 of `positions`) or the length of the edge opposite v (triangles: 3 columns of
/// `elements`, positions in any dimension, so a surface mesh in 3D too): the mesh term of the
/// characteristic-norm target. std::invalid_argument for other element shapes.
double opposite_facet_norm_sq(const Eigen::MatrixXd& positions, const Eigen::MatrixXi& elements);

}  // namespace dd_opt::mesh
