#include <doctest/doctest.h>

#include <algorithm>

#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/solvers/projected_newton.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "dense_operator.hpp"
#include "spring_net.hpp"

using namespace dd_opt;
using test_support::make_problem;
using test_support::SpringNet;

namespace {
}  // namespace

TEST_CASE("METIS partitions are deterministic and cover every element") {
  SpringNet net(16, 12);
  const ElementIncidence inc = incidence_of(net.springs, net.num_nodes());
  MetisPartitioner metis;
  const auto a = metis.partition_elements(inc, 4);
  const auto b = metis.partition_elements(inc, 4);
  CHECK(a == b);
  CHECK(static_cast<Index>(a.size()) == inc.num_elements());
  const Decomposition d = Decomposition::overlapping(inc, a, 4, 2);
  Index total = 0;
  for (const auto& s : d.subdomains) total += static_cast<Index>(s.elements.size());
  CHECK(total == inc.num_elements());
  CHECK(d.num_interface_nodes() > 0);
  for (Index m : d.multiplicity) CHECK(m >= 1);
  // ⌊n/B⌋ + 1 (the original DOT's rule), not ⌈n/B⌉: they differ when B divides n.
  CHECK(PartCount{0, 50}.resolve(192) == 4);
  CHECK(PartCount{0, 64}.resolve(192) == 4);
  CHECK(PartCount{0, 256}.resolve(192) == 1);
  CHECK(PartCount{0, 1024}.resolve(7476) == 8);
  CHECK(PartCount{5, 64}.resolve(192) == 5);
  CHECK_THROWS_AS(PartCount{}.resolve(192), std::invalid_argument);
}

TEST_CASE("every subdomain matrix is the principal submatrix of the global Hessian") {
  SpringNet net(9, 7);
  auto obj = make_problem(net);
  Vector x = net.rest_positions * 1.1;
  x[5] += 0.3;
  Vector g;
  SparseMatrix H;
  obj.value_gradient_hessian(x, g, H);
  const ElementIncidence inc = incidence_of(net.springs, net.num_nodes());
  const Decomposition d = Decomposition::overlapping(inc, MetisPartitioner().partition_elements(inc, 3), 3, 2);
  SubdomainMatrices sub(obj.hessian_pattern(), d);
  sub.gather_all(H);
  const Eigen::MatrixXd full = Eigen::MatrixXd(symmetric_from_lower(H));
  // An independent reference: assemble the element blocks of every element touching the
  // subdomain, restricted to the subdomain's nodes, plus the nodal weights.
  for (Index s = 0; s < d.num_subdomains(); ++s) {
    const auto& dofs = d.subdomains[s].dofs;
    const Eigen::MatrixXd local = Eigen::MatrixXd(symmetric_from_lower(sub.matrix(s)));
    REQUIRE(local.rows() == static_cast<Eigen::Index>(dofs.size()));
    for (size_t i = 0; i < dofs.size(); ++i)
      for (size_t j = 0; j < dofs.size(); ++j) CHECK(local(i, j) == full(dofs[i], dofs[j]));
    std::vector<Index> pos(obj.num_dofs(), -1);
    for (size_t k = 0; k < dofs.size(); ++k) pos[dofs[k]] = Index(k);
    Eigen::MatrixXd ref = Eigen::MatrixXd::Zero(dofs.size(), dofs.size());
    for (Index e = 0; e < net.springs.num_elements(); ++e) {
      LocalMatrix<2, 2> He;
      net.springs.eval(e, gather_element(net.springs, e, x), nullptr, &He);
      const auto nd = net.springs.element_nodes(e);
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
          const Index ga = nd[a / 2] * 2 + a % 2, gb = nd[b / 2] * 2 + b % 2;
          if (pos[ga] >= 0 && pos[gb] >= 0) ref(pos[ga], pos[gb]) += He(a, b);
        }
    }
    for (size_t k = 0; k < dofs.size(); ++k) ref(k, k) += 0.05;
    const auto& fixed = obj.fixed_dofs();
    for (size_t i = 0; i < dofs.size(); ++i)
      for (size_t j = 0; j < dofs.size(); ++j)
        if (fixed[dofs[i]] || fixed[dofs[j]]) ref(i, j) = (i == j) ? 1.0 : 0.0;
    CHECK((ref - local).norm() <= 1e-12 * ref.norm());
  }
}

TEST_CASE("DOT with one subdomain is L-BFGS-H iteration by iteration") {
  SpringNet net(10, 8);
  auto obj = make_problem(net);
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-8;

  Vector x_h = net.rest_positions;
  LaggedHessianInverse<decltype(obj)> lagged;
  const SolverSummary s_h = solve_lbfgs(obj, x_h, lagged, options);

  Vector x_d = net.rest_positions;
  auto dot = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{1});
  const SolverSummary s_d = solve_lbfgs(obj, x_d, dot, options, "DOT");
  REQUIRE(s_h.converged());
  REQUIRE(s_d.iterations == s_h.iterations);
  for (size_t k = 0; k < s_h.records.size(); ++k) {
    CHECK(s_d.records[k].energy == s_h.records[k].energy);
    CHECK(s_d.records[k].step == s_h.records[k].step);
  }
  CHECK((x_d - x_h).norm() == 0.0);
}

TEST_CASE("DOT converges to the PN minimum and is deterministic") {
  SpringNet net(14, 10);
  auto obj = make_problem(net);
  Vector x_pn = net.rest_positions;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-10;
  REQUIRE(solve_projected_newton(obj, x_pn, pn).converged());

  for (MergeWeighting merge : {MergeWeighting::kAverage, MergeWeighting::kSymmetric}) {
    CAPTURE(static_cast<int>(merge));
    LbfgsOptions options = dot_default_options();
    options.stopping.gradient_tolerance = 1e-9;
    DecomposedInverseOptions dopt;
    dopt.merge = merge;
    Vector x1 = net.rest_positions, x2 = net.rest_positions;
    auto op1 = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4}, dopt);
    auto op2 = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4}, dopt);
    const SolverSummary s1 = solve_lbfgs(obj, x1, op1, options, "DOT");
    const SolverSummary s2 = solve_lbfgs(obj, x2, op2, options, "DOT");
    INFO(s1.brief_report());
    CHECK(s1.converged());
    CHECK(s1.factorizations == 1);
    CHECK(s1.iterations == s2.iterations);
    CHECK((x1 - x2).norm() == 0.0);
    CHECK((x1 - x_pn).cwiseAbs().maxCoeff() < 1e-6);
  }
  // Block Jacobi (L-BFGS-JH) reaches it too.
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-9;
  Vector x = net.rest_positions;
  auto jh = make_block_jacobi_operator(obj, net.springs, MetisPartitioner(), PartCount{4});
  CHECK(jh.decomposition().num_interface_nodes() == 0);
  const SolverSummary s = solve_lbfgs(obj, x, jh, options, "L-BFGS-JH");
  CHECK(s.converged());
  CHECK((x - x_pn).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("a grown overlap widens the subdomains and keeps a partition of unity") {
  SpringNet net(16, 12);
  const ElementIncidence inc = incidence_of(net.springs, net.num_nodes());
  const auto parts = MetisPartitioner().partition_elements(inc, 4);
  const Decomposition minimal = Decomposition::overlapping(inc, parts, 4, 2);
  // Minimal overlap: the weights are 1/multiplicity.
  for (const Subdomain& sd : minimal.subdomains)
    for (size_t k = 0; k < sd.nodes.size(); ++k) CHECK(sd.weights[k] == 1.0 / minimal.multiplicity[sd.nodes[k]]);
  Index previous_interface = minimal.num_interface_nodes();
  for (int layers : {1, 2, 4}) {
    CAPTURE(layers);
    Decomposition grown = minimal;
    grown.grow_overlap(inc, layers);
    CHECK(grown.num_interface_nodes() > previous_interface);
    previous_interface = grown.num_interface_nodes();
    std::vector<double> sum(net.num_nodes(), 0.0);
    for (Index s = 0; s < 4; ++s) {
      const Subdomain& sd = grown.subdomains[s];
      CHECK(sd.elements == minimal.subdomains[s].elements);
      CHECK(std::is_sorted(sd.nodes.begin(), sd.nodes.end()));
      CHECK(std::includes(sd.nodes.begin(), sd.nodes.end(), minimal.subdomains[s].nodes.begin(),
                          minimal.subdomains[s].nodes.end()));
      REQUIRE(sd.dofs.size() == 2 * sd.nodes.size());
      for (size_t k = 0; k < sd.nodes.size(); ++k) {
        CHECK(sd.weights[k] > 0.0);
        sum[sd.nodes[k]] += sd.weights[k];
      }
    }
    for (double w : sum) CHECK(w == doctest::Approx(1.0).epsilon(1e-14));
    // A node that only one subdomain holds keeps weight 1.
    for (const Subdomain& sd : grown.subdomains)
      for (size_t k = 0; k < sd.nodes.size(); ++k)
        if (grown.multiplicity[sd.nodes[k]] == 1) CHECK(sd.weights[k] == 1.0);
  }
  // Enough layers reach every node from every subdomain.
  Decomposition everything = minimal;
  everything.grow_overlap(inc, 100);
  for (const Subdomain& sd : everything.subdomains) CHECK(static_cast<Index>(sd.nodes.size()) == net.num_nodes());
  Decomposition bad = minimal;
  CHECK_THROWS_AS(bad.grow_overlap(inc, -1), std::invalid_argument);
}

TEST_CASE("with subdomains covering the whole mesh, the averaged merge is the exact inverse") {
  SpringNet net(9, 7);
  auto obj = make_problem(net);
  const ElementIncidence inc = incidence_of(net.springs, net.num_nodes());
  Decomposition d = Decomposition::overlapping(inc, MetisPartitioner().partition_elements(inc, 3), 3, 2);
  d.grow_overlap(inc, 100);
  DecomposedInverseOptions dopt;
  dopt.merge = MergeWeighting::kAverage;
  DecomposedInverse<decltype(obj)> op(obj, d, dopt);
  Vector x = net.rest_positions * 1.05;
  PhaseTimes t;
  REQUIRE(op.refresh(obj, x, t) == LinearSolverStatus::kSuccess);
  Vector q = Vector::LinSpaced(obj.num_dofs(), -1.0, 2.0);
  for (Index i = 0; i < obj.num_dofs(); ++i)
    if (obj.fixed_dofs()[i]) q[i] = 0.0;
  Vector r, Hr;
  op.apply(q, r, t);
  symmetric_lower_multiply(op.lagged_hessian(), r, Hr);  // Σᵢ χᵢ H⁻¹ q = H⁻¹ q
  CHECK((Hr - q).norm() <= 1e-10 * q.norm());
}

namespace {
/// Spring net pulled by a weak spring to a far target: nearly static (the pull is 10⁻⁴ of the
/// springs), so nothing but the decomposition's coupling carries the load across subdomains.
auto make_static_problem(const SpringNet& net) {
  ElementObjective obj(net.num_nodes(), net.pull(1e-3, 20.0, -60.0), net.springs);
  obj.set_fixed_dofs(net.top_row_fixed());
  return obj;
}
Eigen::MatrixXd translations(Index num_nodes) {
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(2 * num_nodes, 2);
  for (Index v = 0; v < num_nodes; ++v) B(2 * v, 0) = B(2 * v + 1, 1) = 1.0;
  return B;
}
}  // namespace

TEST_CASE("DOT's coarse level: symmetric positive definite, zero on fixed DOFs, fewer iterations on a static problem") {
  SpringNet net(24, 16);
  auto obj = make_static_problem(net);
  Vector x_pn = net.rest_positions;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-9;
  REQUIRE(solve_projected_newton(obj, x_pn, pn).converged());

  DecomposedInverseOptions one_level;
  one_level.merge = MergeWeighting::kSymmetric;
  DecomposedInverseOptions two_level = one_level;
  two_level.coarse_basis = translations(net.num_nodes());

  // The operator itself.
  {
    auto op = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{8}, two_level);
    PhaseTimes t;
    REQUIRE(op.refresh(obj, net.rest_positions, t) == LinearSolverStatus::kSuccess);
    CHECK(op.stats().coarse_dimension == 16);
    // The whole operator on the free DOFs, from unit vectors: symmetric, its smallest eigenvalue
    // positive, nothing on fixed DOFs.
    const test_support::DenseOperator dense = test_support::dense_operator(op, obj.fixed_dofs());
    const Eigen::VectorXd lambda = dense.eigenvalues();
    MESSAGE("two-level DOT operator, 8 subdomains: eigenvalues in [" << lambda[0] << ", " << lambda[lambda.size() - 1]
                                                                     << "], asymmetry " << dense.asymmetry());
    CHECK(dense.asymmetry() <= 1e-10);
    CHECK(lambda[0] > 1e-10 * lambda[lambda.size() - 1]);
    CHECK(dense.max_fixed_output == 0.0);
  }

  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-7;
  options.stopping.max_iterations = 5000;
  int iterations[2] = {0, 0};
  for (int level = 0; level < 2; ++level) {
    CAPTURE(level);
    Vector x = net.rest_positions, x_again = net.rest_positions;
    auto op = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{8}, level ? two_level : one_level);
    auto op_again = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{8}, level ? two_level : one_level);
    const SolverSummary s = solve_lbfgs(obj, x, op, options, "DOT");
    const SolverSummary s_again = solve_lbfgs(obj, x_again, op_again, options, "DOT");
    INFO(s.brief_report());
    REQUIRE(s.converged());
    CHECK((x - x_again).norm() == 0.0);
    CHECK((x - x_pn).cwiseAbs().maxCoeff() < 1e-5);
    iterations[level] = s.iterations;
  }
  MESSAGE("static spring net, 8 subdomains: one level ", iterations[0], " iterations, two levels ", iterations[1]);
  CHECK(3 * iterations[1] < 2 * iterations[0]);

  DecomposedInverseOptions wrong = one_level;
  wrong.coarse_basis = Eigen::MatrixXd::Ones(3, 1);
  CHECK_THROWS_AS(make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{8}, wrong), std::invalid_argument);
}

TEST_CASE("DOT's coarse level on a basis that vanishes on every free DOF is empty, and the operator is the one-level one") {
  SpringNet net(12, 8);
  auto obj = make_static_problem(net);
  DecomposedInverseOptions one_level;
  one_level.merge = MergeWeighting::kSymmetric;
  DecomposedInverseOptions two_level = one_level;
  // Translations restricted to the fixed top row: every coarse column is zero on the free DOFs.
  two_level.coarse_basis = translations(net.num_nodes());
  const std::vector<std::uint8_t>& fixed = obj.fixed_dofs();
  for (Eigen::Index i = 0; i < two_level.coarse_basis.rows(); ++i)
    if (!fixed[static_cast<size_t>(i)]) two_level.coarse_basis.row(i).setZero();
  REQUIRE(two_level.coarse_basis.norm() > 0.0);
  auto op = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4}, two_level);
  auto reference = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4}, one_level);
  PhaseTimes t;
  REQUIRE(op.refresh(obj, net.rest_positions, t) == LinearSolverStatus::kSuccess);
  REQUIRE(reference.refresh(obj, net.rest_positions, t) == LinearSolverStatus::kSuccess);
  CHECK(op.stats().coarse_dimension == 0);
  Vector q(obj.num_dofs());
  for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = std::sin(0.37 * static_cast<double>(i) + 0.1);
  Vector r, r_reference;
  op.apply(q, r, t);
  reference.apply(q, r_reference, t);
  REQUIRE(r.allFinite());
  CHECK((r - r_reference).norm() == 0.0);
}

#include "dd_opt/solvers/registry.hpp"

TEST_CASE("the method registry builds every generic method, and they agree") {
  SpringNet net(10, 8);
  auto obj = make_problem(net);
  using P = decltype(obj);
  auto registry = MethodRegistry<P>::with_defaults();
  MethodContext<P> context;
  context.objective = &obj;
  context.options.stopping.gradient_tolerance = 1e-9;
  context.incidence = incidence_of(net.springs, net.num_nodes());
  context.parts = PartCount{3};
  Vector g;
  SparseMatrix H;
  obj.value_gradient_hessian(net.rest_positions, g, H);
  context.constant_matrix = H;
  Vector reference;
  for (const std::string& name : registry.names()) {
    CAPTURE(name);
    MethodContext<P> c = context;  // each method from its own defaults (dot's: dot_default_options())
    c.options = registry.default_options(name);
    c.options.stopping = context.options.stopping;
    if (registry.uses(name, "bcqn")) c.bcqn.blend_scale = 1.0;  // any positive scale: a spring net has no rest measure
    auto method = registry.create(name, c);
    CHECK(method->name() == name);
    Vector x = net.rest_positions;
    const SolverSummary s = method->solve(x);
    INFO(s.brief_report());
    CHECK(s.converged());
    if (reference.size() == 0) reference = x;
    CHECK((x - reference).cwiseAbs().maxCoeff() < 1e-6);
  }
  CHECK_THROWS_WITH_AS(registry.create("newton", context), doctest::Contains("unknown method \"newton\""),
                       std::invalid_argument);
  context.incidence.reset();
  CHECK_THROWS_WITH_AS(registry.create("dot", context), doctest::Contains("connectivity"), std::invalid_argument);
}

TEST_CASE("the registry's dot, run on a view of the objective, takes the iterates of DOT compiled for it, with and without a coarse level") {
  SpringNet net(24, 16);
  auto obj = make_static_problem(net);
  using P = decltype(obj);
  const auto registry = MethodRegistry<P>::with_defaults();
  for (int level = 0; level < 2; ++level) {
    CAPTURE(level);
    DecomposedInverseOptions dopt;
    dopt.merge = MergeWeighting::kSymmetric;
    if (level) dopt.coarse_basis = translations(net.num_nodes());
    LbfgsOptions options = dot_default_options();
    options.stopping.gradient_tolerance = 1e-7;
    options.stopping.max_iterations = 5000;
    Vector x = net.rest_positions;
    auto op = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{8}, dopt);
    const SolverSummary direct = solve_lbfgs(obj, x, op, options, "dot");

    MethodContext<P> c;
    c.objective = &obj;
    c.options = options;
    c.incidence = incidence_of(net.springs, net.num_nodes());
    c.parts = PartCount{8};
    c.merge = dopt.merge;
    c.coarse_basis = dopt.coarse_basis;
    Vector y = net.rest_positions;
    const SolverSummary viewed = registry.create("dot", c)->solve(y);
    INFO(viewed.brief_report());
    REQUIRE(direct.converged());
    REQUIRE(viewed.records.size() == direct.records.size());
    for (size_t k = 0; k < direct.records.size(); ++k) {
      CHECK(viewed.records[k].energy == direct.records[k].energy);
      CHECK(viewed.records[k].step == direct.records[k].step);
    }
    CHECK((y - x).norm() == 0.0);
  }
}

TEST_CASE("a solve's summary reports the entries of the factors its directions back-solve with") {
  SpringNet net(14, 10);
  auto obj = make_problem(net);
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-9;

  // DOT: the four subdomain factors together; with one subdomain, L-BFGS-H's factor exactly.
  auto dot4 = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4});
  auto dot1 = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{1});
  LaggedHessianInverse<decltype(obj)> lagged;
  CHECK(dot4.factor_entries() == 0);  // nothing factorized yet
  Vector x = net.rest_positions;
  const SolverSummary s4 = solve_lbfgs(obj, x, dot4, options, "DOT");
  x = net.rest_positions;
  const SolverSummary s1 = solve_lbfgs(obj, x, dot1, options, "DOT");
  x = net.rest_positions;
  const SolverSummary sh = solve_lbfgs(obj, x, lagged, options);
  REQUIRE(s4.converged());
  CHECK(s4.factor_entries == dot4.factor_entries());
  CHECK(s4.factor_entries > 0);
  CHECK(s1.factor_entries == sh.factor_entries);
  // Each subdomain factor holds at least its matrix's lower triangle.
  long long lower_entries = 0;
  for (Index k = 0; k < dot4.subdomain_matrices().num_subdomains(); ++k)
    lower_entries += dot4.subdomain_matrices().matrix(k).nonZeros();
  CHECK(s4.factor_entries >= lower_entries);
  // PN reports its factor; plain L-BFGS none.
  x = net.rest_positions;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-9;
  CHECK(solve_projected_newton(obj, x, pn).factor_entries == sh.factor_entries);
  x = net.rest_positions;
  ScaledIdentityInverse identity;
  CHECK(solve_lbfgs(obj, x, identity, options).factor_entries == 0);
}

TEST_CASE("DOT takes the same steps whether its line search evaluates the first trial with the gradient or not") {
  SpringNet net(14, 10);
  auto obj = make_problem(net);
  LbfgsOptions with = dot_default_options();
  with.stopping.gradient_tolerance = 1e-9;
  REQUIRE(with.line_search.gradient_with_first_trial);
  LbfgsOptions without = with;
  without.line_search.gradient_with_first_trial = false;
  Vector x1 = net.rest_positions, x2 = net.rest_positions;
  auto op1 = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4});
  auto op2 = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4});
  obj.reset_counts();
  const SolverSummary s1 = solve_lbfgs(obj, x1, op1, with, "DOT");
  const EvaluationCounts c1 = obj.counts();
  obj.reset_counts();
  const SolverSummary s2 = solve_lbfgs(obj, x2, op2, without, "DOT");
  const EvaluationCounts c2 = obj.counts();
  REQUIRE(s1.converged());
  REQUIRE(s1.iterations == s2.iterations);
  for (int k = 0; k <= s1.iterations; ++k) {
    CHECK(s1.records[k].energy == s2.records[k].energy);
    CHECK(s1.records[k].gradient_norm == s2.records[k].gradient_norm);
  }
  CHECK((x1 - x2).norm() == 0.0);
  // Every first trial comes with its gradient: the energy-only evaluations are the later trials',
  // and a search whose first trial was rejected still evaluates its accepted point's gradient.
  int first_rejected = 0;
  for (int k = 1; k <= s1.iterations; ++k) first_rejected += s1.records[k].line_search_evaluations > 1;
  CHECK(c1.values == c2.values - s1.iterations);
  CHECK(c1.gradients == c2.gradients + first_rejected);
}
