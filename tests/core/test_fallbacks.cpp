// The fallback chain of PN and of the lagged operators (linear/shifted_factorization.hpp) on a non-convex
// energy whose exact Hessian is indefinite at the start, and its absence when it is off.

#include <doctest/doctest.h>

#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/solvers/projected_newton.hpp"
#include "dd_opt/solvers/registry.hpp"
#include "dd_opt/solvers/summary_json.hpp"
#include "spring_net.hpp"

#include <nlohmann/json.hpp>

#include <stdexcept>

using namespace dd_opt;
using test_support::SpringNet;

namespace {

/// Linear springs ½k‖(xa − xb) − (Xa − Xb)‖² that keep the net's rest shape (convex).
struct LinearSprings {
  static constexpr int kNodes = 2;
  static constexpr int kDofsPerNode = 2;
  std::vector<std::array<Index, 2>> edges;
  Eigen::VectorXd rest;
  double k = 1.0;
  Index num_elements() const { return Index(edges.size()); }
  std::array<Index, 2> element_nodes(Index e) const { return edges[e]; }
  double eval(Index e, const LocalVector<2, 2>& x, LocalVector<2, 2>* g, LocalMatrix<2, 2>* H) const {
    const auto [a, b] = edges[e];
    const Eigen::Vector2d d = (x.head<2>() - x.tail<2>()) - (rest.segment<2>(2 * a) - rest.segment<2>(2 * b));
    if (g) {
      g->head<2>() = k * d;
      g->tail<2>() = -k * d;
    }
    if (H) {
      const Eigen::Matrix2d B = k * Eigen::Matrix2d::Identity();
      *H << B, -B, -B, B;
    }
    return 0.5 * k * d.squaredNorm();
  }
};

/// A tilted double well in each node's horizontal offset u from its rest position,
/// ψ(u) = (u² − 1)² − t·u, whose *exact* (unprojected) Hessian 12u² − 4 is negative for
/// |u| < 1/√3: around the rest positions the objective's Hessian is indefinite (its diagonal
/// is negative at the corners and positive elsewhere).
struct DoubleWells {
  static constexpr int kNodes = 1;
  static constexpr int kDofsPerNode = 2;
  Eigen::VectorXd rest;
  double tilt = 0.3;
  Index num_elements() const { return rest.size() / 2; }
  std::array<Index, 1> element_nodes(Index e) const { return {e}; }
  double eval(Index e, const LocalVector<1, 2>& x, LocalVector<1, 2>* g, LocalMatrix<1, 2>* H) const {
    const double u = x[0] - rest[2 * e];
    if (g) *g << 4.0 * u * (u * u - 1.0) - tilt, 0.0;
    if (H) *H << 12.0 * u * u - 4.0, 0.0, 0.0, 0.0;
    return (u * u - 1.0) * (u * u - 1.0) - tilt * u;
  }
};

using WellObjective = ElementObjective<DoubleWells, LinearSprings>;

WellObjective make_wells(const SpringNet& net) {
  LinearSprings springs;
  springs.edges = net.springs.edges;
  springs.rest = net.rest_positions;
  WellObjective obj(net.num_nodes(), DoubleWells{net.rest_positions}, std::move(springs));
  obj.set_fixed_dofs(net.top_row_fixed());
  return obj;
}

auto make_spring_problem(const SpringNet& net) {
  ElementObjective obj(net.num_nodes(), net.pull(0.05, 0.3, -2.0), net.springs);
  obj.set_fixed_dofs(net.top_row_fixed());
  return obj;
}

bool same_records(const SolverSummary& a, const SolverSummary& b) {
  if (a.records.size() != b.records.size()) return false;
  for (std::size_t k = 0; k < a.records.size(); ++k) {
    const IterationRecord &r = a.records[k], &s = b.records[k];
    if (r.energy != s.energy || r.gradient_norm != s.gradient_norm || r.step != s.step ||
        r.step_norm != s.step_norm || r.directional_derivative != s.directional_derivative ||
        r.line_search_evaluations != s.line_search_evaluations || r.restarted != s.restarted ||
        r.hessian_shift != s.hessian_shift || r.gradient_descent != s.gradient_descent)
      return false;
  }
  return a.termination == b.termination && a.iterations == b.iterations && a.factorizations == b.factorizations &&
         a.final_energy == b.final_energy && a.regularized_iterations == b.regularized_iterations &&
         a.gradient_descent_iterations == b.gradient_descent_iterations;
}

}  // namespace

TEST_CASE("PN stops at an indefinite Hessian without fallbacks and solves through the chain with them") {
  SpringNet net(6, 5);
  const WellObjective obj = make_wells(net);
  ProjectedNewtonOptions options;
  options.stopping.gradient_tolerance = 1e-9;
  options.stopping.max_iterations = 500;

  Vector x = net.rest_positions;
  const SolverSummary off = solve_projected_newton(obj, x, options);
  INFO(off.full_report());
  CHECK(off.termination == TerminationType::kLinearSolverFailed);
  CHECK(off.iterations == 0);
  CHECK(off.regularized_iterations == 0);
  CHECK(x == net.rest_positions);

  SUBCASE("regularized Newton") {
    options.fallback.enabled = true;
    x = net.rest_positions;
    const SolverSummary on = solve_projected_newton(obj, x, options);
    INFO(on.full_report());
    CHECK(on.termination == TerminationType::kConverged);
    CHECK(on.final_gradient_norm <= 1e-9);
    CHECK(on.final_energy < on.initial_energy);
    CHECK(on.regularized_iterations > 0);
    CHECK(on.gradient_descent_iterations == 0);
    REQUIRE(on.records.size() > 1);
    CHECK(on.records[1].hessian_shift > 0.0);
    CHECK(on.records[1].hessian_shift <= options.fallback.largest_shift());
    int shifted = 0;
    for (const auto& r : on.records) shifted += r.hessian_shift > 0.0;
    CHECK(shifted == on.regularized_iterations);
    // The shift is lowered by a level after each success: the last steps are (nearly) Newton's.
    double largest = 0.0;
    for (const auto& r : on.records) largest = std::max(largest, r.hessian_shift);
    CHECK(on.records.back().hessian_shift < 1e-3 * largest);
    // More factorizations than iterations: the failed ones count too.
    CHECK(on.factorizations > on.iterations);
    const nlohmann::json j = to_json(on);
    CHECK(j["regularized_iterations"] == on.regularized_iterations);
    CHECK(j["gradient_descent_iterations"] == 0);
    CHECK(j["records"][1]["hessian_shift"] == on.records[1].hessian_shift);
    CHECK(on.full_report().find("regularized iterations") != std::string::npos);
    CHECK(on.full_report().find("(shift ") != std::string::npos);
  }
  SUBCASE("gradient descent where the shifts run out") {
    options.fallback.enabled = true;
    options.fallback.max_shifts = 1;  // δ = 1e-9 only, far too small for this Hessian
    x = net.rest_positions;
    const SolverSummary on = solve_projected_newton(obj, x, options);
    INFO(on.full_report());
    CHECK(on.termination == TerminationType::kConverged);
    CHECK(on.gradient_descent_iterations > 0);
    REQUIRE(on.records.size() > 1);
    CHECK(on.records[1].gradient_descent);
    // p = −g: gᵀp = −‖g‖².
    CHECK(on.records[1].directional_derivative ==
          doctest::Approx(-on.records[0].gradient_norm * on.records[0].gradient_norm).epsilon(1e-12));
    int descents = 0;
    for (const auto& r : on.records) descents += r.gradient_descent;
    CHECK(descents == on.gradient_descent_iterations);
    CHECK(to_json(on)["records"][1]["gradient_descent"] == true);
    CHECK(on.full_report().find("(gradient descent)") != std::string::npos);

    options.fallback.gradient_descent_last = false;
    x = net.rest_positions;
    const SolverSummary stop = solve_projected_newton(obj, x, options);
    CHECK(stop.termination == TerminationType::kLinearSolverFailed);
    CHECK(stop.iterations == 0);
    CHECK(stop.message.find("shift") != std::string::npos);
  }
}

TEST_CASE("with fallbacks off, or on but never needed, PN is what it was") {
  SpringNet net(8, 6);
  const auto obj = make_spring_problem(net);
  ProjectedNewtonOptions plain;
  plain.stopping.gradient_tolerance = 1e-10;
  Vector x1 = net.rest_positions;
  const SolverSummary reference = solve_projected_newton(obj, x1, plain);
  REQUIRE(reference.converged());

  ProjectedNewtonOptions off = plain;
  off.fallback = {false, 1e-3, 2.0, 3, false};  // every field but `enabled` changed
  Vector x2 = net.rest_positions;
  const SolverSummary s_off = solve_projected_newton(obj, x2, off);
  CHECK(same_records(reference, s_off));
  CHECK(x1 == x2);

  // The projected Hessian of this net is positive definite at every iterate: the chain never
  // starts, nothing is recorded.
  ProjectedNewtonOptions on = plain;
  on.fallback.enabled = true;
  Vector x3 = net.rest_positions;
  const SolverSummary s_on = solve_projected_newton(obj, x3, on);
  CHECK(same_records(reference, s_on));
  CHECK(x1 == x3);
  CHECK(s_on.regularized_iterations == 0);
  CHECK(s_on.gradient_descent_iterations == 0);
}

TEST_CASE("fallback options are validated by name") {
  SpringNet net(4, 3);
  const auto obj = make_spring_problem(net);
  auto message = [&](FallbackOptions f) {
    ProjectedNewtonOptions o;
    o.fallback = f;
    Vector x = net.rest_positions;
    const SolverSummary s = solve_projected_newton(obj, x, o);
    CHECK(s.termination == TerminationType::kInvalidOptions);
    CHECK(s.iterations == 0);
    return s.message;
  };
  FallbackOptions f;
  f.initial_shift = 0.0;
  CHECK(message(f).find("initial_shift") != std::string::npos);
  f = {};
  f.initial_shift = std::nan("");
  CHECK(message(f).find("initial_shift") != std::string::npos);
  f = {};
  f.growth = 1.0;
  CHECK(message(f).find("growth") != std::string::npos);
  f = {};
  f.max_shifts = 0;
  CHECK(message(f).find("max_shifts") != std::string::npos);
  f = {};
  f.max_shifts = 400;  // 1e-9 · 10^399
  CHECK(message(f).find("overflows") != std::string::npos);
  // Validated whether enabled or not, like every other option.
  CHECK(FallbackOptions{}.validate(nullptr));

  f = {};
  f.growth = 0.5;
  std::string error;
  CHECK(!f.validate(&error));
  CHECK(error.find("growth") != std::string::npos);
  CHECK_THROWS_AS(LaggedHessianInverse<std::decay_t<decltype(obj)>>(HessianRefresh::kEverySolve,
                                                                    LinearSolverType::kCholmodSupernodal, f),
                  std::invalid_argument);
  DecomposedInverseOptions dopt;
  dopt.fallback = f;
  try {
    make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{2}, dopt);
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("growth") != std::string::npos);
  }
}

TEST_CASE("lagged operators recover from an indefinite lagged Hessian with the fallback") {
  SpringNet net(6, 5);
  const WellObjective obj = make_wells(net);
  LbfgsOptions options;
  options.stopping.gradient_tolerance = 1e-8;
  options.stopping.max_iterations = 2000;
  FallbackOptions fallback;
  fallback.enabled = true;

  SUBCASE("L-BFGS-H") {
    Vector x = net.rest_positions;
    LaggedHessianInverse<WellObjective> off;
    const SolverSummary s_off = solve_lbfgs(obj, x, off, options);
    CHECK(s_off.termination == TerminationType::kLinearSolverFailed);
    CHECK(s_off.iterations == 0);

    x = net.rest_positions;
    LaggedHessianInverse<WellObjective> on(HessianRefresh::kEverySolve, LinearSolverType::kCholmodSupernodal,
                                           fallback);
    const SolverSummary s_on = solve_lbfgs(obj, x, on, options);
    INFO(s_on.full_report());
    CHECK(s_on.converged());
    CHECK(on.shift() > 0.0);
    CHECK(s_on.regularized_iterations == s_on.iterations);  // every direction used the shifted H₀
    CHECK(s_on.records[1].hessian_shift == on.shift());
    CHECK(s_on.factorizations > 1);  // the failed factorizations count
  }
  SUBCASE("DOT, both backends") {
    for (auto type : {LinearSolverType::kCholmodSupernodal, LinearSolverType::kEigenSimplicialLDLT}) {
      DecomposedInverseOptions dopt;
      dopt.merge = MergeWeighting::kSymmetric;
      dopt.linear_solver = type;
      Vector x = net.rest_positions;
      auto off = make_dot_operator(obj, obj.term<1>(), MetisPartitioner(), PartCount{2}, dopt);
      const SolverSummary s_off = solve_lbfgs(obj, x, off, dot_default_options());
      CHECK(s_off.termination == TerminationType::kLinearSolverFailed);

      dopt.fallback = fallback;
      x = net.rest_positions;
      auto on = make_dot_operator(obj, obj.term<1>(), MetisPartitioner(), PartCount{2}, dopt);
      LbfgsOptions o = dot_default_options();
      o.stopping = options.stopping;
      const SolverSummary s_on = solve_lbfgs(obj, x, on, o);
      INFO(s_on.full_report());
      CHECK(s_on.converged());
      CHECK(on.shift() > 0.0);
      CHECK(on.stats().shifted_factorizations > 0);
      CHECK(s_on.regularized_iterations > 0);
    }
  }
}

TEST_CASE("the registry's methods take the fallback from the context") {
  SpringNet net(6, 5);
  const WellObjective obj = make_wells(net);
  MethodContext<WellObjective> context;
  context.objective = &obj;
  context.options.stopping.gradient_tolerance = 1e-8;
  context.options.stopping.max_iterations = 2000;
  context.incidence = incidence_of(obj.term<1>(), net.num_nodes());
  context.parts = PartCount{2, 0};
  context.merge = MergeWeighting::kSymmetric;
  const auto registry = MethodRegistry<WellObjective>::with_defaults();
  for (const char* name : {"pn", "lbfgs-h", "dot", "lbfgs-jh"}) {
    CAPTURE(name);
    context.options = registry.default_options(name);  // each method from its own defaults
    context.options.stopping.gradient_tolerance = 1e-8;
    context.options.stopping.max_iterations = 2000;
    context.fallback.enabled = false;
    Vector x = net.rest_positions;
    CHECK(registry.create(name, context)->solve(x).termination == TerminationType::kLinearSolverFailed);
    context.fallback.enabled = true;
    x = net.rest_positions;
    const SolverSummary s = registry.create(name, context)->solve(x);
    INFO(s.brief_report());
    CHECK(s.converged());
    CHECK(s.regularized_iterations > 0);
  }
}
