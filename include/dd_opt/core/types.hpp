#pragma once
/// @file
/// Basic types shared by the whole library.

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <cstdint>

namespace dd_opt {

/// Index of a node, an element or a degree of freedom. CHOLMOD's and Eigen's default sparse
/// index type is `int`, so the library uses it throughout (meshes of up to ~2e8 DOFs).
using Index = int;

using Vector = Eigen::VectorXd;
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, Index>;

/// Fixed-size element-local vector and matrix for an element of `N` nodes with `D` DOFs each.
template <int N, int D>
using LocalVector = Eigen::Matrix<double, N * D, 1>;
template <int N, int D>
using LocalMatrix = Eigen::Matrix<double, N * D, N * D>;

}  // namespace dd_opt
