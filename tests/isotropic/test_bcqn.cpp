// BCQN (solvers/bcqn.hpp) on a barrier distortion energy: the cure's projection, convergence to
// projected Newton's minimum with no inverted iterate and a decreasing energy, its ablations
// against the methods they reduce to (β ≡ 0: L-BFGS on the proxy; β ≡ 1: Sobolev gradient
// descent, AQP without momentum), and BCQN's blend scale. The registry's bcqn is tested in
// tests/core/test_baselines.cpp.

#include <doctest/doctest.h>

#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/isotropic/laplacian.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "dd_opt/solvers/aqp.hpp"
#include "dd_opt/solvers/bcqn.hpp"
#include "dd_opt/solvers/projected_newton.hpp"
#include "isotropic_test_support.hpp"

#include <cmath>
#include <vector>

using namespace dd_opt;
using isotropic::SimplexEnergy;
using isotropic::SymmetricDirichlet;

namespace {

using Energy = SimplexEnergy<SymmetricDirichlet, 2>;
using Plate = ElementObjective<Energy>;

/// A 1 × 0.5 plate of nx × ny squares (two triangles each), its left column fixed and its right
/// column moved by `pull` along x and `lift` along y, starting from the rest shape with only the
/// right column moved (no triangle inverted).
struct PlateProblem {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  Index n = 0;
  std::vector<char> node_fixed;
  Vector start;

  /// `squeeze` < 1 moves the middle column of nodes left, so that the triangles on its left
  /// keep that fraction of their width.
  PlateProblem(int nx, int ny, double pull, double lift, double squeeze = 1.0) {
    n = (nx + 1) * (ny + 1);
    V.resize(n, 2);
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) V.row(j * (nx + 1) + i) << double(i) / nx, 0.5 * j / ny;
    T.resize(2 * nx * ny, 3);
    int t = 0;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
        T.row(t++) << a, b, c;
        T.row(t++) << a, c, d;
      }
    node_fixed.assign(static_cast<std::size_t>(n), 0);
    start.resize(2 * n);
    for (Index v = 0; v < n; ++v) {
      start.segment<2>(2 * v) = V.row(v).transpose();
      const int i = v % (nx + 1);
      if (i == 0 || i == nx) node_fixed[v] = 1;
      if (i == nx) start.segment<2>(2 * v) += Eigen::Vector2d(pull, lift);
      if (i == nx / 2) start[2 * v] -= (1.0 - squeeze) / nx;
    }
  }

  Plate objective() const {
    Plate p(n, Energy(V, T, SymmetricDirichlet{}));
    std::vector<std::uint8_t> mask(static_cast<std::size_t>(2 * n), 0);
    for (Index v = 0; v < n; ++v) mask[2 * v] = mask[2 * v + 1] = node_fixed[v];
    p.set_fixed_dofs(mask);
    return p;
  }

  /// SD's proxy 8·L (L = Σ Aₑ GₑGₑᵀ), identity rows at fixed nodes.
  SparseMatrix proxy(const Plate& p) const {
    SparseMatrix L = isotropic::rest_laplacian(p.term<0>(), n, &node_fixed);
    L *= 8.0;
    return L;
  }

  double area(const Plate& p) const {
    double a = 0.0;
    for (Index e = 0; e < p.term<0>().num_elements(); ++e) a += p.term<0>().rest_volume(e);
    return a;
  }

  Index inverted(const Vector& x) const {
    Index count = 0;
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
      const Eigen::Vector2d a = x.segment<2>(2 * T(t, 0)), b = x.segment<2>(2 * T(t, 1)), c = x.segment<2>(2 * T(t, 2));
      const Eigen::Vector2d u = b - a, w = c - a;
      if (!(u.x() * w.y() - u.y() * w.x() > 0.0)) ++count;
    }
    return count;
  }
};

BcqnOptions bcqn_options(const PlateProblem& problem, const Plate& objective, double tolerance) {
  BcqnOptions o;
  static_cast<LbfgsOptions&>(o) = bcqn_default_options(2);
  o.stopping.gradient_tolerance = tolerance;
  o.stopping.max_iterations = 5000;
  o.bcqn.blend_scale = bcqn_blend_scale(problem.proxy(objective), 4.0, problem.area(objective), 2);
  return o;
}

}  // namespace

TEST_CASE("BCQN's cure projects a direction that inverts a triangle onto the linearized det F >= 0") {
  // One square of two triangles, its left column fixed.
  PlateProblem free_right(1, 1, 0.0, 0.0);
  free_right.node_fixed.assign(4, 0);
  free_right.node_fixed[0] = free_right.node_fixed[2] = 1;
  const Plate plate = free_right.objective();
  Vector p = Vector::Zero(8);
  p[2 * 1] = p[2 * 3] = -3.0;  // the right column moves past the left one
  const Vector& x = free_right.start;
  DomainConstraints c;
  plate.domain_constraints(x, c);
  REQUIRE(c.values.size() == 2);
  const Vector linearized = c.values + c.jacobian_transpose.transpose() * p;
  REQUIRE(linearized.maxCoeff() < 0.0);
  const Vector g = -p;  // p is a descent direction for this gradient
  Vector cured = p;
  BcqnSettings settings;
  settings.cure_sweeps = 200;
  settings.cure_tolerance = 1e-12;
  settings.cure_stall = 0.0;
  const CureResult r = cure_direction(c, g, cured, settings);
  CHECK(r.changed);
  CHECK(r.sweeps > 0);
  const Vector after = c.values + c.jacobian_transpose.transpose() * cured;
  CHECK(after.minCoeff() > -1e-8);
  // The change is a non-negative combination of the constraints' gradients and moves only free DOFs.
  const Eigen::MatrixXd C = Eigen::MatrixXd(c.jacobian_transpose);
  const Eigen::VectorXd lambda = C.colPivHouseholderQr().solve(cured - p);
  CHECK((C * lambda - (cured - p)).norm() < 1e-10);
  CHECK(lambda.minCoeff() >= -1e-10);
  CHECK(cured[0] == 0.0);
  CHECK(cured[4] == 0.0);

  // A direction that keeps every linearized constraint positive is left as it is.
  Vector gentle = 0.01 * p;
  const Vector gentle_before = gentle;
  CHECK_FALSE(cure_direction(c, -gentle, gentle, settings).changed);
  CHECK(gentle == gentle_before);
}

TEST_CASE("BCQN reaches projected Newton's minimum with no inverted iterate and a decreasing energy") {
  PlateProblem problem(12, 6, 0.6, 0.35);
  const Plate objective = problem.objective();
  Vector x_pn = problem.start;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-9;
  REQUIRE(solve_projected_newton(objective, x_pn, pn).converged());

  BcqnOptions o = bcqn_options(problem, objective, 1e-9);
  Index worst = 0;
  o.callback = [&](const IterationRecord&, const Vector& x) {
    worst = std::max(worst, problem.inverted(x));
    return CallbackResult::kContinue;
  };
  FixedMatrixInverse proxy(problem.proxy(objective), 2);
  Vector x = problem.start;
  const SolverSummary s = solve_bcqn(objective, x, proxy, o);
  INFO(s.brief_report());
  CHECK(s.converged());
  CHECK(s.factorizations == 1);
  CHECK(worst == 0);
  for (std::size_t k = 1; k < s.records.size(); ++k)  // up to the line search's rounding-noise band
    CHECK(s.records[k].energy <= s.records[k - 1].energy * (1.0 + 1e-12));
  CHECK((x - x_pn).cwiseAbs().maxCoeff() < 1e-6);
  REQUIRE(s.options.get<std::string>("bcqn.blend") != nullptr);
  CHECK(*s.options.get<std::string>("bcqn.blend") == "adaptive");
}

TEST_CASE("BCQN with beta = 0 and no cure is L-BFGS on the proxy, record for record") {
  PlateProblem problem(10, 5, 0.4, 0.2);
  const Plate objective = problem.objective();
  BcqnOptions o = bcqn_options(problem, objective, 1e-8);
  o.bcqn.blend = BcqnBlend::kLbfgs;
  o.bcqn.cure = false;
  FixedMatrixInverse proxy(problem.proxy(objective), 2), proxy2(problem.proxy(objective), 2);
  Vector x = problem.start, x_l = problem.start;
  const SolverSummary s = solve_bcqn(objective, x, proxy, o);
  const SolverSummary l = solve_lbfgs(objective, x_l, proxy2, static_cast<const LbfgsOptions&>(o));
  CHECK(s.converged());
  REQUIRE(s.records.size() == l.records.size());
  for (std::size_t k = 0; k < s.records.size(); ++k) CHECK(s.records[k].energy == l.records[k].energy);
  CHECK((x - x_l).norm() == 0.0);
}

TEST_CASE("BCQN with beta = 1 and no cure is Sobolev gradient descent (AQP without momentum), record for record") {
  PlateProblem problem(10, 5, 0.4, 0.2);
  const Plate objective = problem.objective();
  BcqnOptions o = bcqn_options(problem, objective, 1e-6);
  o.bcqn.blend = BcqnBlend::kSobolev;
  o.bcqn.cure = false;
  FixedMatrixInverse proxy(problem.proxy(objective), 2), proxy2(problem.proxy(objective), 2);
  Vector x = problem.start, x_gd = problem.start;
  const SolverSummary s = solve_bcqn(objective, x, proxy, o);
  AqpOptions gd;
  static_cast<SolverOptions&>(gd) = o;
  gd.condition_estimate = 1.0;  // θ = 0
  const SolverSummary a = solve_aqp(objective, x_gd, proxy2, gd);
  INFO(s.brief_report());
  CHECK(s.converged());
  // The recursion over pairs (s, Ls) applies L⁻¹ exactly up to rounding, so the iterates agree to
  // rounding, not bitwise.
  REQUIRE(s.records.size() == a.records.size());
  for (std::size_t k = 0; k < s.records.size(); ++k)
    CHECK(s.records[k].energy == doctest::Approx(a.records[k].energy).epsilon(1e-10));
  CHECK((x - x_gd).cwiseAbs().maxCoeff() < 1e-8);
}

namespace {
/// BCQN's records on `problem` with and without the cure.
std::pair<SolverSummary, SolverSummary> with_and_without_cure(const PlateProblem& problem, Vector& x, Vector& x_raw) {
  const Plate objective = problem.objective();
  BcqnOptions o = bcqn_options(problem, objective, 1e-8);
  FixedMatrixInverse proxy(problem.proxy(objective), 2), proxy2(problem.proxy(objective), 2);
  x = problem.start;
  x_raw = problem.start;
  SolverSummary cured = solve_bcqn(objective, x, proxy, o);
  o.bcqn.cure = false;
  SolverSummary raw = solve_bcqn(objective, x_raw, proxy2, o);
  return {std::move(cured), std::move(raw)};
}
}  // namespace

TEST_CASE("BCQN's cure changes the iterates where directions would invert elements, and not where none would") {
  {
    // Pulled gently from rest: no direction comes near inverting a triangle.
    Vector x, x_raw;
    const auto [cured, raw] = with_and_without_cure(PlateProblem(12, 6, 0.3, 0.1), x, x_raw);
    REQUIRE(cured.records.size() == raw.records.size());
    for (std::size_t k = 0; k < cured.records.size(); ++k) CHECK(cured.records[k].energy == raw.records[k].energy);
  }
  // A column of triangles squeezed to 1 % of its width: the barrier pushes it open so hard that
  // the first directions fold the triangles on the other side.
  Vector x, x_raw;
  const auto [cured, raw] = with_and_without_cure(PlateProblem(12, 6, 0.3, 0.1, 0.01), x, x_raw);
  INFO(cured.brief_report());
  INFO(raw.brief_report());
  CHECK(cured.converged());
  CHECK(raw.converged());
  REQUIRE(cured.records.size() > 1);
  REQUIRE(raw.records.size() > 1);
  bool differ = cured.records.size() != raw.records.size();
  for (std::size_t k = 0; !differ && k < cured.records.size(); ++k) differ = cured.records[k].energy != raw.records[k].energy;
  CHECK(differ);
  CHECK((x - x_raw).cwiseAbs().maxCoeff() < 1e-5);  // the same minimum either way
  MESSAGE("plate 12x6, a column squeezed to 1 %: BCQN " << cured.iterations << " iterations, without the cure "
                                                    << raw.iterations);
}

TEST_CASE("bcqn_blend_scale is BCQN's lambda_max(L) / V for a proxy that is a multiple of L = 2 sum A G G^T") {
  PlateProblem problem(6, 3, 0.0, 0.0);
  const Plate objective = problem.objective();
  SparseMatrix twice_l = isotropic::rest_laplacian(objective.term<0>(), problem.n, &problem.node_fixed, 2.0);
  twice_l *= 2.0;
  const double dense_max =
      dd_opt::symmetric_eigen(Eigen::MatrixXd(symmetric_from_lower(twice_l)), false).values.maxCoeff();
  const double area = problem.area(objective);
  CHECK(bcqn_blend_scale(twice_l, 1.0, area, 2) == doctest::Approx(dense_max / area).epsilon(1e-6));
  // For 8 · Σ A G Gᵀ = 4 · (2L), SD's proxy, the same β: scale · yᵀ(4 · 2L s) = λ_max(2L) yᵀ(2L s) / V.
  SparseMatrix proxy = 4.0 * twice_l;
  CHECK(4.0 * bcqn_blend_scale(proxy, 4.0, area, 2) == doctest::Approx(dense_max / area).epsilon(1e-6));
  CHECK(bcqn_blend_scale(twice_l, 1.0, area, 3) == doctest::Approx(dense_max / std::pow(area, 4.0 / 3.0)).epsilon(1e-6));
  CHECK_THROWS_AS(bcqn_blend_scale(twice_l, 1.0, area, 4), std::invalid_argument);
  CHECK_THROWS_AS(bcqn_blend_scale(twice_l, 0.0, area, 2), std::invalid_argument);
  CHECK_THROWS_AS(bcqn_blend_scale(SparseMatrix(3, 3), 1.0, area, 2), std::invalid_argument);
}
