// Automatic element derivatives (diff/dual.hpp, diff/auto_element_energy.hpp) and the PSD
// projection of small dense matrices (diff/psd_projection.hpp).
#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/diff/dual.hpp"
#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/diff/psd_projection.hpp"
#include "dd_opt/diff/auto_element_energy.hpp"
#include "dd_opt/solvers/projected_newton.hpp"
#include "spring_net.hpp"

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {
using dd_opt::Dual;
using dd_opt::Index;

double max_rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max({a.norm(), b.norm(), 1e-300});
}

// f(x, y) = x² y + exp(x y) / (1 + y²) and its closed-form derivatives.
template <class T>
T closed_form_function(const Eigen::Matrix<T, 2, 1>& v) {
  const T x = v[0], y = v[1];
  return x * x * y + exp(x * y) / (1.0 + y * y);
}
Eigen::Vector2d closed_form_gradient(double x, double y) {
  const double e = std::exp(x * y), q = 1.0 + y * y;
  return {2 * x * y + y * e / q, x * x + x * e / q - 2 * y * e / (q * q)};
}
Eigen::Matrix2d closed_form_hessian(double x, double y) {
  const double e = std::exp(x * y), q = 1.0 + y * y;
  Eigen::Matrix2d H;
  H(0, 0) = 2 * y + y * y * e / q;
  H(0, 1) = H(1, 0) = 2 * x + e / q + x * y * e / q - 2 * y * y * e / (q * q);
  // ∂²/∂y² of e/q: x² e/q − 2·x·2y e/q² + e (6y² − 2)/q³
  H(1, 1) = x * x * e / q - 4 * x * y * e / (q * q) + e * (6 * y * y - 2) / (q * q * q);
  return H;
}

// An elementary function and its first two derivatives, for the table test below.
struct Elementary {
  const char* name;
  std::function<Dual<1, true>(const Dual<1, true>&)> dual;
  std::function<double(double)> f, d1, d2;
  double at;
};
}  // namespace

TEST_CASE("Dual numbers give the closed-form gradient and Hessian of a two-variable function") {
  const Eigen::Vector2d at(0.7, -1.3);
  const auto g_dual = closed_form_function(dd_opt::make_variables<Dual<2, false>, 2>(at));
  const auto h_dual = closed_form_function(dd_opt::make_variables<Dual<2, true>, 2>(at));
  const double f = closed_form_function<double>(at);
  CHECK(g_dual.value() == doctest::Approx(f).epsilon(1e-15));
  CHECK(h_dual.value() == doctest::Approx(f).epsilon(1e-15));
  CHECK(max_rel(g_dual.gradient(), closed_form_gradient(at[0], at[1])) < 1e-14);
  CHECK(max_rel(h_dual.gradient(), closed_form_gradient(at[0], at[1])) < 1e-14);
  CHECK(max_rel(h_dual.hessian(), closed_form_hessian(at[0], at[1])) < 1e-14);
}

TEST_CASE("Dual numbers give the closed-form derivatives of every elementary function") {
  using D = Dual<1, true>;
  const std::vector<Elementary> table = {
      {"sqrt", [](const D& x) { return sqrt(x); }, [](double x) { return std::sqrt(x); },
       [](double x) { return 0.5 / std::sqrt(x); }, [](double x) { return -0.25 / (x * std::sqrt(x)); }, 2.3},
      {"cbrt", [](const D& x) { return cbrt(x); }, [](double x) { return std::cbrt(x); },
       [](double x) { return std::pow(x, -2.0 / 3) / 3; }, [](double x) { return -2.0 / 9 * std::pow(x, -5.0 / 3); },
       2.3},
      {"exp", [](const D& x) { return exp(x); }, [](double x) { return std::exp(x); },
       [](double x) { return std::exp(x); }, [](double x) { return std::exp(x); }, 0.4},
      {"log", [](const D& x) { return log(x); }, [](double x) { return std::log(x); }, [](double x) { return 1 / x; },
       [](double x) { return -1 / (x * x); }, 1.7},
      {"log1p", [](const D& x) { return log1p(x); }, [](double x) { return std::log1p(x); },
       [](double x) { return 1 / (1 + x); }, [](double x) { return -1 / ((1 + x) * (1 + x)); }, 0.3},
      {"pow 2.5", [](const D& x) { return pow(x, 2.5); }, [](double x) { return std::pow(x, 2.5); },
       [](double x) { return 2.5 * std::pow(x, 1.5); }, [](double x) { return 3.75 * std::pow(x, 0.5); }, 1.9},
      {"pow -1", [](const D& x) { return pow(x, -1.0); }, [](double x) { return 1 / x; },
       [](double x) { return -1 / (x * x); }, [](double x) { return 2 / (x * x * x); }, 1.9},
      {"square", [](const D& x) { return square(x); }, [](double x) { return x * x; }, [](double x) { return 2 * x; },
       [](double) { return 2.0; }, -0.6},
      {"abs", [](const D& x) { return abs(x); }, [](double x) { return std::abs(x); }, [](double) { return -1.0; },
       [](double) { return 0.0; }, -0.6},
      {"sin", [](const D& x) { return sin(x); }, [](double x) { return std::sin(x); },
       [](double x) { return std::cos(x); }, [](double x) { return -std::sin(x); }, 0.8},
      {"cos", [](const D& x) { return cos(x); }, [](double x) { return std::cos(x); },
       [](double x) { return -std::sin(x); }, [](double x) { return -std::cos(x); }, 0.8},
      {"tan", [](const D& x) { return tan(x); }, [](double x) { return std::tan(x); },
       [](double x) { return 1 / (std::cos(x) * std::cos(x)); },
       [](double x) { return 2 * std::tan(x) / (std::cos(x) * std::cos(x)); }, 0.8},
      {"asin", [](const D& x) { return asin(x); }, [](double x) { return std::asin(x); },
       [](double x) { return 1 / std::sqrt(1 - x * x); }, [](double x) { return x / std::pow(1 - x * x, 1.5); },
       0.35},
      {"acos", [](const D& x) { return acos(x); }, [](double x) { return std::acos(x); },
       [](double x) { return -1 / std::sqrt(1 - x * x); }, [](double x) { return -x / std::pow(1 - x * x, 1.5); },
       0.35},
      {"atan", [](const D& x) { return atan(x); }, [](double x) { return std::atan(x); },
       [](double x) { return 1 / (1 + x * x); }, [](double x) { return -2 * x / ((1 + x * x) * (1 + x * x)); }, 0.9},
      {"sinh", [](const D& x) { return sinh(x); }, [](double x) { return std::sinh(x); },
       [](double x) { return std::cosh(x); }, [](double x) { return std::sinh(x); }, 0.9},
      {"cosh", [](const D& x) { return cosh(x); }, [](double x) { return std::cosh(x); },
       [](double x) { return std::sinh(x); }, [](double x) { return std::cosh(x); }, 0.9},
      {"tanh", [](const D& x) { return tanh(x); }, [](double x) { return std::tanh(x); },
       [](double x) { return 1 - std::tanh(x) * std::tanh(x); },
       [](double x) { return -2 * std::tanh(x) * (1 - std::tanh(x) * std::tanh(x)); }, 0.9},
      {"1/x", [](const D& x) { return 1.0 / x; }, [](double x) { return 1 / x; }, [](double x) { return -1 / (x * x); },
       [](double x) { return 2 / (x * x * x); }, -1.4},
  };
  for (const Elementary& t : table) {
    CAPTURE(t.name);
    const D y = t.dual(D::variable(t.at, 0));
    CHECK(y.value() == doctest::Approx(t.f(t.at)).epsilon(1e-14));
    CHECK(y.gradient()[0] == doctest::Approx(t.d1(t.at)).epsilon(1e-13));
    CHECK(y.hessian()(0, 0) == doctest::Approx(t.d2(t.at)).epsilon(1e-13));
  }
}

TEST_CASE("atan2 of duals has the derivatives of the angle in every quadrant and on the axes") {
  using D = Dual<2, true>;
  for (const Eigen::Vector2d p : {Eigen::Vector2d(1.3, 0.4), Eigen::Vector2d(-0.2, 1.1), Eigen::Vector2d(-1.0, -0.5),
                                  Eigen::Vector2d(0.0, -2.0), Eigen::Vector2d(-3.0, 0.0)}) {
    CAPTURE(p.transpose());
    const auto v = dd_opt::make_variables<D, 2>(p);
    const D a = atan2(v[1], v[0]);
    const double r2 = p.squaredNorm(), x = p[0], y = p[1];
    CHECK(a.value() == std::atan2(y, x));
    CHECK(max_rel(a.gradient(), Eigen::Vector2d(-y / r2, x / r2)) < 1e-14);
    Eigen::Matrix2d H;
    H << 2 * x * y / (r2 * r2), (y * y - x * x) / (r2 * r2), (y * y - x * x) / (r2 * r2), -2 * x * y / (r2 * r2);
    CHECK(max_rel(a.hessian(), H) < 1e-13);
  }
}

TEST_CASE("Eigen matrices of duals: the derivatives of a determinant are its cofactors") {
  using D = Dual<9, true>;
  Eigen::Matrix3d F;
  F << 1.2, 0.1, -0.3, 0.2, 0.9, 0.4, -0.1, 0.3, 1.1;
  const auto u = dd_opt::make_variables<D, 9>(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(F.data()));
  const Eigen::Matrix<D, 3, 3> Fd = Eigen::Map<const Eigen::Matrix<D, 3, 3>>(u.data());
  const D J = Fd.determinant();
  const Eigen::Matrix3d cof = F.determinant() * F.inverse().transpose();
  CHECK(J.value() == doctest::Approx(F.determinant()).epsilon(1e-15));
  CHECK(max_rel(J.gradient(), Eigen::Map<const Eigen::Matrix<double, 9, 1>>(cof.data())) < 1e-14);
  // The Hessian of det is linear in F with zero diagonal; ∂²J/∂F₀₀∂F₁₁ = F₂₂.
  CHECK(J.hessian().diagonal().isZero(0.0));
  CHECK(J.hessian()(0, 4) == doctest::Approx(F(2, 2)).epsilon(1e-15));
  CHECK(J.hessian()(0, 5) == doctest::Approx(-F(1, 2)).epsilon(1e-15));  // u₅ = F₂₁: −∂cof₀₀/∂F₂₁ = −F₁₂
}

TEST_CASE("project_psd clamps negative eigenvalues to the floor and keeps the eigenvectors") {
  std::mt19937 gen(7);
  std::normal_distribution<double> normal;
  Eigen::Matrix<double, 6, 6> A;
  for (int i = 0; i < 36; ++i) A(i) = normal(gen);
  const Eigen::Matrix<double, 6, 6> H = 0.5 * (A + A.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(H);
  REQUIRE(eig.eigenvalues().minCoeff() < 0.0);
  REQUIRE(eig.eigenvalues().maxCoeff() > 0.0);

  for (const std::pair<dd_opt::EigenvalueRule, double>& c : {std::pair{dd_opt::EigenvalueRule::kClamp, 0.0},
                                                            std::pair{dd_opt::EigenvalueRule::kClamp, 1e-3},
                                                            std::pair{dd_opt::EigenvalueRule::kAbsolute, 0.0}}) {
    // Named variables, not structured bindings: clang 14 cannot capture bindings in CAPTURE's lambda.
    const dd_opt::EigenvalueRule rule = c.first;
    const double floor = c.second;
    CAPTURE(static_cast<int>(rule));
    CAPTURE(floor);
    Eigen::Matrix<double, 6, 6> P = H;
    CHECK(dd_opt::project_psd(P, {rule, floor}));
    Eigen::Matrix<double, 6, 1> expected = eig.eigenvalues();
    for (int i = 0; i < 6; ++i) {
      if (rule == dd_opt::EigenvalueRule::kAbsolute) expected[i] = std::abs(expected[i]);
      expected[i] = std::max(expected[i], floor);
    }
    const Eigen::Matrix<double, 6, 6> reference =
        eig.eigenvectors() * expected.asDiagonal() * eig.eigenvectors().transpose();
    CHECK(max_rel(P, reference) < 1e-13);
    CHECK(P == P.transpose());
    const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(P).eigenvalues().minCoeff();
    CHECK(min_eig >= floor - 1e-12);
  }
  // With floor 0 the clamp is the nearest PSD matrix: closer to H than random PSD perturbations of it.
  Eigen::Matrix<double, 6, 6> P = H;
  dd_opt::project_psd(P);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 6, 1> v;
    for (int i = 0; i < 6; ++i) v[i] = normal(gen);
    const Eigen::Matrix<double, 6, 6> Q = P + 0.1 * v * v.transpose();
    CHECK((Q - H).norm() >= (P - H).norm());
  }
}

TEST_CASE("project_psd leaves positive definite and Gershgorin-dominant matrices unchanged") {
  Eigen::Matrix3d dominant;
  dominant << 4, 1, -2, 1, 3, 1, -2, 1, 3.5;  // each diagonal ≥ the row's off-diagonal sum
  Eigen::Matrix3d P = dominant;
  CHECK_FALSE(dd_opt::project_psd(P));
  CHECK(P == dominant);
  // Only the lower triangle is read: a stale upper triangle is overwritten by the lower one.
  Eigen::Matrix3d stale = dominant;
  stale(0, 2) = 99.0;
  CHECK_FALSE(dd_opt::project_psd(stale));
  CHECK(stale == dominant);
  // Positive definite but not dominant: the Cholesky test proves it, bit for bit unchanged.
  Eigen::Matrix3d pd;
  pd << 2, 1.5, 1.5, 1.5, 2, 1.5, 1.5, 1.5, 2;  // eigenvalues 5, 0.5, 0.5
  P = pd;
  CHECK_FALSE(dd_opt::project_psd(P));
  CHECK(P == pd);
  // Without the shortcuts the eigensolve reconstructs it (to rounding) and reports no change.
  P = pd;
  CHECK_FALSE(dd_opt::project_psd(P, {dd_opt::EigenvalueRule::kClamp, 0.0, false}));
  CHECK(max_rel(P, pd) < 1e-14);
  // A floor above the Gershgorin bound (4 − 3 = 1 for row 0) makes the shortcut not apply.
  P = dominant;
  CHECK(dd_opt::project_psd(P, {dd_opt::EigenvalueRule::kClamp, 2.0}));
  CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P).eigenvalues().minCoeff() >= 2.0 - 1e-12);

  std::string error;
  CHECK_FALSE(dd_opt::PsdProjectionOptions{dd_opt::EigenvalueRule::kClamp, -1.0}.validate(&error));
  CHECK(error.find("floor") != std::string::npos);
  CHECK_FALSE(
      dd_opt::PsdProjectionOptions{dd_opt::EigenvalueRule::kClamp, std::numeric_limits<double>::quiet_NaN()}.validate(
          nullptr));
}

namespace {
// ½ k (|x₀ − x₁| − L)², written once for every scalar type.
struct AutoSpring {
  const test_support::Springs* springs;
  template <class T>
  T value(const Eigen::Matrix<T, 4, 1>& x, Index e) const {
    const Eigen::Matrix<T, 2, 1> d = x.template head<2>() - x.template tail<2>();
    const T s = d.norm() - springs->rest[e];
    return 0.5 * springs->k * s * s;
  }
};
}  // namespace

TEST_CASE("An automatic spring energy equals the hand-written one: values, gradients, projected and exact Hessians") {
  const test_support::SpringNet net(5, 4, 10.0);
  const auto energy = dd_opt::AutoElementEnergy<2, 2, AutoSpring>(net.springs.edges, AutoSpring{&net.springs});
  static_assert(dd_opt::ElementEnergy<decltype(energy)>);
  static_assert(dd_opt::HasExactHessian<decltype(energy)>);
  // A state with stretched and compressed springs (compressed: indefinite exact Hessian).
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-0.35, 0.35);
  Eigen::VectorXd x = net.rest_positions;
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += u(gen);
  int compressed = 0;
  for (Index e = 0; e < energy.num_elements(); ++e) {
    const auto xl = dd_opt::gather_element(energy, e, x);
    Eigen::Vector4d g_auto, g_hand;
    Eigen::Matrix4d H_auto, H_hand, X_auto, X_hand;
    const double f_auto = energy.eval(e, xl, &g_auto, &H_auto);
    const double f_hand = net.springs.eval(e, xl, &g_hand, &H_hand);
    energy.exact_hessian(e, xl, X_auto);
    net.springs.exact_hessian(e, xl, X_hand);
    CHECK(f_auto == doctest::Approx(f_hand).epsilon(1e-14));
    CHECK(energy.eval(e, xl, nullptr, nullptr) == f_auto);
    CHECK(max_rel(g_auto, g_hand) < 1e-12);
    CHECK(max_rel(X_auto, X_hand) < 1e-12);
    CHECK(max_rel(H_auto, H_hand) < 1e-10);
    if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(X_hand).eigenvalues().minCoeff() < -1e-9) ++compressed;
  }
  CHECK(compressed > 3);  // the projection was exercised
  // The finite-difference checker passes with no derivative written by hand.
  const dd_opt::FiniteDifferenceReport report = dd_opt::check_energy_derivatives(energy, x);
  CHECK_MESSAGE(report.ok(), report.message);
  CHECK(report.hessian_checked);
}

TEST_CASE("An automatic energy over mapped variables equals the same energy over the local DOFs") {
  // The spring as a function of d = x₀ − x₁ only: 2 variables, one map shared by all elements.
  const test_support::SpringNet net(4, 3, 5.0);
  Eigen::Matrix<double, 2, 4> difference;
  difference << 1, 0, -1, 0, 0, 1, 0, -1;
  const auto& rest = net.springs.rest;
  const double k = net.springs.k;
  const auto mapped = dd_opt::make_auto_energy<2, 2, 2>(net.springs.edges, {difference}, [&](const auto& d, Index e) {
    const auto s = d.norm() - rest[e];
    return 0.5 * k * s * s;
  });
  const auto local = dd_opt::AutoElementEnergy<2, 2, AutoSpring>(net.springs.edges, AutoSpring{&net.springs});
  Eigen::VectorXd x = net.rest_positions;
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.3 * std::sin(3.0 * i);
  for (Index e = 0; e < mapped.num_elements(); ++e) {
    const auto xl = dd_opt::gather_element(mapped, e, x);
    Eigen::Vector4d g1, g2;
    Eigen::Matrix4d H1, H2;
    CHECK(mapped.eval(e, xl, &g1, &H1) == doctest::Approx(local.eval(e, xl, &g2, &H2)).epsilon(1e-14));
    CHECK(max_rel(g1, g2) < 1e-13);
    CHECK(max_rel(H1, H2) < 1e-10);
  }
  const dd_opt::FiniteDifferenceReport report = dd_opt::check_energy_derivatives(mapped, x);
  CHECK_MESSAGE(report.ok(), report.message);

  // One map per element is accepted, a wrong count is refused by name.
  using Mapped = std::decay_t<decltype(mapped)>;
  CHECK_NOTHROW(Mapped(net.springs.edges, std::vector<Eigen::Matrix<double, 2, 4>>(net.springs.edges.size(), difference),
                       mapped.value_function()));
  CHECK_THROWS_WITH_AS(Mapped(net.springs.edges, {difference, difference}, mapped.value_function()),
                       doctest::Contains("2 maps for"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(Mapped(net.springs.edges, {}, mapped.value_function()), doctest::Contains("need maps"),
                       std::invalid_argument);
}

namespace {
// A barrier: −log(det) of a 2D triangle's edge matrix, +∞ when inverted, with a step bound.
struct LogDetBarrier {
  template <class T>
  T value(const Eigen::Matrix<T, 6, 1>& x, Index) const {
    const T det = (x[2] - x[0]) * (x[5] - x[1]) - (x[4] - x[0]) * (x[3] - x[1]);
    if (det <= 0.0) return T(std::numeric_limits<double>::infinity());
    return -log(det);
  }
  double max_feasible_step(Index, const Eigen::Matrix<double, 6, 1>&, const Eigen::Matrix<double, 6, 1>&) const {
    return 0.25;
  }
};
}  // namespace

TEST_CASE("An automatic energy returns +inf outside its domain or where its derivatives are not finite, and forwards the step bound") {
  const dd_opt::AutoElementEnergy<3, 2, LogDetBarrier> barrier({{0, 1, 2}}, LogDetBarrier{});
  static_assert(dd_opt::HasMaxFeasibleStep<decltype(barrier)>);
  Eigen::Matrix<double, 6, 1> x;
  x << 0, 0, 1, 0, 0, 1;
  Eigen::Matrix<double, 6, 1> g;
  Eigen::Matrix<double, 6, 6> H;
  CHECK(barrier.eval(0, x, &g, &H) == doctest::Approx(0.0));
  CHECK(barrier.max_feasible_step(0, x, x) == 0.25);
  Eigen::Matrix<double, 6, 1> inverted;
  inverted << 0, 0, 0, 1, 1, 0;
  CHECK(barrier.eval(0, inverted, nullptr, nullptr) == std::numeric_limits<double>::infinity());
  CHECK(barrier.eval(0, inverted, &g, nullptr) == std::numeric_limits<double>::infinity());
  CHECK(barrier.eval(0, inverted, &g, &H) == std::numeric_limits<double>::infinity());
  // A finite value with non-finite derivatives (a spring of zero length) is outside the domain
  // when derivatives are asked for; the value alone is still returned.
  const test_support::Springs zero_rest{{{0, 1}}, {0.0}, 1.0};
  const auto degenerate = dd_opt::AutoElementEnergy<2, 2, AutoSpring>({{0, 1}}, AutoSpring{&zero_rest});
  const Eigen::Vector4d coincident(0.3, 0.2, 0.3, 0.2);
  Eigen::Vector4d g4;
  Eigen::Matrix4d H4;
  CHECK(degenerate.eval(0, coincident, nullptr, nullptr) == 0.0);
  CHECK(degenerate.eval(0, coincident, &g4, nullptr) == std::numeric_limits<double>::infinity());
  CHECK(degenerate.eval(0, coincident, &g4, &H4) == std::numeric_limits<double>::infinity());
  // Without the member, the energy does not claim a step bound.
  const auto springs = dd_opt::AutoElementEnergy<2, 2, AutoSpring>({}, AutoSpring{nullptr});
  static_assert(!dd_opt::HasMaxFeasibleStep<decltype(springs)>);

  dd_opt::AutoEnergyOptions bad;
  bad.projection.floor = -1.0;
  using Barrier = dd_opt::AutoElementEnergy<3, 2, LogDetBarrier>;
  CHECK_THROWS_WITH_AS(Barrier({{0, 1, 2}}, LogDetBarrier{}, bad),
                       doctest::Contains("floor"), std::invalid_argument);
}

TEST_CASE("Projected Newton on an automatic spring net follows the hand-written energy's iterations") {
  const test_support::SpringNet net(6, 5, 10.0);
  const auto pull = net.pull(0.05, 0.0, 0.0);
  std::vector<std::uint8_t> fixed(2 * net.num_nodes(), 0);
  for (int i = 0; i < net.nx; ++i) fixed[2 * net.node(i, 0)] = fixed[2 * net.node(i, 0) + 1] = 1;
  Eigen::VectorXd x0 = net.rest_positions;
  for (int i = 0; i < net.nx; ++i) x0[2 * net.node(i, net.ny - 1) + 1] -= 1.5;  // compress the top row

  dd_opt::ElementObjective hand(net.num_nodes(), net.springs, pull);
  dd_opt::ElementObjective automatic(
      net.num_nodes(), dd_opt::AutoElementEnergy<2, 2, AutoSpring>(net.springs.edges, AutoSpring{&net.springs}), pull);
  hand.set_fixed_dofs(fixed);
  automatic.set_fixed_dofs(fixed);
  dd_opt::ProjectedNewtonOptions options;
  options.stopping.gradient_tolerance = 1e-9;
  Eigen::VectorXd x_hand = x0, x_auto = x0;
  const auto s_hand = dd_opt::solve_projected_newton(hand, x_hand, options);
  const auto s_auto = dd_opt::solve_projected_newton(automatic, x_auto, options);
  REQUIRE(s_hand.converged());
  REQUIRE(s_auto.converged());
  CHECK(s_auto.iterations == s_hand.iterations);
  CHECK(s_auto.final_energy == doctest::Approx(s_hand.final_energy).epsilon(1e-12));
  CHECK((x_auto - x_hand).cwiseAbs().maxCoeff() < 1e-9);
}
