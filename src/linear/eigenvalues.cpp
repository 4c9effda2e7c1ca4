#include "dd_opt/linear/eigenvalues.hpp"

#include <Eigen/Eigenvalues>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymEigsSolver.h>

#include <algorithm>
#include <cmath>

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

}  // namespace dd_opt
