#include "dd_opt/elastodynamics/admm_pd.hpp"

#include "dd_opt/isotropic/signed_svd.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace dd_opt::elastodynamics {

template <class Model, int d>
AdmmPd<Model, d>::AdmmPd(const Objective& objective, SparseMatrix matrix, double stiffness, AdmmPdOptions options,
                         LinearSolverType linear_solver)
    : objective_(objective),
      matrix_(std::move(matrix)),
      stiffness_(stiffness),
      options_(std::move(options)),
      solver_(linear_solver) {
  const Index n = objective_.num_nodes();
  if (matrix_.rows() != n || matrix_.cols() != n)
    throw std::invalid_argument("ADMM-PD: the x-update matrix must be " + std::to_string(n) + " x " +
                                std::to_string(n));
  if (!(stiffness_ > 0.0) || !std::isfinite(stiffness_))
    throw std::invalid_argument("ADMM-PD: the stiffness K must be finite and > 0");
  // The x-update's right-hand side uses weights computed here; the matrix must use the same ones.
  Vector diagonal = Vector::Zero(n);
  const auto& masses = objective_.template term<0>().weights();
  for (Index v = 0; v < n; ++v) diagonal[v] = node_fixed(v) ? 1.0 : objective_.weight(0) * masses[v];
  const auto& elastic = objective_.template term<1>();
  for (Index e = 0; e < elastic.num_elements(); ++e) {
    const Mat& B = elastic.rest_edge_inverse(e);
    const auto nodes = elastic.element_nodes(e);
    for (int a = 0; a <= d; ++a) {
      if (node_fixed(nodes[a])) continue;
      const isotropic::Vec<d> ga = a == 0 ? isotropic::Vec<d>(-B.colwise().sum().transpose())
                                          : isotropic::Vec<d>(B.row(a - 1).transpose());
      diagonal[nodes[a]] += element_weight(e) * ga.squaredNorm();
    }
  }
  const Vector given = matrix_.diagonal();
  if ((given - diagonal).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, diagonal.cwiseAbs().maxCoeff()))
    throw std::invalid_argument("ADMM-PD: the x-update matrix does not match the objective's masses and weights K h^2 V_e");
}

template <class Model, int d>
double AdmmPd<Model, d>::element_weight(Index e) const {
  return objective_.weight(1) * objective_.template term<1>().weight(e) * stiffness_;
}

template <class Model, int d>
typename AdmmPd<Model, d>::Mat AdmmPd<Model, d>::deformation_gradient(Index e, const Vector& x) const {
  const auto& elastic = objective_.template term<1>();
  return elastic.deformation_gradient(e, gather_element(elastic, e, x));
}

template <class Model, int d>
void AdmmPd<Model, d>::local_step(const Vector& x) {
  const auto& elastic = objective_.template term<1>();
  const Index m = elastic.num_elements();
  tbb::parallel_for(tbb::blocked_range<Index>(0, m, 256), [&](const tbb::blocked_range<Index>& r) {
    for (Index e = r.begin(); e < r.end(); ++e) {
      const Mat F = deformation_gradient(e, x);
      const Mat y = F + u_[e];
      const isotropic::SignedSvd<d> svd = isotropic::signed_svd(y);
      const isotropic::Vec<d> sigma =
          admm_pd_local_singular_values<Model, d>(elastic.model(e), svd.sigma, stiffness_, options_);
      z_[e] = svd.U * sigma.asDiagonal() * svd.V.transpose();
      u_[e] += F - z_[e];
    }
  });
}

template <class Model, int d>
bool AdmmPd<Model, d>::global_step(Vector& x) {
  const Index n = objective_.num_nodes();
  const auto& inertia = objective_.template term<0>();
  const auto& masses = inertia.weights();
  const Vector& x_tilde = inertia.targets();
  const auto& elastic = objective_.template term<1>();
  // Node-major right-hand side: M x̃ + Σₑ wₑ (zₑ − uₑ − F_fixed,ₑ) gₙ on free nodes, where
  // F_fixed,ₑ = Σ_{fixed m ∈ e} x_m g_mᵀ moves the couplings to fixed nodes to the right.
  rhs_.setZero(x.size());
  for (Index v = 0; v < n; ++v)
    if (!node_fixed(v))
      rhs_.template segment<d>(static_cast<Eigen::Index>(v) * d) =
          objective_.weight(0) * masses[v] * x_tilde.template segment<d>(static_cast<Eigen::Index>(v) * d);
  for (Index e = 0; e < elastic.num_elements(); ++e) {
    const Mat& B = elastic.rest_edge_inverse(e);
    const auto nodes = elastic.element_nodes(e);
    Eigen::Matrix<double, d, d + 1> G;  // columns: shape-function gradients gₙ
    G.template rightCols<d>() = B.transpose();
    G.col(0) = -G.template rightCols<d>().rowwise().sum();
    Mat T = z_[e] - u_[e];
    bool any_free = false;
    for (int a = 0; a <= d; ++a) {
      if (node_fixed(nodes[a]))
        T -= x.template segment<d>(static_cast<Eigen::Index>(nodes[a]) * d) * G.col(a).transpose();
      else
        any_free = true;
    }
    if (!any_free) continue;
    const double w = element_weight(e);
    const Eigen::Matrix<double, d, d + 1> contribution = w * T * G;
    for (int a = 0; a <= d; ++a)
      if (!node_fixed(nodes[a])) rhs_.template segment<d>(static_cast<Eigen::Index>(nodes[a]) * d) += contribution.col(a);
  }
  rhs_c_.resize(n);
  for (int c = 0; c < d; ++c) {
    for (Index v = 0; v < n; ++v)
      rhs_c_[v] = node_fixed(v) ? x[static_cast<Eigen::Index>(v) * d + c] : rhs_[static_cast<Eigen::Index>(v) * d + c];
    if (solver_.solve(rhs_c_, sol_c_) != LinearSolverStatus::kSuccess) return false;
    for (Index v = 0; v < n; ++v)
      if (!node_fixed(v)) x[static_cast<Eigen::Index>(v) * d + c] = sol_c_[v];
  }
  return x.allFinite();
}

template <class Model, int d>
SolverSummary AdmmPd<Model, d>::solve(Vector& x) {
  SolveBook book("admm-pd", options_.stopping, options_.callback, options_.keep_records);
  SolverSummary& summary = book.summary;
  summary.options = options_.record();
  if (!validate_solve(options_, objective_, x, summary)) return summary;
  auto finish = [&]() {
    return book.finish();
  };
  Vector g;
  double f;
  if (!book.start(objective_, x, g, f)) return finish();
  if (!factorized_) {
    Stopwatch sw;
    const LinearSolverStatus s = solver_.compute(matrix_);
    summary.time.factorization += sw.seconds();
    ++factorizations_;
    ++summary.factorizations;
    if (s != LinearSolverStatus::kSuccess) {
      summary.termination = TerminationType::kLinearSolverFailed;
      summary.message = "factorization of M + D'WD failed: " + std::string(to_string(s));
      return finish();
    }
    factorized_ = true;
  }

  // z = F(x₀), u = 0.
  const Index m = objective_.template term<1>().num_elements();
  z_.resize(m);
  u_.assign(m, Mat::Zero());
  for (Index e = 0; e < m; ++e) z_[e] = deformation_gradient(e, x);

  Vector x_new, g_new;
  for (int it = 1; book.running(it); ++it) {
    Stopwatch iteration_time;
    IterationRecord rec;
    rec.iteration = it;
    PhaseTimes& t = rec.time;
    x_new = x;
    bool ok;
    {
      Stopwatch sw;
      local_step(x);
      ok = global_step(x_new);
      t.direction += sw.seconds();
    }
    double f_new = 0.0;
    if (!admm_evaluate_iterate(objective_, ok, x_new, f_new, g_new, it, rec, iteration_time, book)) break;
    rec.step = 1.0;
    admm_accept_iterate(x, x_new, g, g_new, f, f_new, rec, iteration_time, book);
  }
  return finish();
}

template <class Model, int d>
std::unique_ptr<Method<TimeStepObjective<Model, d>>> make_admm_pd_method(const TimeStepObjective<Model, d>& objective,
                                                                         SparseMatrix matrix, double stiffness,
                                                                         const SolverOptions& options,
                                                                         LinearSolverType linear_solver) {
  AdmmPdOptions o = admm_options_from<AdmmPdOptions>(options);
  return std::make_unique<SolverMethod<TimeStepObjective<Model, d>, AdmmPd<Model, d>>>(
      "admm-pd", AdmmPd<Model, d>(objective, std::move(matrix), stiffness, std::move(o), linear_solver));
}

#define DD_OPT_INSTANTIATE_ADMM_PD(MODEL, D)                                                                  \
  template class AdmmPd<MODEL, D>;                                                                            \
  template std::unique_ptr<Method<TimeStepObjective<MODEL, D>>> make_admm_pd_method<MODEL, D>(                \
      const TimeStepObjective<MODEL, D>&, SparseMatrix, double, const SolverOptions&, LinearSolverType);

DD_OPT_ELASTODYNAMICS_MODELS(DD_OPT_INSTANTIATE_ADMM_PD)

#undef DD_OPT_INSTANTIATE_ADMM_PD

}  // namespace dd_opt::elastodynamics
