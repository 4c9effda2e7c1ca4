// PCG on the decomposed operator: the Krylov solve itself, DOT's Krylov-accelerated initial
// inverse, Newton–Krylov–Schwarz, their records and refusals, and the motion basis of a coarse
// level.
#include <doctest/doctest.h>

#include "dd_opt/decomposition/coarse_basis.hpp"
#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/linear/krylov.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/solvers/newton_krylov.hpp"
#include "dd_opt/solvers/projected_newton.hpp"
#include "dd_opt/solvers/registry.hpp"
#include "spring_net.hpp"

#include <Eigen/Cholesky>

#include <cmath>
#include <limits>

using namespace dd_opt;
using test_support::make_problem;
using test_support::SpringNet;

namespace {
/// The net hanging from its top row, pulled far (60 rest lengths down, 20 across) by weak
/// springs: a static problem whose response is global.
auto make_static_problem(const SpringNet& net) {
  ElementObjective obj(net.num_nodes(), net.pull(1e-3, 20.0, -60.0), net.springs);
  obj.set_fixed_dofs(net.top_row_fixed());
  return obj;
}

/// The lower triangle of the 1D Laplacian (Dirichlet ends) plus `shift` on the diagonal.
SparseMatrix laplacian_1d(Index n, double shift) {
  std::vector<Eigen::Triplet<double>> t;
  for (Index i = 0; i < n; ++i) {
    t.emplace_back(i, i, 2.0 + shift);
    if (i + 1 < n) t.emplace_back(i + 1, i, -1.0);
  }
  SparseMatrix A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

SolverSummary newton(const auto& obj, Vector& x, double tolerance) {
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = tolerance;
  return solve_projected_newton(obj, x, pn);
}
}  // namespace

TEST_CASE("preconditioned_cg meets its relative residual, counts its steps and stops at its cap") {
  const Index n = 200;
  const SparseMatrix A = laplacian_1d(n, 1e-3);
  const Eigen::MatrixXd full = Eigen::MatrixXd(symmetric_from_lower(A));
  Vector b = Vector::LinSpaced(n, -1.0, 2.0);
  const Preconditioner jacobi = [&](const Vector& r, Vector& z) { z = r / (2.0 + 1e-3); };

  Vector x;
  const KrylovResult loose = preconditioned_cg(A, b, x, jacobi, 1000, 1e-3);
  CHECK(loose.converged);
  CHECK(loose.finite);
  CHECK((b - full * x).norm() <= 1e-3 * b.norm() * (1 + 1e-9));
  CHECK(loose.relative_residual <= 1e-3);
  const KrylovResult tight = preconditioned_cg(A, b, x, jacobi, 1000, 1e-10);
  CHECK(tight.converged);
  CHECK(tight.iterations > loose.iterations);
  CHECK((b - full * x).norm() <= 1e-9 * b.norm());

  // The cap: five steps, not converged, the fifth iterate returned.
  const KrylovResult capped = preconditioned_cg(A, b, x, jacobi, 5, 1e-10);
  CHECK(capped.iterations == 5);
  CHECK_FALSE(capped.converged);
  CHECK(capped.relative_residual > 1e-10);

  // A cap of exactly the steps the solve needs: converged, at the cap.
  const KrylovResult at_cap = preconditioned_cg(A, b, x, jacobi, tight.iterations, 1e-10);
  CHECK(at_cap.converged);
  CHECK(at_cap.iterations == tight.iterations);

  // The exact inverse as preconditioner: one step.
  const Eigen::LLT<Eigen::MatrixXd> llt(full);
  const Preconditioner exact = [&](const Vector& r, Vector& z) { z = llt.solve(r); };
  const KrylovResult one = preconditioned_cg(A, b, x, exact, 50, 1e-8);
  CHECK(one.iterations == 1);
  CHECK(one.converged);

  // b = 0: x = 0 without a step.
  const KrylovResult zero = preconditioned_cg(A, Vector::Zero(n), x, jacobi, 50, 1e-8);
  CHECK(zero.iterations == 0);
  CHECK(x.isZero(0.0));

  // A preconditioner giving NaN: not finite, not converged.
  const Preconditioner broken = [](const Vector& r, Vector& z) {
    z = r;
    z[0] = std::numeric_limits<double>::quiet_NaN();
  };
  const KrylovResult bad = preconditioned_cg(A, b, x, broken, 50, 1e-8);
  CHECK_FALSE(bad.finite);
  CHECK_FALSE(bad.converged);
}

TEST_CASE("Krylov options: validation and what the decomposed operator refuses") {
  KrylovOptions k;
  std::string error;
  CHECK(k.validate(&error));
  k.max_iterations = 0;
  CHECK_FALSE(k.validate(&error));
  CHECK(error.find("krylov.max_iterations") != std::string::npos);
  k = {};
  for (double bad : {0.0, 1.0, -0.5, std::numeric_limits<double>::quiet_NaN()}) {
    k.relative_tolerance = bad;
    CHECK_FALSE(k.validate(&error));
    CHECK(error.find("krylov.relative_tolerance") != std::string::npos);
  }

  SpringNet net(12, 8);
  auto obj = make_problem(net);
  DecomposedInverseOptions average;
  average.krylov = KrylovOptions{};
  CHECK_THROWS_WITH_AS(make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4}, average),
                       doctest::Contains("symmetric merge"), std::invalid_argument);
  // One subdomain: the operator is H⁻¹ itself, any merge is accepted.
  CHECK_NOTHROW(make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{1}, average));
  DecomposedInverseOptions invalid;
  invalid.merge = MergeWeighting::kSymmetric;
  invalid.krylov = KrylovOptions{0, 0.1, true};
  CHECK_THROWS_WITH_AS(make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4}, invalid),
                       doctest::Contains("krylov.max_iterations"), std::invalid_argument);
}

TEST_CASE("Krylov-accelerated DOT: with one subdomain the iterates of plain DOT; with eight, about L-BFGS-H's iterations") {
  SpringNet net(24, 16);
  auto obj = make_static_problem(net);
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-7;
  options.stopping.max_iterations = 20000;

  DecomposedInverseOptions plain;
  plain.merge = MergeWeighting::kSymmetric;
  DecomposedInverseOptions accelerated = plain;
  accelerated.krylov = KrylovOptions{200, 1e-10, false};

  // One subdomain: the solve is skipped, bit for bit plain DOT.
  {
    auto a = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{1}, plain);
    auto b = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{1}, accelerated);
    Vector xa = net.rest_positions, xb = net.rest_positions;
    const SolverSummary sa = solve_lbfgs(obj, xa, a, options, "dot");
    const SolverSummary sb = solve_lbfgs(obj, xb, b, options, "dot");
    REQUIRE(sa.converged());
    REQUIRE(sa.records.size() == sb.records.size());
    for (size_t k = 0; k < sa.records.size(); ++k) CHECK(sa.records[k].energy == sb.records[k].energy);
    CHECK((xa - xb).norm() == 0.0);
    CHECK(sb.krylov_iterations == 0);
  }

  // Eight subdomains: solved to 1e-10, the initial inverse is H⁻¹ up to rounding, so the
  // iterations are L-BFGS-H's (one subdomain), far below one-level DOT's.
  Vector x1 = net.rest_positions, x8 = net.rest_positions, xk = net.rest_positions;
  auto one = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{1}, plain);
  auto eight = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{8}, plain);
  auto krylov = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{8}, accelerated);
  const SolverSummary s1 = solve_lbfgs(obj, x1, one, options, "dot");
  const SolverSummary s8 = solve_lbfgs(obj, x8, eight, options, "dot");
  const SolverSummary sk = solve_lbfgs(obj, xk, krylov, options, "dot");
  MESSAGE("iterations: one subdomain " << s1.iterations << ", eight " << s8.iterations << ", eight with PCG "
                                       << sk.iterations << " (" << sk.krylov_iterations << " PCG steps)");
  REQUIRE(s1.converged());
  REQUIRE(s8.converged());
  REQUIRE(sk.converged());
  CHECK(std::abs(sk.iterations - s1.iterations) <= std::max(2, s1.iterations / 10));
  CHECK(sk.iterations * 2 < s8.iterations);
  CHECK((xk - x1).cwiseAbs().maxCoeff() < 1e-5);
  // Every direction took PCG steps, recorded per iteration and summed in the summary.
  long long recorded = 0;
  for (const IterationRecord& r : sk.records) {
    if (r.iteration > 0) CHECK(r.krylov_iterations >= 1);
    recorded += r.krylov_iterations;
  }
  CHECK(recorded == sk.krylov_iterations);
  CHECK(sk.krylov_iterations == krylov.stats().krylov_iterations);
  CHECK(s8.krylov_iterations == 0);
}

TEST_CASE("Eisenstat-Walker forcing terms: the cap first, then 0.9 times the squared gradient ratio, safeguarded") {
  detail::ForcingTerm ew(KrylovOptions{100, 0.5, true});
  CHECK(ew.next(1.0) == 0.5);
  // 0.9 · 0.1² = 0.009, but the safeguard 0.9 · 0.5² = 0.225 > 0.1 holds it up.
  CHECK(ew.next(0.1) == doctest::Approx(0.225));
  // 0.9 · 0.1² = 0.009; the safeguard 0.9 · 0.225² = 0.0456 is below 0.1 and does not apply.
  CHECK(ew.next(0.01) == doctest::Approx(0.009));
  // Never below 1e-10, never above the cap.
  CHECK(ew.next(1e-12) == doctest::Approx(1e-10));
  CHECK(ew.next(0.1) == 0.5);
  ew.reset();
  CHECK(ew.next(3.0) == 0.5);
  detail::ForcingTerm fixed(KrylovOptions{100, 0.25, false});
  CHECK(fixed.next(1.0) == 0.25);
  CHECK(fixed.next(1e-6) == 0.25);
}

TEST_CASE("Newton-Krylov-Schwarz reaches PN's minimum in PN's iterations within 20 %, pinned DOFs unmoved, deterministic, its step cap honoured") {
  SpringNet net(24, 16);
  auto obj = make_static_problem(net);
  Vector x_pn = net.rest_positions;
  const SolverSummary pn = newton(obj, x_pn, 1e-8);
  REQUIRE(pn.converged());

  for (const bool coarse : {false, true}) {
    for (const int parts : {1, 4, 16}) {
      CAPTURE(coarse);
      CAPTURE(parts);
      DecomposedInverseOptions dopt;
      dopt.merge = MergeWeighting::kSymmetric;
      dopt.refresh = HessianRefresh::kManual;
      Eigen::MatrixXd points(net.num_nodes(), 2);
      for (Index v = 0; v < net.num_nodes(); ++v) points.row(v) = net.rest_positions.segment<2>(2 * v).transpose();
      if (coarse) dopt.coarse_basis = motion_basis(points, MotionSpace::kRigid);
      NewtonKrylovOptions options;
      options.stopping.gradient_tolerance = 1e-8;
      options.krylov = KrylovOptions{500, 0.1, true};
      auto op = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{parts}, dopt);
      Vector x = net.rest_positions;
      const SolverSummary s = solve_newton_krylov(obj, x, op, options);
      INFO(s.brief_report());
      MESSAGE("NKS, " << parts << " subdomains" << std::string(coarse ? ", rigid coarse level: " : ": ") << s.iterations
                      << " iterations, " << s.krylov_iterations << " PCG steps (PN " << pn.iterations << ")");
      REQUIRE(s.converged());
      CHECK(s.iterations <= 1.2 * pn.iterations);
      CHECK(s.iterations >= 0.8 * pn.iterations);
      for (const IterationRecord& r : s.records) CHECK(r.krylov_iterations <= options.krylov.max_iterations);
      CHECK(std::abs(s.final_energy - pn.final_energy) <= 1e-10 * std::abs(pn.final_energy));
      CHECK((x - x_pn).cwiseAbs().maxCoeff() < 1e-6);
      CHECK(s.factorizations == s.iterations);
      // One subdomain: H⁻¹ preconditions, one PCG step per iteration.
      if (parts == 1) CHECK(s.krylov_iterations == s.iterations);
      if (parts > 1) CHECK(s.krylov_iterations > s.iterations);
      for (size_t i = 0; i < obj.fixed_dofs().size(); ++i)
        if (obj.fixed_dofs()[i]) CHECK(x[static_cast<Eigen::Index>(i)] == net.rest_positions[static_cast<Eigen::Index>(i)]);
      // The same input, the same run.
      auto again = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{parts}, dopt);
      Vector y = net.rest_positions;
      const SolverSummary t = solve_newton_krylov(obj, y, again, options);
      CHECK(t.iterations == s.iterations);
      CHECK(t.krylov_iterations == s.krylov_iterations);
      CHECK((x - y).norm() == 0.0);
    }
  }

  // A cap of 3 PCG steps, given to the solver (the operator has no Krylov options of its own):
  // no direction takes more, and the solve still converges.
  DecomposedInverseOptions dopt;
  dopt.merge = MergeWeighting::kSymmetric;
  auto op = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{16}, dopt);
  NewtonKrylovOptions capped;
  capped.stopping.gradient_tolerance = 1e-8;
  capped.krylov = KrylovOptions{3, 1e-6, false};
  Vector x = net.rest_positions;
  const SolverSummary s = solve_newton_krylov(obj, x, op, capped);
  INFO(s.brief_report());
  CHECK(s.converged());
  for (const IterationRecord& r : s.records) CHECK(r.krylov_iterations <= 3);
  CHECK(s.krylov_iterations > 0);
}

TEST_CASE("Newton-Krylov-Schwarz refuses the average merge and invalid Krylov options") {
  SpringNet net(12, 8);
  auto obj = make_problem(net);
  auto op = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4});  // average merge
  Vector x = net.rest_positions;
  const SolverSummary s = solve_newton_krylov(obj, x, op);
  CHECK(s.termination == TerminationType::kInvalidOptions);
  CHECK(s.message.find("symmetric") != std::string::npos);
  CHECK((x - net.rest_positions).norm() == 0.0);
  DecomposedInverseOptions dopt;
  dopt.merge = MergeWeighting::kSymmetric;
  auto symmetric = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4}, dopt);
  NewtonKrylovOptions invalid;
  invalid.krylov.relative_tolerance = 2.0;
  const SolverSummary t = solve_newton_krylov(obj, x, symmetric, invalid);
  CHECK(t.termination == TerminationType::kInvalidOptions);
  CHECK(t.message.find("krylov.relative_tolerance") != std::string::npos);
  CHECK(t.options.get<double>("krylov.relative_tolerance"));
}

TEST_CASE("the registry's nks and dot take Krylov options; every other method and the average merge refuse them") {
  SpringNet net(16, 12);
  auto obj = make_static_problem(net);
  using P = decltype(obj);
  const auto registry = MethodRegistry<P>::with_defaults();
  MethodContext<P> c;
  c.objective = &obj;
  c.incidence = incidence_of(net.springs, net.num_nodes());
  c.parts = PartCount{4};
  c.options.stopping.gradient_tolerance = 1e-8;

  // nks: its default Krylov options, the symmetric merge by default.
  Vector x = net.rest_positions;
  const SolverSummary nks = registry.create("nks", c)->solve(x);
  INFO(nks.brief_report());
  CHECK(nks.converged());
  CHECK(nks.krylov_iterations > 0);
  CHECK(*nks.options.get<long long>("krylov.max_iterations") == KrylovOptions{}.max_iterations);
  REQUIRE(registry.create("nks", c)->decomposition());
  CHECK(registry.create("nks", c)->decomposition()->num_subdomains() == 4);

  // dot with Krylov options: accelerated (symmetric merge by default).
  MethodContext<P> d = c;
  d.options = registry.default_options("dot");
  d.options.stopping.gradient_tolerance = 1e-8;
  d.krylov = KrylovOptions{50, 1e-3, true};
  x = net.rest_positions;
  const SolverSummary dot = registry.create("dot", d)->solve(x);
  CHECK(dot.converged());
  CHECK(dot.krylov_iterations > 0);

  // The average merge, given explicitly, is refused where PCG runs.
  d.merge = MergeWeighting::kAverage;
  CHECK_THROWS_WITH_AS(registry.create("dot", d), doctest::Contains("symmetric merge"), std::invalid_argument);
  MethodContext<P> e = c;
  e.merge = MergeWeighting::kAverage;
  CHECK_THROWS_WITH_AS(registry.create("nks", e), doctest::Contains("symmetric merge"), std::invalid_argument);

  // Methods without a decomposed operator refuse Krylov options by name; nks refuses what it
  // does not use.
  MethodContext<P> f = c;
  f.krylov = KrylovOptions{};
  for (const std::string& method : registry.names()) {
    if (method == "dot" || method == "nks") continue;
    CAPTURE(method);
    CHECK_THROWS_WITH_AS(registry.create(method, f), doctest::Contains("does not use krylov"), std::invalid_argument);
  }
  MethodContext<P> h = c;
  h.options.history = 9;
  CHECK_THROWS_WITH_AS(registry.create("nks", h), doctest::Contains("does not use options.history"),
                       std::invalid_argument);
  MethodContext<P> k = c;
  k.krylov = KrylovOptions{0, 0.1, true};
  CHECK_THROWS_WITH_AS(registry.create("nks", k), doctest::Contains("krylov.max_iterations"), std::invalid_argument);
}

TEST_CASE("motion_basis: translations and rotations (or linear maps) of the points, centred and scaled") {
  Eigen::MatrixXd p2(3, 2);
  p2 << 0, 0, 4, 0, 2, 6;
  const Eigen::MatrixXd rigid2 = motion_basis(p2, MotionSpace::kRigid);
  REQUIRE(rigid2.rows() == 6);
  REQUIRE(rigid2.cols() == 3);
  CHECK(rigid2(0, 0) == 1.0);
  CHECK(rigid2(1, 1) == 1.0);
  // Centre (2, 2), scale 4: node 2 at (0, 1) rotates to (−1, 0).
  CHECK(rigid2(4, 2) == -1.0);
  CHECK(rigid2(5, 2) == 0.0);
  CHECK(motion_basis(p2, MotionSpace::kAffine).cols() == 6);

  Eigen::MatrixXd p3 = Eigen::MatrixXd::Random(10, 3);
  const Eigen::MatrixXd rigid3 = motion_basis(p3, MotionSpace::kRigid);
  CHECK(rigid3.cols() == 6);
  CHECK(motion_basis(p3, MotionSpace::kAffine).cols() == 12);
  // A linearized rotation keeps every distance to first order: (pᵢ − pⱼ)·(ω × (pᵢ − pⱼ)) = 0.
  for (int k = 3; k < 6; ++k)
    for (Index i = 0; i < 10; ++i)
      for (Index j = 0; j < 10; ++j) {
        const Eigen::Vector3d dp = (p3.row(i) - p3.row(j)).transpose();
        const Eigen::Vector3d du = rigid3.block<3, 1>(3 * i, k) - rigid3.block<3, 1>(3 * j, k);
        CHECK(std::abs(dp.dot(du)) < 1e-12);
      }
  CHECK_THROWS_AS(motion_basis(Eigen::MatrixXd::Zero(4, 1), MotionSpace::kRigid), std::invalid_argument);
  Eigen::MatrixXd nan = p2;
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(motion_basis(nan, MotionSpace::kRigid), std::invalid_argument);
}
