#include "dd_opt/linear/eigenvalues.hpp"

#include <Eigen/Eigenvalues>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dd_opt {

std::optional<double> largest_eigenvalue(const SparseMatrix& lower, double relative_tolerance) {
  const Index n = lower.rows();
  if (n == 0 || lower.cols() != n) return std::nullopt;
  for (Index k = 0; k < lower.nonZeros(); ++k)
    if (!std::isfinite(lower.valuePtr()[k])) return std::nullopt;
  if (n == 1) return lower.coeff(0, 0);
  if (n <= 3) {  // Lanczos needs a subspace larger than one Ritz value; a dense solve is exact here.
    const Eigen::MatrixXd full = SparseMatrix(lower.selfadjointView<Eigen::Lower>()).toDense();
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(full, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  }
  using Product = Spectra::SparseSymMatProd<double, Eigen::Lower, Eigen::ColMajor, Index>;
  Product product(lower);
  Spectra::SymEigsSolver<Product> lanczos(product, 1, std::min<Index>(n, 20));
  lanczos.init();  // Spectra's fixed default start vector: the same answer on every run
  lanczos.compute(Spectra::SortRule::LargestAlge, 1000, relative_tolerance);
  if (lanczos.info() != Spectra::CompInfo::Successful) return std::nullopt;
  return lanczos.eigenvalues()[0];
}

SymmetricEigen symmetric_eigen(const Eigen::MatrixXd& A, bool with_vectors) {
  SymmetricEigen result;
  const Eigen::Index n = A.rows();
  if (A.cols() != n)
    throw std::invalid_argument("symmetric_eigen: the matrix is " + std::to_string(n) + " x " +
                                std::to_string(A.cols()) + ", not square");
  if (n == 0) return result;  // Eigen's solver does not take an empty matrix
  const auto not_a_number = [&] {
    result.values = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
    if (with_vectors) result.vectors = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
    return result;
  };
  if (!Eigen::MatrixXd(A.triangularView<Eigen::Lower>()).allFinite()) return not_a_number();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A, with_vectors ? Eigen::ComputeEigenvectors
                                                                            : Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return not_a_number();
  result.values = eig.eigenvalues();
  if (with_vectors) result.vectors = eig.eigenvectors();
  return result;
}

}  // namespace dd_opt
