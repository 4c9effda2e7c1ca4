#include <doctest/doctest.h>

#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/energy/nodal_quadratic.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "spring_net.hpp"

#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace dd_opt;
using test_support::Springs;


TEST_CASE("assembly matches a dense reference, with the same bits for 1 and 2 threads") {
  const int n = 6;
  Springs s;
  for (int i = 0; i + 1 < n; ++i) { s.edges.push_back({i, i + 1}); s.rest.push_back(1.0); }
  s.edges.push_back({0, 3}); s.rest.push_back(2.5);
  Vector x(2 * n);
  for (int i = 0; i < n; ++i) { x[2 * i] = 1.1 * i; x[2 * i + 1] = 0.1 * i * i; }
  NodalQuadratic<2> inertia(std::vector<double>(n, 0.5), Vector::Zero(2 * n));
  ElementObjective obj(n, inertia, s);
  obj.set_weight(1, 3.0);
  Vector g;
  SparseMatrix H;
  double f = 0.0;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    f = obj.value_gradient_hessian(x, g, H);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    Vector g2;
    SparseMatrix H2;
    const double f2 = obj.value_gradient_hessian(x, g2, H2);
    CHECK(f2 == f);
    CHECK((g2.array() == g.array()).all());
    REQUIRE(H2.nonZeros() == H.nonZeros());
    CHECK((Eigen::Map<const Vector>(H2.valuePtr(), H2.nonZeros()).array() ==
           Eigen::Map<const Vector>(H.valuePtr(), H.nonZeros()).array()).all());
  }
  CHECK(f == doctest::Approx(obj.value(x)));
  CHECK(check_objective_gradient(obj, x).ok());
  // Dense reference
  Eigen::MatrixXd Hd = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  for (int i = 0; i < 2 * n; ++i) Hd(i, i) += 0.5;
  for (Index e = 0; e < s.num_elements(); ++e) {
    LocalMatrix<2, 2> He;
    LocalVector<2, 2> ge;
    s.eval(e, gather_element(s, e, x), &ge, &He);
    auto nd = s.edges[e];
    for (int a = 0; a < 2; ++a) for (int b = 0; b < 2; ++b)
      Hd.block<2, 2>(2 * nd[a], 2 * nd[b]) += 3.0 * He.block<2, 2>(2 * a, 2 * b);
  }
  Eigen::MatrixXd Hfull = Eigen::MatrixXd(symmetric_from_lower(H));
  CHECK((Hfull - Hd).norm() < 1e-12);
  // Fixed DOFs.
  std::vector<std::uint8_t> mask(2 * n, 0);
  mask[0] = mask[1] = 1;
  obj.set_fixed_dofs(mask);
  obj.value_gradient_hessian(x, g, H);
  Hfull = Eigen::MatrixXd(symmetric_from_lower(H));
  CHECK(g[0] == 0.0);
  CHECK(Hfull(0, 0) == 1.0);
  CHECK(Hfull.row(0).cwiseAbs().sum() == 1.0);
  CHECK(check_energy_derivatives(s, x).ok());
}

#include "dd_opt/line_search/backtracking.hpp"

TEST_CASE("assembly gives the same bits for 1 and 2 threads, and per-node terms pass the FD check") {
  test_support::SpringNet net(30, 25);
  ElementObjective obj(net.num_nodes(), net.pull(0.1, 0.2, -0.5), net.springs);
  Vector x = net.rest_positions;
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.05 * std::sin(0.7 * double(i));
  auto evaluate = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    Vector g;
    SparseMatrix H;
    const double f = obj.value_gradient_hessian(x, g, H);
    return std::make_tuple(f, obj.value(x), g, Vector(Eigen::Map<const Vector>(H.valuePtr(), H.nonZeros())));
  };
  const auto [f1, v1, g1, h1] = evaluate(1);
  const auto [f2, v2, g2, h2] = evaluate(2);
  CHECK(f1 == f2);
  CHECK(v1 == v2);
  CHECK((g1.array() == g2.array()).all());
  CHECK((h1.array() == h2.array()).all());
  CHECK(check_energy_derivatives(obj.term<0>(), x).ok());
}

namespace {
// ½‖x‖² restricted to x₀ < 1: the step bound is what keeps the line search feasible.
struct BoundedQuadratic {
  Index num_dofs() const { return 2; }
  double value(const Vector& x) const { return x[0] < 1.0 ? 0.5 * (x - Vector::Constant(2, 3.0)).squaredNorm() : INFINITY; }
  double value_gradient(const Vector& x, Vector& g) const {
    g = x - Vector::Constant(2, 3.0);
    return value(x);
  }
  double max_feasible_step(const Vector& x, const Vector& dx) const {
    return dx[0] > 0.0 ? (1.0 - x[0]) / dx[0] : INFINITY;
  }
};
}  // namespace

TEST_CASE("the line search clamps to the feasible step and reports why it fails") {
  BoundedQuadratic q;
  Vector x = Vector::Zero(2), g, x_new;
  const double f0 = q.value_gradient(x, g);
  LineSearchOptions options;
  const Vector p = -g;  // towards (3, 3): leaves the domain at α = 1/3
  LineSearchResult r = backtracking_line_search(q, x, f0, g, p, 1.0, options, x_new);
  REQUIRE(r.ok());
  CHECK(r.max_feasible_step == doctest::Approx(1.0 / 3.0));
  CHECK(r.step == doctest::Approx(0.9 / 3.0));
  CHECK(x_new[0] < 1.0);
  CHECK(r.evaluations == 1);
  r = backtracking_line_search(q, x, f0, g, Vector(-p), 1.0, options, x_new);
  CHECK(r.status == LineSearchStatus::kNotDescent);
  CHECK(r.message.find("descent") != std::string::npos);
  CHECK(x_new == x);
  options.max_evaluations = 2;
  options.armijo = 0.99;
  // Along 1000·p the first trial is clamped to 0.9 of the feasible step (x = (0.9, 0.9)), whose
  // decrease 4.59 is short of Armijo's 0.99·α·|gᵀp| = 5.35; the halved trial falls short too.
  r = backtracking_line_search(q, x, f0, g, Vector(1e3 * p), 1.0, options, x_new);
  CHECK(r.status == LineSearchStatus::kMaxEvaluations);
  CHECK_FALSE(r.ok());
  CHECK(r.evaluations == 2);
  CHECK(r.step == 0.0);
  CHECK(r.value == f0);
  CHECK(r.message.find("no acceptable step in 2") != std::string::npos);
  CHECK(x_new == x);
  LineSearchOptions bad;
  bad.shrink = 1.5;
  std::string why;
  CHECK_FALSE(bad.validate(&why));
  CHECK(why.find("shrink") != std::string::npos);
}

namespace {
/// BoundedQuadratic counting its evaluations of each kind.
struct CountingQuadratic : BoundedQuadratic {
  mutable int values = 0, gradients = 0;
  double value(const Vector& x) const {
    ++values;
    return BoundedQuadratic::value(x);
  }
  double value_gradient(const Vector& x, Vector& g) const {
    ++gradients;
    g = x - Vector::Constant(2, 3.0);
    return BoundedQuadratic::value(x);
  }
};
}  // namespace

TEST_CASE("a line search whose first trial is accepted evaluates the objective once, with the gradient there") {
  CountingQuadratic q;
  Vector x = Vector::Zero(2), g, x_new, g_new;
  const double f0 = q.value_gradient(x, g);
  const Vector p = -0.1 * g;  // a first trial well inside the domain, accepted
  LineSearchOptions options;
  q.gradients = 0;
  LineSearchResult r = backtracking_line_search(q, x, f0, g, p, 1.0, options, x_new, &g_new);
  REQUIRE(r.ok());
  CHECK(r.gradient_evaluated);
  CHECK(q.values == 0);
  CHECK(q.gradients == 1);
  CHECK(r.value == q.BoundedQuadratic::value(x_new));
  CHECK(g_new == x_new - Vector::Constant(2, 3.0));
  // Without a vector for it, or with the option off, the search evaluates energies only.
  q.gradients = 0;
  r = backtracking_line_search(q, x, f0, g, p, 1.0, options, x_new);
  CHECK_FALSE(r.gradient_evaluated);
  CHECK((q.values == 1 && q.gradients == 0));
  options.gradient_with_first_trial = false;
  q.values = 0;
  r = backtracking_line_search(q, x, f0, g, p, 1.0, options, x_new, &g_new);
  CHECK_FALSE(r.gradient_evaluated);
  CHECK((q.values == 1 && q.gradients == 0));
  // A rejected first trial (Armijo's 0.99 along a long step, as in the test above): the later
  // trials evaluate energies only, and no gradient of an accepted point is at hand.
  options.gradient_with_first_trial = true;
  options.armijo = 0.99;
  options.max_evaluations = 10;
  q.values = 0;
  q.gradients = 0;
  r = backtracking_line_search(q, x, f0, g, Vector(1e3 * p), 1.0, options, x_new, &g_new);
  REQUIRE(r.ok());  // accepted at a shorter step
  CHECK(r.evaluations > 1);
  CHECK(q.gradients == 1);
  CHECK(q.values == r.evaluations - 1);
  CHECK_FALSE(r.gradient_evaluated);
}

namespace {
/// One two-DOF element, f = ½ xᵀAx, with each derivative it reports optionally wrong: a checker
/// that passes it must fail it once a defect is switched on.
struct DefectiveQuadratic {
  static constexpr int kNodes = 1;
  static constexpr int kDofsPerNode = 2;
  using V = ElementVector<DefectiveQuadratic>;
  using M = ElementMatrix<DefectiveQuadratic>;
  M A = (M() << 2.0, 0.5, 0.5, 1.0).finished();
  double gradient_error = 0.0;  ///< added to the gradient's first entry
  double exact_error = 0.0;     ///< added to the exact Hessian's (0, 0) entry
  bool indefinite_projection = false;
  bool asymmetric_projection = false;
  bool nan_projection = false;

  Index num_elements() const { return 1; }
  std::array<Index, 1> element_nodes(Index) const { return {0}; }
  double eval(Index, const V& x, V* g, M* H) const {
    if (g) *g = A * x + V(gradient_error, 0.0);
    if (H) {
      *H = A;
      if (indefinite_projection) (*H)(1, 1) = -1.0;
      if (asymmetric_projection) (*H)(0, 1) += 0.1;
      if (nan_projection) (*H)(1, 0) = (*H)(0, 1) = std::numeric_limits<double>::quiet_NaN();
    }
    return 0.5 * x.dot(A * x);
  }
  void exact_hessian(Index, const V&, M& H) const { H = A + (M() << exact_error, 0, 0, 0).finished(); }
};
}  // namespace

TEST_CASE("check_element_derivatives fails a wrong gradient, a wrong exact Hessian and a non-PSD, asymmetric or non-finite projection") {
  const DefectiveQuadratic::V x(0.3, -0.7);
  DefectiveQuadratic energy;
  FiniteDifferenceReport r = check_element_derivatives(energy, 0, x);
  CHECK(r.ok());
  CHECK(r.hessian_checked);
  CHECK(r.min_projected_eigenvalue == doctest::Approx(1.5 - std::sqrt(0.5)));

  energy.gradient_error = 1e-3;
  r = check_element_derivatives(energy, 0, x);
  CHECK_FALSE(r.gradient_ok);
  CHECK(r.message.find("gradient differs") != std::string::npos);

  energy = DefectiveQuadratic{};
  energy.exact_error = 1e-3;
  r = check_element_derivatives(energy, 0, x);
  CHECK(r.gradient_ok);
  CHECK_FALSE(r.hessian_ok);
  CHECK(r.message.find("exact Hessian differs") != std::string::npos);

  energy = DefectiveQuadratic{};
  energy.indefinite_projection = true;
  r = check_element_derivatives(energy, 0, x);
  CHECK(r.hessian_ok);
  CHECK_FALSE(r.projected_hessian_ok);
  CHECK(r.min_projected_eigenvalue < 0.0);
  CHECK(r.message.find("has eigenvalue") != std::string::npos);

  energy = DefectiveQuadratic{};
  energy.asymmetric_projection = true;
  r = check_element_derivatives(energy, 0, x);
  CHECK_FALSE(r.projected_hessian_ok);
  CHECK(r.message.find("not symmetric") != std::string::npos);

  energy = DefectiveQuadratic{};
  energy.nan_projection = true;
  r = check_element_derivatives(energy, 0, x);
  CHECK_FALSE(r.projected_hessian_ok);
  CHECK(r.message.find("not finite") != std::string::npos);
}

TEST_CASE("symmetric_eigen: ascending values, orthonormal vectors that rebuild the matrix from its lower triangle, NaN for a non-finite entry, nothing for an empty matrix, an error for a non-square one") {
  Eigen::MatrixXd A(3, 3);
  A << 4.0, 99.0, 99.0,  // the upper triangle is not read
      1.0, 3.0, 99.0,    //
      0.5, -2.0, 1.0;
  const Eigen::MatrixXd sym = A.selfadjointView<Eigen::Lower>();
  const SymmetricEigen eig = symmetric_eigen(A);
  REQUIRE(eig.values.size() == 3);
  CHECK(eig.values[0] <= eig.values[1]);
  CHECK(eig.values[1] <= eig.values[2]);
  CHECK((eig.vectors.transpose() * eig.vectors - Eigen::MatrixXd::Identity(3, 3)).norm() < 1e-14);
  CHECK((eig.vectors * eig.values.asDiagonal() * eig.vectors.transpose() - sym).norm() < 1e-13 * sym.norm());
  CHECK(symmetric_eigen(A, false).values == eig.values);
  CHECK(symmetric_eigen(A, false).vectors.size() == 0);
  A(2, 1) = std::numeric_limits<double>::quiet_NaN();
  const SymmetricEigen bad = symmetric_eigen(A);
  CHECK(bad.values.size() == 3);
  CHECK(bad.values.array().isNaN().all());
  CHECK(bad.vectors.array().isNaN().all());
  CHECK(symmetric_eigen(Eigen::MatrixXd(0, 0)).values.size() == 0);
  CHECK_THROWS_AS(symmetric_eigen(Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
}
