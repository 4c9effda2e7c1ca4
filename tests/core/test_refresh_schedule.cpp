// The factorization schedule of the lagged operators across solves (HessianRefresh): a period,
// an iteration-growth trigger, the manual schedule, and the refresh a changed fixed set forces.
#include <doctest/doctest.h>

#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/initial_inverse/incomplete_cholesky_inverse.hpp"
#include "dd_opt/solvers/gsdd.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "spring_net.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

using namespace dd_opt;
using test_support::make_problem;
using test_support::SpringNet;

namespace {

using NetObjective = decltype(make_problem(std::declval<const SpringNet&>()));

/// The start of solve k of a sequence: the rest positions, the free nodes shifted by k·(0.02, −0.01),
/// like the slowly changing start points of a time integrator's frames.
Vector start_point(const SpringNet& net, const NetObjective& obj, int k) {
  Vector x = net.rest_positions;
  for (Index i = 0; i < x.size(); ++i)
    if (!obj.fixed_dofs()[i]) x[i] += (i % 2 == 0 ? 0.02 : -0.01) * k;
  return x;
}

/// The factorizations of each of `solves` solves from `start_point`s.
template <class Op>
std::vector<int> factorizations_per_solve(const SpringNet& net, const NetObjective& obj, Op& op, int solves) {
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-8;
  std::vector<int> out;
  for (int k = 0; k < solves; ++k) {
    Vector x = start_point(net, obj, k);
    const SolverSummary s = solve_lbfgs(obj, x, op, options);
    INFO(s.brief_report());
    CHECK(s.converged());
    out.push_back(s.factorizations);
  }
  return out;
}

}  // namespace

TEST_CASE("a lagged operator refactorizes at the start of every period-th solve and keeps its factors between") {
  SpringNet net(10, 8);
  const auto obj = make_problem(net);
  const HessianRefresh period3{3, 0.0};
  const std::vector<int> every_third = {1, 0, 0, 1, 0, 0, 1};
  {
    LaggedHessianInverse<NetObjective> lagged(period3);
    CHECK(factorizations_per_solve(net, obj, lagged, 7) == every_third);
  }
  {
    IncompleteCholeskyInverse<NetObjective> incomplete(period3);
    CHECK(factorizations_per_solve(net, obj, incomplete, 7) == every_third);
  }
  {
    DecomposedInverseOptions dopt;
    dopt.refresh = period3;
    auto dot = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{3}, dopt);
    CHECK(factorizations_per_solve(net, obj, dot, 7) == every_third);
    CHECK(dot.stats().refreshes == 3);
  }
  {
    LaggedHessianInverse<NetObjective> every(HessianRefresh::kEverySolve);
    CHECK(factorizations_per_solve(net, obj, every, 4) == std::vector<int>{1, 1, 1, 1});
    LaggedHessianInverse<NetObjective> manual(HessianRefresh::kManual);
    CHECK(factorizations_per_solve(net, obj, manual, 4) == std::vector<int>{1, 0, 0, 0});
  }
}

TEST_CASE("a kept factorization serves a later solve exactly as the factorization made for it") {
  // Solve 2 on period-2 factors from solve 1's start equals a solve on a manual operator
  // refreshed there: reuse changes which matrix is factorized, nothing else.
  SpringNet net(10, 8);
  const auto obj = make_problem(net);
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-8;
  auto kept = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{3},
                                DecomposedInverseOptions{HessianRefresh{2, 0.0}});
  Vector x = start_point(net, obj, 0);
  REQUIRE(solve_lbfgs(obj, x, kept, options).converged());
  x = start_point(net, obj, 1);
  const SolverSummary on_kept = solve_lbfgs(obj, x, kept, options);
  CHECK(on_kept.factorizations == 0);

  auto manual = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{3},
                                  DecomposedInverseOptions{HessianRefresh::kManual});
  PhaseTimes t;
  REQUIRE(manual.refresh(obj, start_point(net, obj, 0), t) == LinearSolverStatus::kSuccess);
  Vector y = start_point(net, obj, 1);
  const SolverSummary on_manual = solve_lbfgs(obj, y, manual, options);
  CHECK(on_manual.factorizations == 0);
  REQUIRE(on_kept.iterations == on_manual.iterations);
  CHECK((x - y).norm() == 0.0);
}

TEST_CASE("the iteration-growth trigger refreshes after a solve that took more than r times the first one's iterations") {
  SpringNet net(10, 8);
  const auto obj = make_problem(net);
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-8;
  // The minimum, and a start near it: few iterations on factors made there.
  Vector minimum = net.rest_positions;
  {
    LaggedHessianInverse<NetObjective> op;
    REQUIRE(solve_lbfgs(obj, minimum, op, options).converged());
  }
  Vector near = minimum;
  for (Index i = 0; i < near.size(); ++i)
    if (!obj.fixed_dofs()[i]) near[i] += 1e-5 * ((i * 7) % 5 - 2);
  for (const bool growth_on : {true, false}) {
    CAPTURE(growth_on);
    auto dot = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{3},
                                 DecomposedInverseOptions{HessianRefresh{0, growth_on ? 1.5 : 0.0}});
    Vector x = near;
    const SolverSummary first = solve_lbfgs(obj, x, dot, options);
    x = net.rest_positions;  // far from the factors' point: more iterations on them
    const SolverSummary far = solve_lbfgs(obj, x, dot, options);
    x = near;
    const SolverSummary after = solve_lbfgs(obj, x, dot, options);
    INFO(first.iterations << " then " << far.iterations << " iterations");
    REQUIRE(far.iterations > 1.5 * first.iterations);
    CHECK(first.factorizations == 1);
    CHECK(far.factorizations == 0);
    CHECK(after.factorizations == (growth_on ? 1 : 0));
    CHECK(after.converged());
  }
}

TEST_CASE("the factor age counts solves from a refresh, the one under way included, and compares iterations with the first") {
  struct NoFixed {};  // an objective without a fixed set: only the counts matter here
  const NoFixed objective;
  const Vector point = Vector::Zero(2);
  LaggedFactorAge age;
  const HessianRefresh growth{0, 1.5};
  CHECK(age.due(growth, objective, false));  // nothing factorized yet
  age.refreshed(objective, point);                  // at the start of solve 1
  CHECK(age.solves() == 1);
  age.solve_ended(10);
  CHECK_FALSE(age.due(growth, objective, true));  // 10 is the first solve's count
  age.solve_ended(15);                            // not more than 1.5 × 10
  CHECK_FALSE(age.due(growth, objective, true));
  age.solve_ended(16);
  CHECK(age.due(growth, objective, true));  // 16 > 15
  age.refreshed(objective, point);
  age.solve_ended(2);
  CHECK_FALSE(age.due(growth, objective, true));  // compared with the new first solve: 2
  age.solve_ended(4);
  CHECK(age.due(growth, objective, true));  // 4 > 3
  age.refreshed(objective, point);
  age.solve_ended(0);
  CHECK_FALSE(age.due(growth, objective, true));
  age.solve_ended(1);
  CHECK_FALSE(age.due(growth, objective, true));  // a first solve of 0 iterations counts as 1
  age.solve_ended(2);
  CHECK(age.due(growth, objective, true));

  // Period 1: the start of every solve refreshes, after a refresh inside the previous solve
  // and after one between solves alike.
  LaggedFactorAge every;
  const HessianRefresh period1 = HessianRefresh::kEverySolve;
  CHECK(every.due(period1, objective, false));
  every.refreshed(objective, point);
  CHECK(every.solves() == 1);
  every.refreshed(objective, point);  // inside the solve (an in-solve refresh)
  CHECK(every.solves() == 1);
  every.solve_ended(7);
  CHECK(every.due(period1, objective, true));
  every.refreshed(objective, point);
  every.solve_ended(3);
  every.refreshed(objective, point);  // between solves (Method::refresh_at)
  CHECK(every.solves() == 0);
  CHECK(every.due(period1, objective, true));
  // Period 2: a refresh between solves makes the next solve the first on the factors.
  LaggedFactorAge two;
  two.refreshed(objective, point);  // between solves
  CHECK_FALSE(two.due(HessianRefresh{2, 0.0}, objective, true));
  two.solve_ended(3);
  CHECK_FALSE(two.due(HessianRefresh{2, 0.0}, objective, true));
  two.solve_ended(3);
  CHECK(two.due(HessianRefresh{2, 0.0}, objective, true));
  // A solve that ended before preparing the operator (a non-finite start) is not counted: its
  // 50 iterations are not the latest solve's.
  LaggedFactorAge unprepared;
  const HessianRefresh growth1{0, 1.0};
  CHECK(unprepared.due(growth1, objective, false));
  unprepared.refreshed(objective, point);
  unprepared.solve_ended(10);
  unprepared.solve_ended(50);
  CHECK_FALSE(unprepared.due(growth1, objective, true));
}

TEST_CASE("a changed fixed set refactorizes a kept factorization, and the newly fixed DOFs stay where they are") {
  SpringNet net(10, 8);
  auto obj = make_problem(net);
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-8;
  auto check = [&](auto& op, const std::string& name) {
    CAPTURE(name);
    obj.set_fixed_dofs(net.top_row_fixed());
    Vector x = net.rest_positions;
    REQUIRE(solve_lbfgs(obj, x, op, options).factorizations == 1);
    // Fix the bottom row too, where the first solve left it.
    std::vector<std::uint8_t> mask = net.top_row_fixed();
    for (int i = 0; i < net.nx; ++i) mask[2 * net.node(i, 0)] = mask[2 * net.node(i, 0) + 1] = 1;
    obj.set_fixed_dofs(mask);
    const Vector start = x;
    const SolverSummary s = solve_lbfgs(obj, x, op, options);
    INFO(s.brief_report());
    CHECK(s.converged());
    CHECK(s.factorizations == 1);
    double moved = 0.0;
    for (Index i = 0; i < x.size(); ++i)
      if (mask[i]) moved = std::max(moved, std::abs(x[i] - start[i]));
    CHECK(moved == 0.0);
    // The same fixed set again: the factors are kept.
    CHECK(solve_lbfgs(obj, x, op, options).factorizations == 0);
  };
  LaggedHessianInverse<NetObjective> lagged(HessianRefresh::kManual);
  check(lagged, "lbfgs-h");
  IncompleteCholeskyInverse<NetObjective> incomplete(HessianRefresh::kManual);
  check(incomplete, "lbfgs-hi");
  auto dot = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{3},
                               DecomposedInverseOptions{HessianRefresh::kManual});
  check(dot, "dot");
}

TEST_CASE("GSDD keeps its subdomain factors across solves on the operator's schedule") {
  SpringNet net(10, 8);
  const auto obj = make_problem(net);
  GsddOptions options;
  options.stopping.gradient_tolerance = 1e-6;
  auto op = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{3},
                              DecomposedInverseOptions{HessianRefresh{2, 0.0}});
  std::vector<int> factorizations;
  for (int k = 0; k < 4; ++k) {
    Vector x = start_point(net, obj, k);
    const SolverSummary s = solve_gsdd(obj, x, op, options);
    CHECK(s.converged());
    factorizations.push_back(s.factorizations);
  }
  CHECK(factorizations == std::vector<int>{1, 0, 1, 0});
}

TEST_CASE("a refresh schedule that does not validate is refused by every lagged operator, naming the field") {
  SpringNet net(6, 5);
  const auto obj = make_problem(net);
  for (const HessianRefresh bad : {HessianRefresh{-1, 0.0}, HessianRefresh{1, 0.5}, HessianRefresh{1, -1.0},
                                   HessianRefresh{1, std::numeric_limits<double>::infinity()},
                                   HessianRefresh{1, std::numeric_limits<double>::quiet_NaN()}}) {
    CAPTURE(bad.period);
    CAPTURE(bad.iteration_growth);
    std::string error;
    CHECK_FALSE(bad.validate(&error));
    const std::string field = bad.period < 0 ? "refresh.period" : "refresh.iteration_growth";
    CHECK(error.find(field) != std::string::npos);
    CHECK_THROWS_WITH_AS(LaggedHessianInverse<NetObjective>{bad}, doctest::Contains(field.c_str()), std::invalid_argument);
    CHECK_THROWS_WITH_AS(IncompleteCholeskyInverse<NetObjective>{bad}, doctest::Contains(field.c_str()),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{2},
                                           DecomposedInverseOptions{bad}),
                         doctest::Contains(field.c_str()), std::invalid_argument);
  }
  for (const HessianRefresh good : {HessianRefresh{0, 0.0}, HessianRefresh{5, 1.0}, HessianRefresh{0, 2.5}})
    CHECK(good.validate(nullptr));
}
