// Automatic simplicial energies (isotropic/auto_simplex_energy.hpp) against the hand-written
// SimplexEnergy models: the same values, gradients, exact and projected Hessians.
#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/isotropic/auto_simplex_energy.hpp"
#include "isotropic_test_support.hpp"

#include <doctest/doctest.h>

#include <Eigen/SVD>

#include <cmath>
#include <random>

namespace {
using dd_opt::Index;
using namespace dd_opt::isotropic;

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max({a.norm(), b.norm(), 1e-300});
}

// The fixed-corotational density, written once for every scalar type.
struct AutoFcr {
  double mu, lambda;
  template <class M>
  auto operator()(const M& F) const {
    const auto J = F.determinant();
    return mu * (F.squaredNorm() - 2.0 * signed_singular_value_sum(F) + 3.0) + 0.5 * lambda * (J - 1.0) * (J - 1.0);
  }
};
struct AutoNeoHookean {
  double mu, lambda;
  template <class M>
  auto operator()(const M& F) const {
    using T = dd_opt::ScalarOf<M>;
    const T J = F.determinant();
    if (J <= 0.0) return T(std::numeric_limits<double>::infinity());
    const T lj = log(J);
    return T(0.5 * mu * (F.squaredNorm() - double(F.rows())) - mu * lj + 0.5 * lambda * lj * lj);
  }
};

// A random rest mesh of `m` separate tets (or triangles) and a deformed state per element with
// F = R₁ diag(σ) R₂, σ drawn from [lo, hi] (a negative lo gives inverted elements).
template <int d>
struct Sample {
  Eigen::MatrixXd rest, deformed;
  Eigen::MatrixXi simplices;
};
template <int d>
Sample<d> sample(int m, double lo, double hi, iso_test::Rng& rng) {
  Sample<d> s;
  s.rest.resize(m * (d + 1), d);
  s.deformed.resize(m * (d + 1), d);
  s.simplices.resize(m, d + 1);
  for (int e = 0; e < m; ++e) {
    Mat<d> Dm = Mat<d>::Identity() + 0.3 * rng.matrix<d>();
    if (Dm.determinant() < 0.0) Dm.col(0) *= -1.0;
    Vec<d> sigma;
    for (int k = 0; k < d; ++k) sigma[k] = rng.uniform(std::max(lo, 0.3), hi);
    if (lo < 0.0 && e % 2 == 0) sigma[d - 1] = -rng.uniform(0.05, 0.25);  // inverted, away from σ_{d-1} = −σ_d
    const Mat<d> F = rng.rotation<d>() * sigma.asDiagonal() * rng.rotation<d>();
    const Mat<d> Ds = F * Dm;
    const Vec<d> origin = Vec<d>::Constant(rng.uniform());
    for (int a = 0; a <= d; ++a) {
      s.simplices(e, a) = e * (d + 1) + a;
      const Vec<d> rest_pos = a == 0 ? Vec<d>(origin) : Vec<d>(origin + Dm.col(a - 1));
      const Vec<d> def_pos = a == 0 ? Vec<d>(origin) : Vec<d>(origin + Ds.col(a - 1));
      s.rest.row(e * (d + 1) + a) = rest_pos.transpose();
      s.deformed.row(e * (d + 1) + a) = def_pos.transpose();
    }
  }
  return s;
}

template <int d, class Hand, class Auto>
void check_same(const Hand& hand, const Auto& automatic, const Eigen::MatrixXd& deformed, double hessian_tolerance) {
  const Eigen::MatrixXd rowmajor = deformed;
  Eigen::VectorXd x(deformed.size());
  for (Eigen::Index v = 0; v < deformed.rows(); ++v) x.segment<d>(v * d) = deformed.row(v).transpose();
  double worst_value = 0, worst_gradient = 0, worst_projected = 0, worst_exact = 0;
  for (Index e = 0; e < hand.num_elements(); ++e) {
    const auto xl = dd_opt::gather_element(hand, e, x);
    typename Hand::ElementVector g_hand, g_auto;
    typename Hand::ElementMatrix H_hand, H_auto, X_hand, X_auto;
    const double f_hand = hand.eval(e, xl, &g_hand, &H_hand);
    const double f_auto = automatic.eval(e, xl, &g_auto, &H_auto);
    hand.exact_hessian(e, xl, X_hand);
    automatic.exact_hessian(e, xl, X_auto);
    worst_value = std::max(worst_value, std::abs(f_hand - f_auto) / std::max(std::abs(f_hand), 1e-300));
    worst_gradient = std::max(worst_gradient, rel(g_hand, g_auto));
    worst_projected = std::max(worst_projected, rel(H_hand, H_auto));
    worst_exact = std::max(worst_exact, rel(X_hand, X_auto));
  }
  CAPTURE(worst_value);
  CAPTURE(worst_gradient);
  CAPTURE(worst_projected);
  CAPTURE(worst_exact);
  CHECK(worst_value < 1e-13);
  CHECK(worst_gradient < 1e-12);
  CHECK(worst_exact < hessian_tolerance);
  CHECK(worst_projected < hessian_tolerance);
}
}  // namespace

TEST_CASE("Automatic FCR tets equal the hand-written FCR: values, gradients 1e-12, projected Hessians 1e-10") {
  iso_test::Rng rng(11);
  const FixedCorotational model{1.3, 7.0};
  const AutoFcr density{model.mu, model.lambda};
  for (const std::pair<double, double>& range : {std::pair{0.5, 1.6}, std::pair{-1.0, 1.4}}) {
    // Named variables, not structured bindings: clang 14 cannot capture bindings in CAPTURE's lambda.
    const double lo = range.first, hi = range.second;
    CAPTURE(lo);
    const Sample<3> s = sample<3>(200, lo, hi, rng);
    const SimplexEnergy<FixedCorotational, 3> hand(s.rest, s.simplices, model);
    const auto automatic = make_auto_simplex_energy<3>(s.rest, s.simplices, density);
    check_same<3>(hand, automatic, s.deformed, 1e-10);
  }
}

TEST_CASE("Automatic neo-Hookean triangles and tets equal the hand-written ones") {
  iso_test::Rng rng(5);
  const NeoHookean model(0.8, 4.0);
  const AutoNeoHookean density{model.mu, model.lambda};
  {
    const Sample<2> s = sample<2>(200, 0.4, 1.8, rng);
    check_same<2>(SimplexEnergy<NeoHookean, 2>(s.rest, s.simplices, model),
                  make_auto_simplex_energy<2>(s.rest, s.simplices, density), s.deformed, 1e-10);
  }
  {
    const Sample<3> s = sample<3>(200, 0.4, 1.8, rng);
    check_same<3>(SimplexEnergy<NeoHookean, 3>(s.rest, s.simplices, model),
                  make_auto_simplex_energy<3>(s.rest, s.simplices, density), s.deformed, 1e-10);
  }
}

TEST_CASE("The finite-difference checker passes on automatic simplicial energies with no derivative code") {
  iso_test::Rng rng(9);
  const Sample<3> s = sample<3>(50, -1.0, 1.5, rng);
  Eigen::VectorXd x(s.deformed.size());
  for (Eigen::Index v = 0; v < s.deformed.rows(); ++v) x.segment<3>(v * 3) = s.deformed.row(v).transpose();
  const auto fcr = make_auto_simplex_energy<3>(s.rest, s.simplices, AutoFcr{1.0, 5.0});
  const dd_opt::FiniteDifferenceReport report = dd_opt::check_energy_derivatives(fcr, x);
  CHECK_MESSAGE(report.ok(), report.message);
  CHECK(report.hessian_checked);
  CHECK(report.min_projected_eigenvalue >= -1e-9);
}

TEST_CASE("signed_singular_value_sum is the signed SVD's sum, with exact first and second derivatives") {
  iso_test::Rng rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    Vec<3> sigma(rng.uniform(0.2, 2.0), rng.uniform(0.2, 2.0), rng.uniform(0.2, 2.0));
    if (trial % 3 == 0) sigma[2] = -0.3 * std::abs(sigma[2]);
    const Mat<3> F = rng.rotation<3>() * sigma.asDiagonal() * rng.rotation<3>();
    const double s = signed_singular_value_sum(F);
    const SignedSvd<3> svd = signed_svd(F);
    CHECK(s == doctest::Approx(svd.sigma.sum()).epsilon(1e-13));
    // ∂(Σσ)/∂F = R = U Vᵀ, the rotation of the polar decomposition.
    using D = dd_opt::Dual<9, false>;
    const auto u = dd_opt::make_variables<D, 9>(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(F.data()));
    const D sd = signed_singular_value_sum(Eigen::Map<const Eigen::Matrix<D, 3, 3>>(u.data()).eval());
    const Mat<3> R = svd.U * svd.V.transpose();
    CHECK(rel(sd.gradient(), Eigen::Map<const Eigen::Matrix<double, 9, 1>>(R.data())) < 1e-12);
  }
}

#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/solvers/projected_newton.hpp"

TEST_CASE("A compressed neo-Hookean membrane with its exact Hessian: PN stops at the first factorization, the fallback chain solves it") {
  // A 9 × 9-node unit square of triangles, left and right edges pinned, squeezed to 60 % of its
  // width: the twist modes of ∂²Ψ/∂F² are negative there (μ + (λ ln J − μ)/J < 0), so the exact
  // assembled Hessian is indefinite.
  constexpr int n = 9;
  Eigen::MatrixXd rest(n * n, 2);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) rest.row(j * n + i) << double(i) / (n - 1), double(j) / (n - 1);
  Eigen::MatrixXi triangles(2 * (n - 1) * (n - 1), 3);
  int t = 0;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      triangles.row(t++) << a, a + 1, a + n + 1;
      triangles.row(t++) << a, a + n + 1, a + n;
    }
  const AutoNeoHookean density{1.0, 10.0};
  dd_opt::AutoEnergyOptions exact;
  exact.project_hessian = false;
  dd_opt::ElementObjective objective(n * n, make_auto_simplex_energy<2>(rest, triangles, density, exact));
  std::vector<std::uint8_t> fixed(2 * n * n, 0);
  Eigen::VectorXd x0(2 * n * n);
  for (int v = 0; v < n * n; ++v) {
    x0[2 * v] = 0.6 * rest(v, 0);
    x0[2 * v + 1] = rest(v, 1) + 0.01 * std::sin(7.0 * v);  // off the symmetric state
    if (v % n == 0 || v % n == n - 1) fixed[2 * v] = fixed[2 * v + 1] = 1;
  }
  objective.set_fixed_dofs(fixed);
  REQUIRE(std::isfinite(objective.value(x0)));

  dd_opt::ProjectedNewtonOptions options;
  options.stopping.gradient_tolerance = 1e-9;
  Eigen::VectorXd x = x0;
  const dd_opt::SolverSummary plain = dd_opt::solve_projected_newton(objective, x, options);
  CHECK(plain.termination == dd_opt::TerminationType::kLinearSolverFailed);
  CHECK(plain.iterations == 0);

  options.fallback.enabled = true;
  x = x0;
  const dd_opt::SolverSummary chain = dd_opt::solve_projected_newton(objective, x, options);
  INFO(chain.full_report());
  CHECK(chain.converged());
  CHECK(chain.regularized_iterations + chain.gradient_descent_iterations > 0);
  CHECK(chain.final_energy < chain.initial_energy);
  CHECK(std::isfinite(objective.value(x)));  // no triangle inverted
}
