#pragma once
// The machinery of the Ceres references on production energies: an energy that is a sum of small
// terms, each a ceres::AutoDiffFirstOrderFunction over its few local DOFs (differentiated by
// Ceres' Jets), assembled into one ceres::FirstOrderFunction over the free DOFs (Dirichlet DOFs
// eliminated: they keep the values of the full start vector). Ceres' GradientProblemSolver
// minimizes it; the reference must end in ceres::CONVERGENCE.
//
// Also: the 3×3 and 2×2 helpers the element functors need, written for a generic scalar (double
// or ceres::Jet), and Procrustes alignment for results defined up to a rigid motion.
//
// Include "ceres_first.hpp" before this file.

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace ceres_check {

/// E(q) = Σ_k f_k(x restricted to the DOFs of term k), x = the full DOF vector whose free
/// entries are q.
class ElementSum final : public ceres::FirstOrderFunction {
 public:
  /// `start`: the full DOF vector (fixed DOFs hold their prescribed values); `fixed`: 1 for a
  /// fixed DOF.
  ElementSum(Eigen::VectorXd start, const std::vector<char>& fixed) : start_(std::move(start)), free_(fixed.size(), -1) {
    for (std::size_t i = 0; i < fixed.size(); ++i)
      if (!fixed[i]) free_[i] = num_free_++;
  }

  /// Adds the term `functor` (owned) of the DOFs `dofs` (global indices, in the functor's order);
  /// `group` tags it for `group_value`.
  template <int K, class Functor>
  void add(const std::array<int, K>& dofs, Functor* functor, int group = 0) {
    Term t;
    t.function = std::make_unique<ceres::AutoDiffFirstOrderFunction<Functor, K>>(functor);
    t.dofs.assign(dofs.begin(), dofs.end());
    t.group = group;
    terms_.push_back(std::move(t));
  }

  int NumParameters() const override { return num_free_; }

  bool Evaluate(const double* q, double* cost, double* gradient) const override {
    if (gradient) std::fill(gradient, gradient + num_free_, 0.0);
    const Eigen::VectorXd x = full(q);
    double total = 0.0;
    double local[64], local_g[64];
    for (const Term& t : terms_) {
      const int k = static_cast<int>(t.dofs.size());
      for (int i = 0; i < k; ++i) local[i] = x[t.dofs[i]];
      double value = 0.0;
      if (!t.function->Evaluate(local, &value, gradient ? local_g : nullptr)) return false;
      total += value;
      if (gradient)
        for (int i = 0; i < k; ++i)
          if (const int f = free_[t.dofs[i]]; f >= 0) gradient[f] += local_g[i];
    }
    *cost = total;
    return std::isfinite(total);
  }

  /// The full DOF vector for the free values q.
  Eigen::VectorXd full(const double* q) const {
    Eigen::VectorXd x = start_;
    for (std::size_t i = 0; i < free_.size(); ++i)
      if (free_[i] >= 0) x[static_cast<Eigen::Index>(i)] = q[free_[i]];
    return x;
  }
  /// The free entries of a full DOF vector.
  std::vector<double> free_part(const Eigen::VectorXd& x) const {
    std::vector<double> q(static_cast<std::size_t>(num_free_));
    for (std::size_t i = 0; i < free_.size(); ++i)
      if (free_[i] >= 0) q[static_cast<std::size_t>(free_[i])] = x[static_cast<Eigen::Index>(i)];
    return q;
  }
  /// Σ of the terms of one group at the full DOF vector x (+inf where a term fails).
  double group_value(const Eigen::VectorXd& x, int group) const {
    double total = 0.0, local[64];
    for (const Term& t : terms_) {
      if (t.group != group) continue;
      for (std::size_t i = 0; i < t.dofs.size(); ++i) local[i] = x[t.dofs[i]];
      double value = 0.0;
      if (!t.function->Evaluate(local, &value, nullptr)) return HUGE_VAL;
      total += value;
    }
    return total;
  }
  /// The energy at a full DOF vector (+inf outside the domain).
  double value(const Eigen::VectorXd& x) const {
    double cost = 0.0;
    const std::vector<double> q = free_part(x);
    return Evaluate(q.data(), &cost, nullptr) ? cost : HUGE_VAL;
  }
  /// Max-norm of the free gradient at a full DOF vector.
  double gradient_max_norm(const Eigen::VectorXd& x) const {
    const std::vector<double> q = free_part(x);
    std::vector<double> g(q.size());
    double cost = 0.0;
    if (!Evaluate(q.data(), &cost, g.data())) return HUGE_VAL;
    double m = 0.0;
    for (double gi : g) m = std::max(m, std::abs(gi));
    return m;
  }

 private:
  struct Term {
    std::unique_ptr<ceres::FirstOrderFunction> function;
    std::vector<int> dofs;
    int group = 0;
  };
  Eigen::VectorXd start_;
  std::vector<int> free_;
  int num_free_ = 0;
  std::vector<Term> terms_;
};

/// What Ceres found.
struct CeresMinimum {
  Eigen::VectorXd x;  ///< full DOF vector
  double energy = 0.0;
  double gradient_max_norm = 0.0;
  ceres::GradientProblemSolver::Summary summary;
};

/// A FirstOrderFunction that forwards to one the caller keeps (GradientProblem owns, and
/// deletes, the function it is given).
class Borrowed final : public ceres::FirstOrderFunction {
 public:
  explicit Borrowed(const ceres::FirstOrderFunction& f) : f_(f) {}
  int NumParameters() const override { return f_.NumParameters(); }
  bool Evaluate(const double* q, double* cost, double* gradient) const override { return f_.Evaluate(q, cost, gradient); }

 private:
  const ceres::FirstOrderFunction& f_;
};

/// Minimizes `f` from `start_full` with Ceres' line-search BFGS (dense: these problems have at
/// most a few hundred DOFs) and tight tolerances, and requires ceres::CONVERGENCE.
inline CeresMinimum ceres_minimize(const ElementSum& f, const Eigen::VectorXd& start_full,
                                   ceres::LineSearchDirectionType direction = ceres::BFGS) {
  ceres::GradientProblem problem(new Borrowed(f));
  std::vector<double> q = f.free_part(start_full);
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = direction;
  options.line_search_type = ceres::WOLFE;
  options.max_lbfgs_rank = 30;
  options.max_num_iterations = 20000;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-16;
  options.logging_type = ceres::SILENT;
  CeresMinimum m;
  ceres::Solve(options, problem, q.data(), &m.summary);
  INFO(m.summary.FullReport());
  REQUIRE(m.summary.IsSolutionUsable());
  REQUIRE(m.summary.termination_type == ceres::CONVERGENCE);
  m.x = f.full(q.data());
  m.energy = m.summary.final_cost;
  m.gradient_max_norm = f.gradient_max_norm(m.x);
  return m;
}

// ---- small dense helpers for a generic scalar (row-major arrays) ---------------------------------

template <class T>
T det3(const T* A) {
  return A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) + A[2] * (A[3] * A[7] - A[4] * A[6]);
}

/// C = A B (3×3, row-major).
template <class T, class U>
void mul3(const T* A, const U* B, T* C) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

/// F = D_s D_m⁻¹ of a tet from its 12 local coordinates (node-major) and D_m⁻¹ (row-major).
template <class T>
void tet_deformation_gradient(const T* x, const double* dm_inv, T* F) {
  T Ds[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Ds[3 * r + c] = x[3 * (c + 1) + r] - x[r];
  mul3(Ds, dm_inv, F);
}

inline double part(double v) { return v; }
template <int N>
double part(const ceres::Jet<double, N>& v) {
  return v.a;
}
inline double change(double a, double b) { return std::abs(a - b); }
template <int N>
double change(const ceres::Jet<double, N>& a, const ceres::Jet<double, N>& b) {
  return std::max(std::abs(a.a - b.a), (a.v - b.v).cwiseAbs().maxCoeff());
}

/// The rotation R of the polar decomposition F = R S (det F > 0), by Newton's iteration
/// R ← ½ (R + R⁻ᵀ) from R = F, run until the value and every derivative part stop changing.
/// Smooth in F (no eigen-decomposition, so also at F = I where singular values coincide).
template <class T>
bool polar_rotation(const T* F, T* R) {
  for (int i = 0; i < 9; ++i) R[i] = F[i];
  for (int it = 0; it < 100; ++it) {
    // R⁻ᵀ = cof(R) / det R; the rows of cof(R) are cross products of the rows of R.
    T cof[9];
    for (int i = 0; i < 3; ++i) {
      const T* a = R + 3 * ((i + 1) % 3);
      const T* b = R + 3 * ((i + 2) % 3);
      cof[3 * i + 0] = a[1] * b[2] - a[2] * b[1];
      cof[3 * i + 1] = a[2] * b[0] - a[0] * b[2];
      cof[3 * i + 2] = a[0] * b[1] - a[1] * b[0];
    }
    const T det = R[0] * cof[0] + R[1] * cof[1] + R[2] * cof[2];
    if (!(part(det) > 0.0)) return false;
    double delta = 0.0;
    for (int i = 0; i < 9; ++i) {
      const T next = 0.5 * (R[i] + cof[i] / det);
      delta = std::max(delta, change(next, R[i]));
      R[i] = next;
    }
    if (delta < 1e-15) return true;
  }
  return false;
}

// ---- Procrustes ------------------------------------------------------------------------------------

/// The rotation + translation (no scaling, no reflection) that best maps the rows of `from` onto
/// the rows of `to` in the least-squares sense (Kabsch), applied to `from`.
inline Eigen::MatrixXd align_rigidly(const Eigen::MatrixXd& from, const Eigen::MatrixXd& to) {
  const Eigen::RowVectorXd cf = from.colwise().mean(), ct = to.colwise().mean();
  const Eigen::MatrixXd A = from.rowwise() - cf, B = to.rowwise() - ct;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A.transpose() * B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::MatrixXd D = Eigen::MatrixXd::Identity(from.cols(), from.cols());
  D(from.cols() - 1, from.cols() - 1) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::MatrixXd R = svd.matrixV() * D * svd.matrixU().transpose();  // to ≈ R from
  return ((A * R.transpose()).rowwise() + ct);
}

}  // namespace ceres_check
