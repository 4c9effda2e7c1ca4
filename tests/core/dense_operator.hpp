#pragma once
// The dense matrix of an initial inverse-Hessian operator on the free DOFs, built column by column
// from the operator applied to unit vectors, and its extreme eigenvalues: a small operator's
// symmetry and positive definiteness checked on the whole free subspace, not on sample vectors.

#include "dd_opt/core/types.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "dd_opt/solvers/summary.hpp"

#include <Eigen/Dense>

#include <cstdint>
#include <vector>

namespace test_support {

struct DenseOperator {
  Eigen::MatrixXd matrix;         ///< free × free block of the operator
  double max_fixed_output = 0.0;  ///< largest |r_i| on a fixed DOF over all unit inputs
  double asymmetry() const { return (matrix - matrix.transpose()).norm() / matrix.norm(); }
  /// Eigenvalues of the symmetric part, ascending.
  Eigen::VectorXd eigenvalues() const {
    return dd_opt::symmetric_eigen(0.5 * (matrix + matrix.transpose()), false).values;
  }
};

template <class Op>
DenseOperator dense_operator(Op& op, const std::vector<std::uint8_t>& fixed) {
  std::vector<dd_opt::Index> free;
  for (dd_opt::Index i = 0; i < static_cast<dd_opt::Index>(fixed.size()); ++i)
    if (!fixed[i]) free.push_back(i);
  const auto m = static_cast<Eigen::Index>(free.size());
  DenseOperator d;
  d.matrix.resize(m, m);
  dd_opt::PhaseTimes t;
  dd_opt::Vector e = dd_opt::Vector::Zero(static_cast<Eigen::Index>(fixed.size())), r;
  for (Eigen::Index j = 0; j < m; ++j) {
    e[free[j]] = 1.0;
    op.apply(e, r, t);
    e[free[j]] = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) d.matrix(i, j) = r[free[i]];
    for (std::size_t i = 0; i < fixed.size(); ++i)
      if (fixed[i]) d.max_fixed_output = std::max(d.max_fixed_output, std::abs(r[static_cast<Eigen::Index>(i)]));
  }
  return d;
}

}  // namespace test_support
