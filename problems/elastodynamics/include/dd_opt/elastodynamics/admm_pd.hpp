#pragma once
/// @file
/// ADMM-PD (Overby et al. 2017, "ADMM ⊇ Projective Dynamics"; a baseline of the original DOT
/// code) for one backward-Euler time step of the elastodynamics objective
///
///     E(x) = ½ Σᵢ mᵢ ‖xᵢ − x̃ᵢ‖² + Σₑ aₑ Ψ(Fₑ(x)),      aₑ = h² Vₑ,
///
/// split as z_e ≈ F_e(x) with the scaled augmented Lagrangian
/// Σₑ (wₑ/2) ‖Fₑ(x) − zₑ + uₑ‖²_F, wₑ = aₑ K, K = λ + 2μ/3 (the bulk modulus). Per ADMM iteration:
///
/// 1. **z-update**, per element (in parallel): zₑ = argmin_z aₑ Ψ(z) + (wₑ/2)‖z − yₑ‖²_F with
///    yₑ = Fₑ(x) + uₑ. Ψ is isotropic, so z shares yₑ's (signed) singular vectors and only its
///    singular values σ are solved for: Newton on f(σ) = ψ̂(σ) + (K/2)‖σ − σ_y‖² with the
///    PSD-projected ∂²ψ̂/∂σ² + K I, a halving line search from 1 (non-increase), at most
///    `max_local_iterations` (100) Newton steps, stopping when the relative change of f falls
///    below `local_tolerance · α` (1e-3 · α, α the step just accepted) or its gradient vanishes;
///    starting from σ_y.
/// 2. **dual update**: uₑ += Fₑ(x) − zₑ.
/// 3. **x-update**: (M + Dᵀ W D) x = M x̃ + Dᵀ W (z − u), one n×n matrix applied to each coordinate
///    (the matrix L-BFGS-PD uses, with weight K instead of 2μ + λ), factorized once (the weights
///    never change) and refactorized only when a new instance is built (the fixed set changed).
///    Fixed nodes keep their prescribed positions: their rows are identity rows and their
///    couplings move to the right-hand side.
///
/// Initialisation per solve: z = F(x₀), u = 0, x₀ the warm start (the simulation forces warm
/// start 2, x₀ = x̃). After every ADMM iteration the true objective's gradient is evaluated and
/// the shared stopping test applies (`StoppingCriteria`: the CN target, `max_iterations` = the
/// ADMM iteration cap, at least `min_iterations` iterations). The summary has one record per
/// ADMM iteration (energy, ‖∇E‖, `step_norm` = ‖Δx‖, `step` = 1); it ends `kConverged` or
/// `kMaxIterations` (or reports a failed factorization or a non-finite iterate, in which case the
/// last finite iterate is returned). ADMM-PD is a baseline: it converges slowly to strict
/// tolerances. Phase times: the z- and x-updates count as `direction`, the convergence tests as
/// `gradient`.

#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/energy/nodal_quadratic.hpp"
#include "dd_opt/isotropic/density.hpp"
#include "dd_opt/isotropic/elasticity_models.hpp"
#include "dd_opt/isotropic/simplex_energy.hpp"
#include "dd_opt/linear/sparse_cholesky.hpp"
#include "dd_opt/elastodynamics/time_step_objective.hpp"
#include "dd_opt/solvers/registry.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <memory>
#include <vector>

namespace dd_opt::elastodynamics {

/// ADMM-PD's penalty stiffness K = λ + 2μ/3.
inline double admm_pd_stiffness(const isotropic::LameParameters& lame) { return lame.lambda + 2.0 * lame.mu / 3.0; }

struct AdmmPdOptions {
  StoppingCriteria stopping;        ///< the gradient test; max_iterations = ADMM iteration cap
  int max_local_iterations = 100;   ///< Newton steps per element z-update
  double local_tolerance = 1e-3;    ///< stop when the relative local energy change < this · α
  int max_local_halvings = 60;      ///< halvings per local line search
  bool keep_records = true;
  IterationCallback callback;       ///< optional, after every ADMM iteration

  bool validate(std::string* error) const {
    if (!stopping.validate(error)) return false;
    auto fail = [&](const char* m) { if (error) *error = m; return false; };
    if (max_local_iterations < 1) return fail("max_local_iterations must be >= 1");
    if (!(local_tolerance > 0.0)) return fail("local_tolerance must be > 0");
    if (max_local_halvings < 1) return fail("max_local_halvings must be >= 1");
    return true;
  }

  /// Every field, named as here (the callback as whether one is set): what a solve records in
  /// `SolverSummary::options`.
  OptionRecord record() const {
    OptionRecord r;
    r.add_group("stopping", stopping.record());
    r.add("max_local_iterations", max_local_iterations);
    r.add("local_tolerance", local_tolerance);
    r.add("max_local_halvings", max_local_halvings);
    r.add("keep_records", keep_records);
    r.add("callback", static_cast<bool>(callback));
    return r;
  }
};

/// The z-update in singular-value space: argmin_σ ψ̂(σ) + (K/2)‖σ − σ_y‖² by projected Newton
/// (see the file comment). `iterations`, if given, receives the number of Newton steps taken.
template <class Model, int d>
  requires isotropic::IsotropicModel<Model, d>
isotropic::Vec<d> admm_pd_local_singular_values(const Model& model, const isotropic::Vec<d>& sigma_y, double K,
                                                const AdmmPdOptions& options, int* iterations = nullptr) {
  using V = isotropic::Vec<d>;
  auto energy = [&](const V& s) { return model.template psi<d>(s) + 0.5 * K * (s - sigma_y).squaredNorm(); };
  V s = sigma_y;
  double f = energy(s);
  int k = 0;
  for (; k < options.max_local_iterations; ++k) {
    const V grad = model.template dpsi<d>(s) + K * (s - sigma_y);
    if (!grad.allFinite() || !(grad.norm() > 1e-15 * K * std::max(1.0, sigma_y.norm()))) break;
    const isotropic::Mat<d> H =
        isotropic::sigma_space_hessian<d>(model, s, isotropic::Projection::kClampNegative).scaling +
        K * isotropic::Mat<d>::Identity();
    const V p = -H.llt().solve(grad);
    if (!p.allFinite()) break;
    double alpha = 1.0, f_new = f;
    V s_new = s;
    bool ok = false;
    for (int h = 0; h < options.max_local_halvings; ++h, alpha *= 0.5) {
      s_new = s + alpha * p;
      f_new = energy(s_new);
      if (std::isfinite(f_new) && f_new <= f) {
        ok = true;
        break;
      }
    }
    if (!ok) break;
    const double change = std::abs(f - f_new) / std::max(std::abs(f), 1e-300);
    s = s_new;
    f = f_new;
    if (change < options.local_tolerance * alpha) {
      ++k;
      break;
    }
  }
  if (iterations) *iterations = k;
  return s;
}

/// ADMM-PD for one objective. Keeps its factorization across solves.
template <class Model, int d>
class AdmmPd {
 public:
  using Objective = TimeStepObjective<Model, d>;
  using Mat = isotropic::Mat<d>;

  /// @param matrix the per-coordinate M + Dᵀ W D (lower triangle, n × n) with wₑ = aₑ K, identity
  ///        rows/columns on fixed nodes and no couplings to them (the simulation's `pd_matrix(K)`).
  /// @param stiffness K; the element weights of the right-hand side are wₑ = (term-1 weight) ·
  ///        (element weight) · K, the masses (term-0 weight) · (term-0 node weight).
  /// @throws std::invalid_argument if the matrix's size or diagonal does not match these weights.
  AdmmPd(const Objective& objective, SparseMatrix matrix, double stiffness, AdmmPdOptions options = {},
         LinearSolverType linear_solver = LinearSolverType::kCholmodSupernodal);

  SolverSummary solve(Vector& x);
  void set_stopping(const StoppingCriteria& stopping) { options_.stopping = stopping; }
  const AdmmPdOptions& options() const { return options_; }
  int factorizations() const { return factorizations_; }

 private:
  bool node_fixed(Index v) const { return objective_.fixed_dofs()[static_cast<size_t>(v) * d] != 0; }
  double element_weight(Index e) const;
  Mat deformation_gradient(Index e, const Vector& x) const;
  /// z- and dual update at x.
  void local_step(const Vector& x);
  /// x-update into x (fixed DOFs kept).
  bool global_step(Vector& x);

  const Objective& objective_;
  SparseMatrix matrix_;
  double stiffness_;
  AdmmPdOptions options_;
  SparseCholesky solver_;
  bool factorized_ = false;
  int factorizations_ = 0;
  std::vector<Mat> z_, u_;
  Vector rhs_, rhs_c_, sol_c_;
};

/// The end of an ADMM iteration of ADMM-PD and ADMM-DD: the energy `f_new` and gradient `g_new`
/// at the new iterate `x_new` (timed into the record's gradient phase) if the iteration's steps
/// succeeded (`ok`). Returns false, having ended the solve with `kNonFiniteValue` naming the
/// iteration, when they did not or the iterate, energy or gradient is not finite: ADMM has no
/// line search to fall back on, and the last finite iterate is the one returned.
template <class Objective>
bool admm_evaluate_iterate(const Objective& objective, bool ok, const Vector& x_new, double& f_new, Vector& g_new,
                           int iteration, IterationRecord& rec, const Stopwatch& iteration_time, SolveBook& book) {
  if (ok) {
    Stopwatch sw;
    f_new = objective.value_gradient(x_new, g_new);
    rec.time.gradient += sw.seconds();
    ok = std::isfinite(f_new) && g_new.allFinite() && x_new.allFinite();
  }
  if (!ok)
    book.fail(iteration, rec, iteration_time.seconds(), TerminationType::kNonFiniteValue,
              "ADMM iteration " + std::to_string(iteration) +
                  " produced a non-finite iterate; the last finite one is returned");
  return ok;
}

/// The iterate `x_new` (with energy `f_new` and gradient `g_new`) accepted by ADMM-PD or ADMM-DD:
/// the record gets the step's norm and directional derivative gᵀ(x_new − x), the new iterate
/// becomes the current one (`x`, `g`, `f`; the old values go to `x_new`, `g_new`), and the
/// iteration is recorded and reported to the callback. `rec.step` is the caller's.
inline void admm_accept_iterate(Vector& x, Vector& x_new, Vector& g, Vector& g_new, double& f, double f_new,
                                IterationRecord& rec, const Stopwatch& iteration_time, SolveBook& book) {
  rec.step_norm = (x_new - x).norm();
  rec.directional_derivative = g.dot(x_new - x);
  x.swap(x_new);
  g.swap(g_new);
  f = f_new;
  book.record(rec, f, g.norm(), iteration_time.seconds());
  book.notify(rec, x);
}

/// What an ADMM solver's options (AdmmPdOptions, AdmmDdOptions) take of a registry context's:
/// the stopping test, the records and the callback; the rest stays at its default.
template <class AdmmOptions>
AdmmOptions admm_options_from(const SolverOptions& options) {
  AdmmOptions o;
  o.stopping = options.stopping;
  o.keep_records = options.keep_records;
  o.callback = options.callback;
  return o;
}

/// The registry method "admm-pd" around `AdmmPd` (options: the context's stopping test,
/// records and callback; `linear_solver` for the x-update).
template <class Model, int d>
std::unique_ptr<Method<TimeStepObjective<Model, d>>> make_admm_pd_method(const TimeStepObjective<Model, d>& objective,
                                                                         SparseMatrix matrix, double stiffness,
                                                                         const SolverOptions& options,
                                                                         LinearSolverType linear_solver);

#define DD_OPT_EXTERN_ADMM_PD(MODEL, D) extern template class AdmmPd<MODEL, D>;
DD_OPT_ELASTODYNAMICS_MODELS(DD_OPT_EXTERN_ADMM_PD)
#undef DD_OPT_EXTERN_ADMM_PD

}  // namespace dd_opt::elastodynamics
