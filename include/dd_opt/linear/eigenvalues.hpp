#pragma once
/// @file
/// Eigenvalues of symmetric matrices: the extreme ones of a sparse matrix (Spectra's implicitly
/// restarted Lanczos) and all of a small dense one (Eigen's `SelfAdjointEigenSolver`).
///
/// Part of `dd_opt::linear` (compiled; Spectra is a private, header-only dependency). The dense
/// solver is compiled here once, for `Eigen::MatrixXd`: instantiated in a unit, it costs that
/// unit tens of seconds of optimised compilation, more than any other piece of Eigen.

#include "dd_opt/core/types.hpp"

#include <optional>

namespace dd_opt {

/// The largest eigenvalue of the symmetric matrix whose **lower triangle** is `lower`, to a
/// relative accuracy of about `relative_tolerance`; nullopt when the matrix is not square or
/// empty, holds a non-finite entry, or Lanczos does not converge. Deterministic (fixed start
/// vector).
std::optional<double> largest_eigenvalue(const SparseMatrix& lower, double relative_tolerance = 1e-6);

/// The eigendecomposition A = Q diag(values) Qᵀ of a dense symmetric matrix.
struct SymmetricEigen {
  Eigen::VectorXd values;   ///< ascending
  Eigen::MatrixXd vectors;  ///< orthonormal columns, `vectors.col(k)` for `values[k]`; empty if not asked for
};

/// The eigenvalues (and, with `with_vectors`, the eigenvectors) of the symmetric matrix whose
/// **lower triangle** is that of the square matrix `A` (Householder tridiagonalisation and
/// implicit symmetric QR; the upper triangle is not read). When an entry of that triangle is not
/// finite, or the iteration does not converge, every value (and every vector entry, if asked
/// for) is NaN. An empty `A` gives empty results; a non-square one throws
/// `std::invalid_argument`.
SymmetricEigen symmetric_eigen(const Eigen::MatrixXd& A, bool with_vectors = true);

}  // namespace dd_opt
