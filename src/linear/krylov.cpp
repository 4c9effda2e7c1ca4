#include "dd_opt/linear/krylov.hpp"

#include <Eigen/IterativeLinearSolvers>

#include <algorithm>

namespace dd_opt {

namespace {
/// A caller's preconditioner in the form Eigen's iterative solvers take: nothing to compute, and
/// `solve` applies the function (counting the applications).
class FunctionPreconditioner {
 public:
  void set(const Preconditioner* apply) { apply_ = apply; }
  int applications() const { return applications_; }

  template <class M>
  FunctionPreconditioner& analyzePattern(const M&) { return *this; }
  template <class M>
  FunctionPreconditioner& factorize(const M&) { return *this; }
  template <class M>
  FunctionPreconditioner& compute(const M&) { return *this; }
  Eigen::ComputationInfo info() const { return Eigen::Success; }

  template <class Rhs>
  Vector solve(const Eigen::MatrixBase<Rhs>& r) const {
    Vector rv = r, z;
    (*apply_)(rv, z);
    ++applications_;
    return z;
  }

 private:
  const Preconditioner* apply_ = nullptr;
  mutable int applications_ = 0;
};
}  // namespace

KrylovResult preconditioned_cg(const SparseMatrix& lower, const Vector& b, Vector& x,
                               const Preconditioner& preconditioner, int max_iterations,
                               double relative_tolerance) {
  Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower, FunctionPreconditioner> cg;
  cg.preconditioner().set(&preconditioner);
  cg.setMaxIterations(max_iterations);
  cg.setTolerance(relative_tolerance);
  cg.compute(lower);
  x = cg.solve(b);
  KrylovResult result;
  result.relative_residual = cg.error();
  result.converged = cg.info() == Eigen::Success;
  // A step is one product with H and one preconditioner application; Eigen skips the step's
  // application when the step converges, and applies it after the last step of a solve that
  // does not. (A residual exactly at the threshold converges without that skip: the cap bounds
  // the count then.)
  const int applications = cg.preconditioner().applications();
  result.iterations = std::min(result.converged ? applications : applications - 1, max_iterations);
  result.finite = x.allFinite() && std::isfinite(result.relative_residual);
  if (!result.finite) result.converged = false;
  return result;
}

}  // namespace dd_opt
