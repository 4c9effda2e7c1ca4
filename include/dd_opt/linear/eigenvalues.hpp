#pragma once
/// @file
/// Extreme eigenvalues of sparse symmetric matrices (Spectra's implicitly restarted Lanczos).
///
/// Part of `dd_opt::linear` (compiled; Spectra is a private, header-only dependency).

#include "dd_opt/core/types.hpp"

#include <optional>

namespace dd_opt {

/// The largest eigenvalue of the symmetric matrix whose **lower triangle** is `lower`, to a
/// relative accuracy of about `relative_tolerance`; nullopt when the matrix is not square or
/// empty, holds a non-finite entry, or Lanczos does not converge. Deterministic (fixed start
/// vector).
std::optional<double> largest_eigenvalue(const SparseMatrix& lower, double relative_tolerance = 1e-6);

}  // namespace dd_opt
