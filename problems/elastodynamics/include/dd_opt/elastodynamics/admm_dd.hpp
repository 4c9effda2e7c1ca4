#pragma once
/// @file
/// ADMM-DD (the DOT authors' "initial trial", shipped with the original DOT code): consensus
/// ADMM on DOT's overlapping decomposition, for one backward-Euler time step of the
/// elastodynamics objective
///
///     E(x) = ½ Σ_v m_v ‖x_v − x̃_v‖² + Σₑ aₑ Ψ(Fₑ(x)),      aₑ = h² Vₑ.
///
/// **Splitting.** Subdomain i (its own elements Eᵢ, every node of them Sᵢ, see
/// decomposition/decomposition.hpp) has the local incremental potential
///
///     Eᵢ(xᵢ) = ½ Σ_{v∈Sᵢ} mᵥⁱ ‖xᵢ,ᵥ − x̃ᵥ‖² + Σ_{e∈Eᵢ} aₑ Ψ(Fₑ(xᵢ)),
///
/// with the *partial* lumped masses mᵥⁱ of its own elements (Σᵢ mᵥⁱ = mᵥ, so Σᵢ Eᵢ(Pᵢx) = E(x)).
/// Copies of an interface node (a node of several subdomains) must agree with a consensus
/// position z. Scaled augmented Lagrangian of subdomain i on its free interface DOFs Γᵢ:
///
///     Lᵢ(xᵢ) = Eᵢ(xᵢ) + ½ rᵢᵀ Wᵢ rᵢ,      rᵢ = xᵢ|Γᵢ − z|Γᵢ + uᵢ,
///
/// with the general-matrix weight Wᵢ = Kᵢ of the original: the missing mass mᵥ − mᵥⁱ on every
/// free interface node plus the projected Hessian blocks of the elements *not* in Eᵢ restricted
/// to pairs of Sᵢ's free interface nodes. (Kᵢ = Hᵢ − Hᵢ^local: the principal submatrix of the
/// global projected Hessian on Sᵢ minus the subdomain's own part, so Hᵢ^local + Kᵢ is DOT's
/// subdomain matrix.) Kᵢ is evaluated at one point (see `AdmmDdOptions::weight_refresh`) and held
/// fixed during a solve.
///
/// **One ADMM iteration.**
/// 1. *Local step*, every subdomain in parallel (through `SharedMemoryBackend`, DOT's seam): one
///    projected-Newton step on Lᵢ from the current local copy xᵢ, with the matrix
///    Hᵢ^local(xᵢ) + Wᵢ refactorized every `local_refactor_interval` iterations (iteration 1, 21,
///    41, … of a solve; in between the last factor is reused), and a halving line search on Lᵢ
///    from α = 1 (non-increase, at most `max_local_halvings`; no step if none is accepted).
/// 2. *Consensus*: with over-relaxation ρ (`relaxation`, 1.8), x̂ᵢ = ρ xᵢ|Γᵢ + (1 − ρ) z|Γᵢ and
///    (Σᵢ PᵢᵀWᵢPᵢ) z = Σᵢ PᵢᵀWᵢ (x̂ᵢ + uᵢ) on all interface DOFs (fixed ones keep their
///    prescribed value: identity rows). The consensus matrix is factorized with each refresh of
///    the Wᵢ.
/// 3. *Dual update* (with the same relaxation): uᵢ += x̂ᵢ − z|Γᵢ.
/// 4. *Global iterate*: x = z on interface nodes and the (unique) local copy elsewhere; the true
///    objective's energy and gradient at x give the iteration record and the shared stopping
///    test (the CN target of every method, at least `min_iterations`, at most `max_iterations`
///    ADMM iterations: the original caps at 1000).
///
/// Per solve: xᵢ = Pᵢ x₀, z = x₀ on the interface, uᵢ = 0. With one subdomain there is no
/// interface: ADMM-DD is Newton on the whole problem with a Hessian lagged by up to
/// `local_refactor_interval` − 1 iterations and a halving line search.
///
/// **Results** are deterministic for any thread count: each subdomain's work is serial, and
/// cross-subdomain sums run in subdomain order. The summary has one record per ADMM iteration
/// (energy and ‖∇E‖ at the global iterate, `step_norm` = ‖Δx‖, `step` = the smallest accepted
/// local α, `line_search_evaluations` = the local trial evaluations); it ends `kConverged`,
/// `kMaxIterations`, `kLinearSolverFailed` (a local or consensus factorization failed) or
/// `kNonFiniteValue` (the last finite iterate is returned). Phase times: local Hessian assembly
/// and the Wᵢ as `hessian`; local and consensus factorizations as `factorization`; local
/// gradients, back-solves, the consensus solve and the dual update as `direction`; local trial
/// energies as `line_search`; the global convergence test as `gradient`.
///
/// Differences from the original: the original only runs in a non-SIMD build (it exits
/// otherwise); here it runs in every build. Its `inexactSolve` flag is inert
/// with one local step and has no counterpart.

#include "dd_opt/decomposition/decomposition.hpp"
#include "dd_opt/elastodynamics/admm_pd.hpp"
#include "dd_opt/linear/sparse_cholesky.hpp"
#include "dd_opt/parallel/shared_memory_backend.hpp"
#include "dd_opt/solvers/descent_loop.hpp"
#include "dd_opt/solvers/registry.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace dd_opt::elastodynamics {

/// When ADMM-DD evaluates its interface weights Wᵢ = Kᵢ (and refactorizes the consensus matrix).
enum class AdmmDdWeightRefresh {
  /// The original: at the end of every solve, at its result (used by the next solve); the first
  /// solve, or one after a change of the fixed set, evaluates them at its start point.
  kEndOfSolve,
  /// At the start point of every solve.
  kStartOfSolve,
};

struct AdmmDdOptions {
  StoppingCriteria stopping;              ///< the gradient test; max_iterations = ADMM iteration cap
  double relaxation = 1.8;                ///< over-relaxation ρ of the consensus and dual updates, in (0, 2)
  int local_refactor_interval = 20;       ///< refactorize Hᵢ^local + Wᵢ every this many ADMM iterations
  int max_local_halvings = 60;            ///< halvings per local line search
  AdmmDdWeightRefresh weight_refresh = AdmmDdWeightRefresh::kEndOfSolve;
  LinearSolverType linear_solver = LinearSolverType::kCholmodSupernodal;
  bool keep_records = true;
  IterationCallback callback;             ///< optional, after every ADMM iteration

  bool validate(std::string* error) const {
    if (!stopping.validate(error)) return false;
    auto fail = [&](const char* m) { if (error) *error = m; return false; };
    if (!(relaxation > 0.0 && relaxation < 2.0)) return fail("relaxation must be in (0, 2)");
    if (local_refactor_interval < 1) return fail("local_refactor_interval must be >= 1");
    if (max_local_halvings < 1) return fail("max_local_halvings must be >= 1");
    return true;
  }

  /// Every field, named as here (the callback as whether one is set): what a solve records in
  /// `SolverSummary::options`.
  OptionRecord record() const {
    OptionRecord r;
    r.add_group("stopping", stopping.record());
    r.add("relaxation", relaxation);
    r.add("local_refactor_interval", local_refactor_interval);
    r.add("max_local_halvings", max_local_halvings);
    r.add("weight_refresh", weight_refresh == AdmmDdWeightRefresh::kEndOfSolve ? "end_of_solve" : "start_of_solve");
    r.add("linear_solver", dd_opt::to_string(linear_solver));
    r.add("keep_records", keep_records);
    r.add("callback", static_cast<bool>(callback));
    return r;
  }
};

/// ADMM-DD for one objective and one decomposition of its elastic term. Keeps its symbolic
/// factorizations (and, with `kEndOfSolve`, its weights) across solves.
template <class Model, int d>
class AdmmDd {
 public:
  using Objective = TimeStepObjective<Model, d>;

  /// @param decomposition an overlapping decomposition of the objective's elastic elements
  ///        (`Decomposition::overlapping`; every element in exactly one subdomain).
  /// @param local_masses per subdomain, its partial lumped mass at each of its nodes (in
  ///        `subdomains[s].nodes` order, the unweighted units of the inertia term's weights);
  ///        they must sum over the subdomains to the inertia term's weights.
  /// @throws std::invalid_argument for invalid options, a decomposition that does not match the
  ///         objective, or masses that do not add up.
  AdmmDd(const Objective& objective, Decomposition decomposition, std::vector<Vector> local_masses,
         AdmmDdOptions options = {});
  ~AdmmDd();
  AdmmDd(AdmmDd&&) noexcept;

  /// Minimizes from `x` (overwritten with the result). Never throws for numerical trouble; see
  /// the summary's termination.
  SolverSummary solve(Vector& x);
  /// Evaluates the weights Wᵢ at `x` and factorizes the consensus matrix now.
  LinearSolverStatus refresh_weights(const Vector& x, PhaseTimes& t);
  /// `refresh_weights` at `x`, its times discarded (the registry method's manual refresh).
  void refresh_at(const Vector& x) {
    PhaseTimes t;
    refresh_weights(x, t);
  }

  void set_stopping(const StoppingCriteria& stopping) { options_.stopping = stopping; }
  const AdmmDdOptions& options() const { return options_; }
  const Decomposition& decomposition() const { return decomposition_; }
  /// Local and consensus numeric factorizations so far.
  int factorizations() const { return factorizations_; }

  /// For tests: subdomain s's Kᵢ (as last refreshed) and its own part Hᵢ^local at the global
  /// point x, both lower triangles on `subdomains[s].dofs` (the pattern of DOT's subdomain
  /// matrix; Hᵢ^local has identity rows on fixed DOFs, Kᵢ zero ones).
  SparseMatrix interface_weight(Index s) const;
  SparseMatrix local_hessian(Index s, const Vector& x) const;

 private:
  struct Part;
  double local_value(const Part& p, const Vector& xl, Vector* g, double* H) const;
  double augmented_value(const Part& p, const Vector& xl, const Vector& z_local, Vector* g, double* H) const;

  const Objective& objective_;
  Decomposition decomposition_;
  AdmmDdOptions options_;
  SharedMemoryBackend backend_;  // where the subdomains run (an MPI backend could own them later)
  std::vector<std::unique_ptr<Part>> parts_;
  // Consensus system on the interface DOFs (all DOFs of nodes in several subdomains).
  std::vector<Index> interface_dofs_;  // global DOF of each consensus unknown, increasing
  SparseMatrix consensus_;             // lower triangle, Σᵢ PᵢᵀWᵢPᵢ (+ identity rows on fixed DOFs)
  SparseCholesky consensus_solver_;
  bool weights_valid_ = false;
  std::vector<std::uint8_t> weights_fixed_;  // the fixed set the weights were built for
  int factorizations_ = 0;
};

/// The registry method "admm-dd" around `AdmmDd` (options: the context's stopping test, records,
/// callback and linear solver; the rest from `AdmmDdOptions{}`).
template <class Model, int d>
std::unique_ptr<Method<TimeStepObjective<Model, d>>> make_admm_dd_method(const TimeStepObjective<Model, d>& objective,
                                                                         Decomposition decomposition,
                                                                         std::vector<Vector> local_masses,
                                                                         const SolverOptions& options,
                                                                         LinearSolverType linear_solver);

#define DD_OPT_EXTERN_ADMM_DD(MODEL, D) extern template class AdmmDd<MODEL, D>;
DD_OPT_ELASTODYNAMICS_MODELS(DD_OPT_EXTERN_ADMM_DD)
#undef DD_OPT_EXTERN_ADMM_DD

}  // namespace dd_opt::elastodynamics
