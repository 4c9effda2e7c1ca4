#include <doctest/doctest.h>

#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/solvers/projected_newton.hpp"
#include "dd_opt/solvers/summary_json.hpp"
#include "spring_net.hpp"

#include <nlohmann/json.hpp>

using namespace dd_opt;
using test_support::make_problem;
using test_support::SpringNet;

namespace {
}  // namespace

TEST_CASE("projected Newton converges quadratically on a spring net in tension") {
  // The net stretched by 1.3, hanging from its fixed top row, each node pulled (weight 5) half a
  // unit below its stretched position: every spring is stretched at the minimum (checked below),
  // so the PSD projection, which drops the transverse term of compressed springs, is inactive
  // near it and the Newton step is exact. (On make_problem's net some springs end compressed and
  // PN converges only linearly, ‖g‖ falling by about 50× per iteration.)
  SpringNet net(12, 10);
  Vector stretched = 1.3 * net.rest_positions, target(net.rest_positions.size());
  for (Index v = 0; v < net.num_nodes(); ++v)
    target.segment<2>(2 * v) = stretched.segment<2>(2 * v) + Eigen::Vector2d(0.0, -0.5);
  ElementObjective obj(net.num_nodes(), NodalQuadratic<2>(std::vector<double>(net.num_nodes(), 5.0), target),
                       net.springs);
  obj.set_fixed_dofs(net.top_row_fixed());
  Vector x = stretched;
  ProjectedNewtonOptions options;
  options.stopping.gradient_tolerance = 1e-10;
  SolverSummary s = solve_projected_newton(obj, x, options);
  INFO(s.full_report());
  CHECK(s.termination == TerminationType::kConverged);
  CHECK(s.final_gradient_norm <= 1e-10);
  CHECK(s.iterations < 30);
  // The rate, from the records: after the first step and above the rounding floor (1e-11),
  // ‖g_{k+1}‖ ≤ C ‖g_k‖² with C = 0.1 (observed: 2e-3). A linearly converging method, ‖g_{k+1}‖ =
  // r ‖g_k‖, gives a ratio ‖g_{k+1}‖ / ‖g_k‖² = r / ‖g_k‖ that grows without bound as ‖g_k‖ → 0
  // (with make_problem's compressed springs, r ≈ 0.02: ratios up to 1e8).
  REQUIRE(s.records.size() >= 3);
  int quadratic_steps = 0;
  for (std::size_t k = 1; k + 1 < s.records.size(); ++k) {
    const double gk = s.records[k].gradient_norm, gk1 = s.records[k + 1].gradient_norm;
    if (gk1 < 1e-11) continue;
    INFO("PN iteration " << k << ": |g| " << gk << " -> " << gk1);
    CHECK(gk1 / (gk * gk) <= 0.1);
    ++quadratic_steps;
  }
  CHECK(quadratic_steps >= 2);
  // Every spring with a free end is stretched at the solution.
  for (Index e = 0; e < net.springs.num_elements(); ++e) {
    const auto [a, b] = net.springs.edges[e];
    if (obj.fixed_dofs()[2 * a] && obj.fixed_dofs()[2 * b]) continue;
    CHECK((x.segment<2>(2 * a) - x.segment<2>(2 * b)).norm() > net.springs.rest[e]);
  }
  // Energy decreases monotonically.
  for (std::size_t k = 1; k < s.records.size(); ++k) CHECK(s.records[k].energy <= s.records[k - 1].energy);
  // Fixed DOFs did not move.
  for (int i = 0; i < net.nx; ++i) CHECK(x[2 * net.node(i, net.ny - 1) + 1] == stretched[2 * net.node(i, net.ny - 1) + 1]);
}

TEST_CASE("L-BFGS variants reach the projected Newton minimum") {
  SpringNet net(10, 8);
  auto obj = make_problem(net);
  Vector x_pn = net.rest_positions;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-11;
  const SolverSummary s_pn = solve_projected_newton(obj, x_pn, pn);
  INFO(s_pn.full_report());
  REQUIRE(s_pn.converged());

  LbfgsOptions options;
  options.stopping.gradient_tolerance = 1e-9;
  options.history = 7;
  SUBCASE("scaled identity") {
    Vector x = net.rest_positions;
    ScaledIdentityInverse op;
    options.line_search.armijo = 1e-4;
    const SolverSummary s = solve_lbfgs(obj, x, op, options);
    INFO(s.brief_report());
    CHECK(s.converged());
    CHECK(std::abs(s.final_energy - s_pn.final_energy) <= 1e-9 * std::abs(s_pn.final_energy));
    CHECK((x - x_pn).norm() < 1e-6);
  }
  SUBCASE("lagged Hessian with the quadratic-model step") {
    Vector x = net.rest_positions;
    LaggedHessianInverse<decltype(obj)> op;
    options.initial_step = InitialStep::kQuadraticModel;
    const SolverSummary s = solve_lbfgs(obj, x, op, options);
    INFO(s.brief_report());
    CHECK(s.converged());
    CHECK(s.factorizations == 1);
    CHECK((x - x_pn).norm() < 1e-6);
  }
  SUBCASE("fixed matrix") {
    Vector x = net.rest_positions;
    Vector g;
    SparseMatrix H;
    obj.value_gradient_hessian(net.rest_positions, g, H);
    FixedMatrixInverse op(H);
    const SolverSummary s = solve_lbfgs(obj, x, op, options);
    INFO(s.brief_report());
    CHECK(s.converged());
    CHECK((x - x_pn).norm() < 1e-6);
  }
}

TEST_CASE("the callback can stop a solve, and invalid options are reported") {
  SpringNet net(6, 5);
  auto obj = make_problem(net);
  Vector x = net.rest_positions;
  LbfgsOptions options;
  options.stopping.gradient_tolerance = 1e-12;
  int calls = 0;
  options.callback = [&](const IterationRecord& r, const Vector&) {
    ++calls;
    return r.iteration == 3 ? CallbackResult::kAbort : CallbackResult::kContinue;
  };
  ScaledIdentityInverse op;
  SolverSummary s = solve_lbfgs(obj, x, op, options);
  CHECK(s.termination == TerminationType::kUserAbort);
  CHECK(s.iterations == 3);
  CHECK(calls == 3);
  options.history = -1;
  s = solve_lbfgs(obj, x, op, options);
  CHECK(s.termination == TerminationType::kInvalidOptions);
  CHECK(s.message.find("history") != std::string::npos);
  CHECK(to_json(s)["termination"] == "invalid_options");
}

TEST_CASE("characteristic-norm target is tol² · stiffness · geometry · (n − n_fixed)/n · (Σa)² · h⁴") {
  CharacteristicNormInputs in;
  in.tolerance = 1e-5;
  in.stiffness_scale_sq = 9.0;
  in.geometry_scale_sq = 4.0;
  in.num_nodes = 10;
  in.num_fixed_nodes = 1;
  in.time_step = 0.5;
  CHECK(characteristic_norm_target_sq(in) == doctest::Approx(1e-10 * 9.0 * 4.0 * 0.9 * 0.0625));
  CHECK(characteristic_norm_target(in) == doctest::Approx(std::sqrt(1e-10 * 9.0 * 4.0 * 0.9 * 0.0625)));
}

TEST_CASE("a non-positive-definite matrix is a status, not a crash") {
  SparseMatrix A(2, 2);
  A.insert(0, 0) = 1.0;
  A.insert(1, 0) = 2.0;
  A.insert(1, 1) = 1.0;
  A.makeCompressed();
  for (auto type : {LinearSolverType::kCholmodSupernodal, LinearSolverType::kEigenSimplicialLDLT}) {
    SparseCholesky chol(type);
    CHECK(chol.analyze(A) == LinearSolverStatus::kSuccess);
    CHECK(chol.factorize(A) == LinearSolverStatus::kNotPositiveDefinite);
    Vector x;
    CHECK(chol.solve(Vector::Ones(2), x) == LinearSolverStatus::kNotAnalyzed);
  }
}

TEST_CASE("a lagged operator is refreshed inside a solve by iteration count and by energy drop") {
  SpringNet net(10, 8);
  auto obj = make_problem(net);
  Vector x_pn = net.rest_positions;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-11;
  REQUIRE(solve_projected_newton(obj, x_pn, pn).converged());
  LbfgsOptions options;
  options.stopping.gradient_tolerance = 1e-9;

  // The documented rule, replayed over the records: before iteration k + 1 (k ≥ 1), refresh if
  // due after the iterations since the last refresh, at the energy after iteration k.
  auto expected_factorizations = [](const SolverSummary& s, const InSolveRefresh& rule) {
    int count = 1, since = 0;
    double at_refresh = s.records[0].energy;
    for (int k = 1; k < s.iterations; ++k) {
      ++since;
      if (rule.due(since, s.records[k].energy, at_refresh)) {
        ++count;
        since = 0;
        at_refresh = s.records[k].energy;
      }
    }
    return count;
  };
  SUBCASE("every 3 iterations") {
    options.in_solve_refresh.interval = 3;
    Vector x = net.rest_positions;
    LaggedHessianInverse<decltype(obj)> op;
    const SolverSummary s = solve_lbfgs(obj, x, op, options);
    INFO(s.brief_report());
    CHECK(s.converged());
    REQUIRE(s.iterations >= 4);
    CHECK(s.factorizations == 1 + (s.iterations - 1) / 3);
    CHECK(s.factorizations == expected_factorizations(s, options.in_solve_refresh));
    CHECK((x - x_pn).norm() < 1e-6);
  }
  SUBCASE("after every 1 % energy drop") {
    options.in_solve_refresh.energy_drop = 0.01;  // the solve lowers the energy by 5 %
    Vector x = net.rest_positions;
    LaggedHessianInverse<decltype(obj)> op;
    const SolverSummary s = solve_lbfgs(obj, x, op, options);
    INFO(s.brief_report());
    CHECK(s.converged());
    CHECK(s.factorizations > 1);
    CHECK(s.factorizations == expected_factorizations(s, options.in_solve_refresh));
    CHECK((x - x_pn).norm() < 1e-6);
  }
  SUBCASE("an operator without a lagged matrix ignores the policy") {
    Vector x1 = net.rest_positions, x2 = net.rest_positions;
    ScaledIdentityInverse op1, op2;
    options.line_search.armijo = 1e-4;
    const SolverSummary plain = solve_lbfgs(obj, x1, op1, options);
    options.in_solve_refresh = {2, 0.1};
    const SolverSummary with_policy = solve_lbfgs(obj, x2, op2, options);
    CHECK(plain.iterations == with_policy.iterations);
    CHECK((x1 - x2).norm() == 0.0);
  }
  SUBCASE("impossible settings are reported by name") {
    Vector x = net.rest_positions;
    LaggedHessianInverse<decltype(obj)> op;
    options.in_solve_refresh.interval = -1;
    SolverSummary s = solve_lbfgs(obj, x, op, options);
    CHECK(s.termination == TerminationType::kInvalidOptions);
    CHECK(s.message.find("refresh interval") != std::string::npos);
    options.in_solve_refresh = {0, 1.0};
    s = solve_lbfgs(obj, x, op, options);
    CHECK(s.termination == TerminationType::kInvalidOptions);
    CHECK(s.message.find("energy drop") != std::string::npos);
  }
}


TEST_CASE("function_tolerance ends a solve whose energy stops changing, as not converged but usable") {
  SpringNet net(10, 8);
  auto obj = make_problem(net);
  LbfgsOptions options;
  options.stopping.gradient_tolerance = 1e-14;  // unreachable before the energy settles
  options.stopping.max_iterations = 5000;
  ScaledIdentityInverse op;
  Vector x_off = net.rest_positions;
  const SolverSummary off = solve_lbfgs(obj, x_off, op, options);
  INFO(off.brief_report());
  CHECK(off.termination != TerminationType::kFunctionTolerance);

  options.stopping.function_tolerance = 1e-6;
  Vector x = net.rest_positions;
  const SolverSummary s = solve_lbfgs(obj, x, op, options);
  INFO(s.brief_report() << "; " << s.message);
  REQUIRE(s.termination == TerminationType::kFunctionTolerance);
  CHECK_FALSE(s.converged());
  CHECK(s.usable());
  CHECK(s.iterations < off.iterations);
  // The test is the one documented: the last iteration changed the energy by at most 1e-6
  // relative, every earlier one by more.
  const auto rel = [&](std::size_t k) {
    return std::abs(s.records[k].energy - s.records[k - 1].energy) / std::abs(s.records[k - 1].energy);
  };
  CHECK(rel(s.records.size() - 1) <= 1e-6);
  for (std::size_t k = 1; k + 1 < s.records.size(); ++k) CHECK(rel(k) > 1e-6);
  CHECK(to_json(s)["termination"] == "function_tolerance");

  options.stopping.function_tolerance = 1.0;
  CHECK(solve_lbfgs(obj, x, op, options).termination == TerminationType::kInvalidOptions);
  options.stopping.function_tolerance = 0.0;
  options.stopping.max_stalled_iterations = 0;
  const SolverSummary bad = solve_lbfgs(obj, x, op, options);
  CHECK(bad.termination == TerminationType::kInvalidOptions);
  CHECK(bad.message.find("max_stalled_iterations") != std::string::npos);
}

TEST_CASE("the L-BFGS curvature guard: an infinite threshold keeps no pair, which is history 0") {
  SpringNet net(8, 6);
  auto obj = make_problem(net);
  LbfgsOptions options;
  options.stopping.gradient_tolerance = 1e-8;
  options.stopping.max_iterations = 300;  // history 0 is gradient descent: slow, and compared iterate by iterate
  LaggedHessianInverse<decltype(obj)> op;
  options.history = 0;
  Vector x0 = net.rest_positions;
  const SolverSummary none = solve_lbfgs(obj, x0, op, options);
  options.history = 5;
  options.curvature_threshold = std::numeric_limits<double>::max();
  Vector x1 = net.rest_positions;
  const SolverSummary guarded = solve_lbfgs(obj, x1, op, options);
  INFO(none.brief_report() << "\n" << guarded.brief_report());
  CHECK(guarded.iterations == none.iterations);
  CHECK((x1 - x0).norm() == 0.0);
  // With the default threshold the pairs are kept, and L-BFGS needs fewer iterations.
  options.curvature_threshold = LbfgsOptions{}.curvature_threshold;
  Vector x2 = net.rest_positions;
  const SolverSummary lbfgs = solve_lbfgs(obj, x2, op, options);
  INFO(lbfgs.brief_report());
  CHECK(lbfgs.iterations < none.iterations);
  options.curvature_threshold = -1.0;
  CHECK(solve_lbfgs(obj, x2, op, options).termination == TerminationType::kInvalidOptions);
}

TEST_CASE("usable() means the returned energy is finite and not above the start's") {
  SolverSummary s;
  s.termination = TerminationType::kMaxIterations;
  s.initial_energy = 2.0;
  s.final_energy = 1.0;
  CHECK(s.usable());
  s.final_energy = 2.5;  // e.g. an ADMM solve stopped by its cap above its start
  CHECK_FALSE(s.usable());
  s.final_energy = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(s.usable());
  s.final_energy = 1.0;
  s.termination = TerminationType::kInvalidOptions;
  CHECK_FALSE(s.usable());
}
