#pragma once
/// @file
/// Methods by name, for command lines, scene files and benchmarks.
///
/// The solvers themselves are templates (`solve_projected_newton`, `solve_lbfgs` with an
/// initial-inverse operator). At the edge, a `MethodRegistry<P>` maps names such as "dot" or
/// "lbfgs-h" to factories that build a type-erased `Method<P>` for one objective type. A
/// method keeps its state (factorizations, decompositions) across solves, so a time stepper
/// creates it once and calls `solve` every step.
///
/// | name | method |
/// |---|---|
/// | `pn` | projected Newton |
/// | `lbfgs` | L-BFGS, scaled identity H₀ |
/// | `lbfgs-h` | L-BFGS, lagged Hessian H₀ (factorized once per solve) |
/// | `lbfgs-pd` | L-BFGS, constant matrix H₀ supplied by the problem (e.g. M + h²L) |
/// | `lbfgs-hi` | L-BFGS, incomplete Cholesky of the lagged Hessian as H₀ (refactorized once per solve) |
/// | `lbfgs-jh` | L-BFGS, block-Jacobi lagged Hessian on a node partition |
/// | `dot` | DOT: L-BFGS, overlapping domain-decomposed lagged Hessian |
/// | `aqp` | AQP: proxy-preconditioned gradient descent with momentum (the constant matrix as proxy) |
/// | `gsdd` | GSDD: Gauss–Seidel sweeps of subdomain-preconditioned gradient descent (DOT's decomposition and Hᵢ) |
///
/// Problems may register their own methods on a registry (e.g. elastodynamics adds `admm-pd`,
/// ADMM-PD of Overby et al. 2017, and `admm-dd`, consensus ADMM on DOT's decomposition, in
/// problems/elastodynamics/src/simulation.cpp).

#include "dd_opt/decomposition/dot.hpp"
#include "dd_opt/solvers/aqp.hpp"
#include "dd_opt/solvers/gsdd.hpp"
#include "dd_opt/solvers/incomplete_cholesky_inverse.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/solvers/projected_newton.hpp"

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dd_opt {

/// A method bound to one objective.
template <SecondOrderObjective P>
class Method {
 public:
  virtual ~Method() = default;
  virtual std::string name() const = 0;
  /// Minimizes from `x` (overwritten with the result).
  virtual SolverSummary solve(Vector& x) = 0;
  /// Replaces the stopping test for the following solves (e.g. a per-time-step tolerance).
  virtual void set_stopping(const StoppingCriteria& stopping) = 0;
  /// Lets a method with a manually refreshed lagged matrix refresh it at `x`.
  virtual void refresh_at(const Vector& /*x*/) {}
  /// Decomposition used, if any (for output of subdomain labels).
  virtual const Decomposition* decomposition() const { return nullptr; }
};

/// Everything a factory may need. Only `objective` is always required.
template <SecondOrderObjective P>
struct MethodContext {
  const P* objective = nullptr;
  /// Options for every method: stopping test, line search, callback. L-BFGS methods use
  /// `history` and the initial-step fields; DOT starts from `dot_default_options()` and keeps
  /// the caller's stopping test and callback.
  LbfgsOptions options;
  LinearSolverType linear_solver = LinearSolverType::kCholmodSupernodal;
  /// The fallback chain of second-order directions (solvers/fallback.hpp), off by default: PN's
  /// (regularized Newton, then gradient descent) and the lagged operators' (lbfgs-h, lbfgs-jh,
  /// dot, gsdd: shifted refactorization). lbfgs-hi's incomplete factor, lbfgs-pd's constant
  /// matrix and AQP's proxy do not use it.
  FallbackOptions fallback;
  /// When lagged Hessians (lbfgs-h, lbfgs-hi, lbfgs-jh, dot, gsdd) are refreshed: at the start
  /// of a solve, and inside it (`options.in_solve_refresh`, which every lagged method applies).
  HessianRefresh refresh = HessianRefresh::kEverySolve;
  /// Connectivity of the term to decompose (DOT, block Jacobi), and its DOFs per node.
  std::optional<ElementIncidence> incidence;
  PartCount parts{4, 0};
  MergeWeighting merge = MergeWeighting::kAverage;  ///< DOT's merge of overlapping solutions
  /// Rings of elements added around each of DOT's (and GSDD's) subdomains
  /// (`Decomposition::grow_overlap`); 0 = the original's minimal overlap.
  int overlap_layers = 0;
  /// Near-kernel vectors for DOT's coarse level (`DecomposedInverseOptions::coarse_basis`);
  /// empty: one level, as the original.
  Eigen::MatrixXd coarse_basis;
  /// Per-coordinate constant matrix for `lbfgs-pd` and AQP's proxy (lower triangle, n × n for
  /// n nodes, applied to each of `constant_matrix_components` interleaved coordinates).
  std::optional<SparseMatrix> constant_matrix;
  int constant_matrix_components = 1;
  /// AQP's condition-number estimate κ (momentum θ = (1 − √(1/κ)) / (1 + √(1/κ))).
  double condition_estimate = AqpOptions{}.condition_estimate;
};

template <SecondOrderObjective P>
class MethodRegistry {
 public:
  using Factory = std::function<std::unique_ptr<Method<P>>(const MethodContext<P>&)>;

  void add(const std::string& name, std::string description, Factory factory) {
    entries_[name] = {std::move(description), std::move(factory)};
  }
  bool contains(const std::string& name) const { return entries_.count(name) != 0; }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& [name, entry] : entries_) out.push_back(name);
    return out;
  }
  const std::string& description(const std::string& name) const { return entries_.at(name).description; }

  /// @throws std::invalid_argument naming the method and the known ones.
  std::unique_ptr<Method<P>> create(const std::string& name, const MethodContext<P>& context) const {
    auto it = entries_.find(name);
    if (it == entries_.end()) {
      std::string known;
      for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
      throw std::invalid_argument("unknown method \"" + name + "\" (known: " + known + ")");
    }
    if (!context.objective) throw std::invalid_argument("method \"" + name + "\": no objective given");
    return it->second.factory(context);
  }

  /// The registry with every generic method of the library.
  static MethodRegistry with_defaults();

 private:
  struct Entry {
    std::string description;
    Factory factory;
  };
  std::map<std::string, Entry> entries_;
};

namespace detail {

template <SecondOrderObjective P>
class NewtonMethod final : public Method<P> {
 public:
  explicit NewtonMethod(const MethodContext<P>& c) : objective_(*c.objective) {
    static_cast<SolverOptions&>(options_) = c.options;
    options_.linear_solver = c.linear_solver;
    options_.fallback = c.fallback;
  }
  std::string name() const override { return "pn"; }
  SolverSummary solve(Vector& x) override { return solve_projected_newton(objective_, x, options_); }
  void set_stopping(const StoppingCriteria& stopping) override { options_.stopping = stopping; }

 private:
  const P& objective_;
  ProjectedNewtonOptions options_;
};

template <SecondOrderObjective P, class Op>
class LbfgsMethod final : public Method<P> {
 public:
  LbfgsMethod(std::string name, const P& objective, Op op, LbfgsOptions options)
      : name_(std::move(name)), objective_(objective), op_(std::move(op)), options_(std::move(options)) {}
  std::string name() const override { return name_; }
  SolverSummary solve(Vector& x) override { return solve_lbfgs(objective_, x, op_, options_, name_); }
  void set_stopping(const StoppingCriteria& stopping) override { options_.stopping = stopping; }
  void refresh_at(const Vector& x) override {
    if constexpr (RefreshableOperator<Op, P>) {
      PhaseTimes t;
      op_.refresh(objective_, x, t);
    }
  }
  const Decomposition* decomposition() const override {
    if constexpr (requires(const Op& op) { op.decomposition(); })
      return &op_.decomposition();
    else
      return nullptr;
  }

 private:
  std::string name_;
  const P& objective_;
  Op op_;
  LbfgsOptions options_;
};

template <SecondOrderObjective P>
class GsddMethod final : public Method<P> {
 public:
  GsddMethod(const P& objective, DecomposedInverse<P> op, GsddOptions options)
      : objective_(objective), op_(std::move(op)), options_(std::move(options)) {}
  std::string name() const override { return "gsdd"; }
  SolverSummary solve(Vector& x) override { return solve_gsdd(objective_, x, op_, options_, "gsdd"); }
  void set_stopping(const StoppingCriteria& stopping) override { options_.stopping = stopping; }
  void refresh_at(const Vector& x) override {
    PhaseTimes t;
    op_.refresh(objective_, x, t);
  }
  const Decomposition* decomposition() const override { return &op_.decomposition(); }

 private:
  const P& objective_;
  DecomposedInverse<P> op_;
  GsddOptions options_;
};

template <SecondOrderObjective P>
class AqpMethod final : public Method<P> {
 public:
  AqpMethod(const P& objective, FixedMatrixInverse proxy, AqpOptions options)
      : objective_(objective), proxy_(std::move(proxy)), options_(std::move(options)) {}
  std::string name() const override { return "aqp"; }
  SolverSummary solve(Vector& x) override { return solve_aqp(objective_, x, proxy_, options_, "aqp"); }
  void set_stopping(const StoppingCriteria& stopping) override { options_.stopping = stopping; }

 private:
  const P& objective_;
  FixedMatrixInverse proxy_;
  AqpOptions options_;
};

template <SecondOrderObjective P>
const ElementIncidence& require_incidence(const MethodContext<P>& c, const char* method) {
  if (!c.incidence) throw std::invalid_argument(std::string("method \"") + method + "\" needs the element connectivity to decompose");
  return *c.incidence;
}

template <SecondOrderObjective P>
Index dofs_per_node(const MethodContext<P>& c, const ElementIncidence& inc) {
  if (inc.num_nodes <= 0 || c.objective->num_dofs() % inc.num_nodes != 0)
    throw std::invalid_argument("the connectivity's node count does not divide the objective's DOFs");
  return c.objective->num_dofs() / inc.num_nodes;
}

/// The subdomains of a decomposing method: the context's connectivity partitioned by METIS
/// into `c.parts`, widened by `c.overlap_layers` when they overlap (refused, naming the method,
/// for a non-overlapping layout).
template <SecondOrderObjective P>
Decomposition decompose(const MethodContext<P>& c, const char* method, DecompositionLayout layout) {
  const ElementIncidence& inc = require_incidence(c, method);
  if (layout == DecompositionLayout::kNonOverlapping && c.overlap_layers != 0)
    throw std::invalid_argument(std::string("method \"") + method + "\": overlap_layers = " +
                                std::to_string(c.overlap_layers) + ", but its subdomains do not overlap");
  return partition_into_subdomains(inc, layout, c.parts, static_cast<int>(dofs_per_node(c, inc)), c.overlap_layers,
                                   MetisPartitioner());
}

}  // namespace detail

template <SecondOrderObjective P>
MethodRegistry<P> MethodRegistry<P>::with_defaults() {
  MethodRegistry r;
  r.add("pn", "projected Newton: Hessian assembled and factorized every iteration",
        [](const MethodContext<P>& c) { return std::make_unique<detail::NewtonMethod<P>>(c); });
  r.add("lbfgs", "L-BFGS with a scaled-identity initial inverse Hessian", [](const MethodContext<P>& c) {
    return std::make_unique<detail::LbfgsMethod<P, ScaledIdentityInverse>>("lbfgs", *c.objective,
                                                                            ScaledIdentityInverse{}, c.options);
  });
  r.add("lbfgs-h", "L-BFGS whose initial inverse Hessian is the lagged Hessian, factorized once per solve",
        [](const MethodContext<P>& c) {
          LbfgsOptions o = c.options;
          return std::make_unique<detail::LbfgsMethod<P, LaggedHessianInverse<P>>>(
              "lbfgs-h", *c.objective, LaggedHessianInverse<P>(c.refresh, c.linear_solver, c.fallback), o);
        });
  r.add("lbfgs-pd", "L-BFGS whose initial inverse Hessian is a constant matrix (Liu et al. 2017: M + h^2 L)",
        [](const MethodContext<P>& c) {
          if (!c.constant_matrix) throw std::invalid_argument("method \"lbfgs-pd\" needs the problem's constant matrix");
          return std::make_unique<detail::LbfgsMethod<P, FixedMatrixInverse>>(
              "lbfgs-pd", *c.objective,
              FixedMatrixInverse(*c.constant_matrix, c.constant_matrix_components, c.linear_solver), c.options);
        });
  r.add("aqp",
        "AQP (Kovalsky et al. 2016): gradient descent preconditioned by the constant matrix, with momentum",
        [](const MethodContext<P>& c) {
          if (!c.constant_matrix) throw std::invalid_argument("method \"aqp\" needs the problem's constant matrix");
          AqpOptions o;
          static_cast<SolverOptions&>(o) = c.options;
          o.condition_estimate = c.condition_estimate;
          return std::make_unique<detail::AqpMethod<P>>(
              *c.objective, FixedMatrixInverse(*c.constant_matrix, c.constant_matrix_components, c.linear_solver),
              std::move(o));
        });
  r.add("lbfgs-hi",
        "L-BFGS whose initial inverse Hessian is an incomplete Cholesky factor of the lagged Hessian, "
        "refactorized once per solve",
        [](const MethodContext<P>& c) {
          return std::make_unique<detail::LbfgsMethod<P, IncompleteCholeskyInverse<P>>>(
              "lbfgs-hi", *c.objective, IncompleteCholeskyInverse<P>(c.refresh), c.options);
        });
  r.add("lbfgs-jh", "L-BFGS with a block-Jacobi lagged Hessian on a METIS node partition",
        [](const MethodContext<P>& c) {
          Decomposition d = detail::decompose(c, "lbfgs-jh", DecompositionLayout::kNonOverlapping);
          DecomposedInverseOptions dopt{c.refresh, c.merge, c.linear_solver, {}, c.fallback};
          return std::make_unique<detail::LbfgsMethod<P, DecomposedInverse<P>>>(
              "lbfgs-jh", *c.objective, DecomposedInverse<P>(*c.objective, std::move(d), dopt), c.options);
        });
  r.add("dot", "DOT: L-BFGS with an overlapping domain-decomposed lagged Hessian (METIS dual-graph partition)",
        [](const MethodContext<P>& c) {
          Decomposition d = detail::decompose(c, "dot", DecompositionLayout::kOverlapping);
          LbfgsOptions o = dot_default_options();
          o.stopping = c.options.stopping;
          o.callback = c.options.callback;
          o.keep_records = c.options.keep_records;
          o.history = c.options.history;
          o.in_solve_refresh = c.options.in_solve_refresh;
          DecomposedInverseOptions dopt{c.refresh, c.merge, c.linear_solver, c.coarse_basis, c.fallback};
          return std::make_unique<detail::LbfgsMethod<P, DecomposedInverse<P>>>(
              "dot", *c.objective, DecomposedInverse<P>(*c.objective, std::move(d), dopt), o);
        });
  r.add("gsdd",
        "GSDD: Gauss-Seidel sweeps of block-preconditioned gradient descent over DOT's decomposition and "
        "lagged subdomain matrices",
        [](const MethodContext<P>& c) {
          Decomposition d = detail::decompose(c, "gsdd", DecompositionLayout::kOverlapping);
          GsddOptions o;
          static_cast<SolverOptions&>(o) = c.options;
          o.in_solve_refresh = c.options.in_solve_refresh;
          DecomposedInverseOptions dopt{c.refresh, c.merge, c.linear_solver, {}, c.fallback};
          return std::make_unique<detail::GsddMethod<P>>(
              *c.objective, DecomposedInverse<P>(*c.objective, std::move(d), dopt), std::move(o));
        });
  return r;
}

}  // namespace dd_opt
