// Physical and reference properties of the models: stress-free rest states, the closed forms of
// ‖C‖_F² in DOT's characteristic-norm target, Smith's SNH re-parametrisation, symmetric
// Dirichlet's minimum, the analytic eigensystems (Smith, de Goes & Kim 2019), DOT's FCR/SNH
// formulas and PSD projection, and parameter validation.

#include <doctest/doctest.h>

#include "dd_opt/linear/eigenvalues.hpp"
#include "isotropic_test_support.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

using namespace dd_opt::isotropic;
using iso_test::OneElement;
using iso_test::Rng;

namespace {

/// Linear elasticity's tangent μ(I + K) + λ vec(I)vec(I)ᵀ (K the transposition), column-major vec.
template <int d>
Eigen::Matrix<double, d * d, d * d> linear_elasticity_tangent(double mu, double lambda) {
  Eigen::Matrix<double, d * d, d * d> C = Eigen::Matrix<double, d * d, d * d>::Zero();
  for (int a = 0; a < d; ++a)
    for (int b = 0; b < d; ++b) {
      C(a + d * b, a + d * b) += mu;
      C(a + d * b, b + d * a) += mu;
      if (a == b)
        for (int c = 0; c < d; ++c) C(a + d * a, c + d * c) += lambda;
    }
  return C;
}

template <class Model, int d>
Eigen::Matrix<double, d * d, d * d> exact_tangent(const Model& model, const Mat<d>& F) {
  Eigen::Matrix<double, d * d, d * d> C;
  density_derivatives(model, F, nullptr, &C, Projection::kNone);
  return C;
}

/// Sorted eigenvalues of the exact ∂²Ψ/∂F² at F = R₁ diag(σ) R₂.
template <class Model, int d>
std::vector<double> tangent_spectrum(const Model& model, const Vec<d>& sigma, Rng& rng) {
  const auto C = exact_tangent<Model, d>(model, rng.with_singular_values<d>(sigma));
  const Eigen::VectorXd eig = dd_opt::symmetric_eigen(C, false).values;
  std::vector<double> v(eig.data(), eig.data() + d * d);
  return v;
}

void check_same_spectrum(std::vector<double> got, std::vector<double> expected) {
  std::sort(got.begin(), got.end());
  std::sort(expected.begin(), expected.end());
  REQUIRE(got.size() == expected.size());
  double scale = 0.0;
  for (double x : expected) scale = std::max(scale, std::abs(x));
  for (std::size_t k = 0; k < got.size(); ++k) CHECK(got[k] == doctest::Approx(expected[k]).scale(scale).epsilon(1e-10));
}

template <int d>
void check_rest_is_stress_free() {
  Rng rng(31);
  const double mu = 2.3, lambda = 7.9;
  auto check = [&](const auto& model) {
    using Model = std::decay_t<decltype(model)>;
    const auto element = OneElement<Model, d>::make(model, rng);
    for (int k = 0; k < 3; ++k) {
      // Rigid motion of the rest element: F a rotation.
      const Mat<d> R = k == 0 ? Mat<d>::Identity() : rng.rotation<d>();
      const auto x = element.dofs(R);
      typename SimplexEnergy<Model, d>::ElementVector g, dx;
      const double e0 = element.energy.eval(0, x, &g, nullptr);
      CHECK(g.norm() <= 1e-13 * (mu + lambda));
      for (int i = 0; i < dx.size(); ++i) dx[i] = rng.uniform();
      // Energy change is second order: (E(x + t dx) − E(x)) / t → 0.
      for (double t : {1e-3, 1e-4, 1e-5}) {
        const double e1 = element.energy.eval(0, x + t * dx, nullptr, nullptr);
        CHECK(std::abs(e1 - e0) <= 50.0 * (mu + lambda) * t * t * dx.squaredNorm());
      }
    }
  };
  check(FixedCorotational{mu, lambda});
  check(StableNeoHookean::from_lame(mu, lambda));
  check(StableNeoHookean::from_lame(mu, lambda, SnhParametrization::kOriginal));
}

}  // namespace

TEST_CASE("FCR and SNH: rest (and any rotation) is stress free") {
  check_rest_is_stress_free<2>();
  check_rest_is_stress_free<3>();
  // Energy values at rest: FCR 0, SNH μ²/(2λ_snh).
  CHECK(density_value(FixedCorotational{2.0, 3.0}, Mat<3>(Mat<3>::Identity())) == 0.0);
  const StableNeoHookean snh(2.0, 5.0);
  CHECK(density_value(snh, Mat<3>(Mat<3>::Identity())) == doctest::Approx(4.0 / 10.0));
  CHECK(density_value(snh, Mat<2>(Mat<2>::Identity())) == doctest::Approx(4.0 / 10.0));
}

TEST_CASE("rest tangent Frobenius norms of FCR and SNH equal their closed forms in the Lamé parameters") {
  for (const auto& [mu, lambda] : std::vector<std::pair<double, double>>{{1.0, 1.0}, {3.57e4, 1.43e5}, {0.3, 2.0}}) {
    const FixedCorotational fcr{mu, lambda};
    CHECK(rest_tangent_frobenius_sq<3>(fcr) == doctest::Approx(24 * mu * mu + 12 * mu * lambda + 9 * lambda * lambda));
    CHECK(rest_tangent_frobenius_sq<2>(fcr) == doctest::Approx(12 * mu * mu + 8 * mu * lambda + 4 * lambda * lambda));
    const auto snh = StableNeoHookean::from_lame(mu, lambda, SnhParametrization::kOriginal);
    CHECK(rest_tangent_frobenius_sq<3>(snh) == doctest::Approx(21 * mu * mu - 6 * mu * lambda + 9 * lambda * lambda));
    // The same through SimplexEnergy's static member.
    CHECK(SimplexEnergy<FixedCorotational, 3>::rest_tangent_frobenius_sq(fcr) ==
          doctest::Approx(24 * mu * mu + 12 * mu * lambda + 9 * lambda * lambda));
  }
  // Distortion energies: SD's rest σ-Hessian is 8 on every non-rotational mode.
  CHECK(rest_tangent_frobenius_sq<2>(SymmetricDirichlet{}) == doctest::Approx(3 * 64.0));
  CHECK(rest_tangent_frobenius_sq<3>(SymmetricDirichlet{}) == doctest::Approx(6 * 64.0));
  CHECK(rest_tangent_frobenius_sq<2>(Arap{}) == doctest::Approx(3 * 4.0));
}

TEST_CASE("rest tangents: FCR and Smith-SNH equal linear elasticity, original SNH has lambda - mu") {
  const double mu = 1.7, lambda = 5.3;
  CHECK((exact_tangent<FixedCorotational, 3>({mu, lambda}, Mat<3>::Identity()) -
         linear_elasticity_tangent<3>(mu, lambda)).norm() < 1e-12);
  CHECK((exact_tangent<FixedCorotational, 2>({mu, lambda}, Mat<2>::Identity()) -
         linear_elasticity_tangent<2>(mu, lambda)).norm() < 1e-12);
  const auto smith = StableNeoHookean::from_lame(mu, lambda);
  CHECK(smith.lambda == doctest::Approx(lambda + mu));
  CHECK(smith.alpha == doctest::Approx(1.0 + mu / (lambda + mu)));
  CHECK((exact_tangent<StableNeoHookean, 3>(smith, Mat<3>::Identity()) - linear_elasticity_tangent<3>(mu, lambda)).norm() <
        1e-12);
  CHECK((exact_tangent<StableNeoHookean, 2>(smith, Mat<2>::Identity()) - linear_elasticity_tangent<2>(mu, lambda)).norm() <
        1e-12);
  const auto original = StableNeoHookean::from_lame(mu, lambda, SnhParametrization::kOriginal);
  CHECK(original.lambda == lambda);
  CHECK((exact_tangent<StableNeoHookean, 3>(original, Mat<3>::Identity()) -
         linear_elasticity_tangent<3>(mu, lambda - mu)).norm() < 1e-12);
  // Smith SNH and FCR with the same (μ, λ) agree to second order near rest.
  Rng rng(8);
  const FixedCorotational fcr{mu, lambda};
  const Mat<3> E = rng.matrix<3>();
  const double t = 1e-4;
  const double dfcr = density_value(fcr, Mat<3>(Mat<3>::Identity() + t * E)) - density_value(fcr, Mat<3>(Mat<3>::Identity()));
  const double dsnh = density_value(smith, Mat<3>(Mat<3>::Identity() + t * E)) - density_value(smith, Mat<3>(Mat<3>::Identity()));
  CHECK(dsnh == doctest::Approx(dfcr).epsilon(1e-3));
}

TEST_CASE("symmetric Dirichlet: minimum 2d at rotations, 4 per unit area in 2D") {
  Rng rng(12);
  for (int k = 0; k < 20; ++k) {
    CHECK(density_value(SymmetricDirichlet{}, rng.rotation<2>()) == doctest::Approx(4.0));
    CHECK(density_value(SymmetricDirichlet{}, rng.rotation<3>()) == doctest::Approx(6.0));
    // Any other F is higher.
    Vec<3> s;
    for (int i = 0; i < 3; ++i) s[i] = rng.uniform(0.3, 3.0);
    CHECK(density_value(SymmetricDirichlet{}, rng.with_singular_values<3>(s)) > 6.0);
  }
  // A unit right triangle at rest (area ½) has energy 2; translated and rotated it is unchanged.
  Eigen::MatrixXd V(3, 2);
  V << 0, 0, 1, 0, 0, 1;
  Eigen::MatrixXi T(1, 3);
  T << 0, 1, 2;
  SimplexEnergy<SymmetricDirichlet, 2> sd(V, T, SymmetricDirichlet{});
  CHECK(sd.rest_volume(0) == doctest::Approx(0.5));
  const Mat<2> R = rng.rotation<2>();
  SimplexEnergy<SymmetricDirichlet, 2>::ElementVector x;
  for (int a = 0; a < 3; ++a) x.segment<2>(2 * a) = R * V.row(a).transpose() + Vec<2>(3.0, -1.0);
  SimplexEnergy<SymmetricDirichlet, 2>::ElementVector g;
  CHECK(sd.eval(0, x, &g, nullptr) == doctest::Approx(2.0));
  CHECK(g.norm() < 1e-13);
  // MIPS / AMIPS minima.
  CHECK(density_value(Mips{}, rng.rotation<2>()) == doctest::Approx(2.0));
  CHECK(density_value(Mips{}, Mat<3>(2.0 * rng.rotation<3>())) == doctest::Approx(1.0));
  CHECK(density_value(Amips(0.5), rng.rotation<2>()) == doctest::Approx(std::exp(1.0)));
  CHECK(density_value(Amips(0.5), rng.rotation<3>()) == doctest::Approx(std::exp(0.5)));
  CHECK(density_value(Conformal{}, Mat<2>(3.0 * rng.rotation<2>())) == doctest::Approx(1.0));
  CHECK(density_value(Arap{}, rng.rotation<3>()) == doctest::Approx(0.0).scale(1.0));
}

TEST_CASE("barrier models are +inf for det F <= 0, non-barriers are finite") {
  Mat<2> F2 = Vec<2>(1.0, -0.5).asDiagonal();
  Mat<3> F3 = Vec<3>(1.0, 0.7, -0.5).asDiagonal();
  Mat<3> P;
  CHECK(std::isinf(density_value(SymmetricDirichlet{}, F3)));
  CHECK(std::isinf(density_derivatives(SymmetricDirichlet{}, F3, &P, nullptr)));
  CHECK(std::isinf(density_value(SymmetricDirichlet{}, Mat<3>(Mat<3>::Zero()))));
  CHECK(std::isinf(density_value(Mips{}, F2)));
  CHECK(std::isinf(density_value(Amips(1.0), F3)));
  CHECK(std::isinf(density_value(Conformal{}, F2)));
  CHECK(std::isfinite(density_value(Arap{}, F3)));
  CHECK(std::isfinite(density_value(FixedCorotational{1, 1}, F3)));
  CHECK(std::isfinite(density_value(StableNeoHookean(1, 1), F2)));
  CHECK(std::isfinite(density_value(FixedCorotational{1, 1}, Mat<3>(Mat<3>::Zero()))));
}

TEST_CASE("the analytic scaling, flip and twist eigensystems of the distortion energies match their Hessians") {
  Rng rng(99);
  for (int k = 0; k < 30; ++k) {
    const double a = rng.uniform(0.3, 2.5), b = rng.uniform(0.3, 2.5), c = rng.uniform(0.3, 2.5);
    // Symmetric Dirichlet: scaling 2 + 6σ⁻⁴; flip 2 + 2(σi²+σiσj+σj²)/(σiσj)³; twist 2 − 2(σi²−σiσj+σj²)/(σiσj)³.
    auto sd_flip = [](double x, double y) { return 2 + 2 * (x * x + x * y + y * y) / std::pow(x * y, 3); };
    auto sd_twist = [](double x, double y) { return 2 - 2 * (x * x - x * y + y * y) / std::pow(x * y, 3); };
    auto sd_scale = [](double x) { return 2 + 6 / std::pow(x, 4); };
    check_same_spectrum(tangent_spectrum<SymmetricDirichlet, 3>({}, Vec<3>(a, b, c), rng),
                        {sd_scale(a), sd_scale(b), sd_scale(c), sd_flip(a, b), sd_flip(a, c), sd_flip(b, c),
                         sd_twist(a, b), sd_twist(a, c), sd_twist(b, c)});
    check_same_spectrum(tangent_spectrum<SymmetricDirichlet, 2>({}, Vec<2>(a, b), rng),
                        {sd_scale(a), sd_scale(b), sd_flip(a, b), sd_twist(a, b)});
    // ARAP: 2 (scaling, flips), 2 − 4/(σi+σj) (twists).
    check_same_spectrum(tangent_spectrum<Arap, 3>({}, Vec<3>(a, b, c), rng),
                        {2, 2, 2, 2, 2, 2, 2 - 4 / (a + b), 2 - 4 / (a + c), 2 - 4 / (b + c)});
    // 2D MIPS: S = [[2σ₂/σ₁³, −(σ₁⁻²+σ₂⁻²)], ·, 2σ₁/σ₂³]; flip (σ₁+σ₂)²/(σ₁σ₂)²; twist −(σ₁−σ₂)²/(σ₁σ₂)².
    Mat<2> S;
    S << 2 * b / (a * a * a), -(1 / (a * a) + 1 / (b * b)), -(1 / (a * a) + 1 / (b * b)), 2 * a / (b * b * b);
    CHECK(S.determinant() == doctest::Approx(-std::pow(a * a - b * b, 2) / std::pow(a * b, 4)).scale(1.0));
    const Eigen::VectorXd se = dd_opt::symmetric_eigen(S, false).values;
    check_same_spectrum(tangent_spectrum<Mips, 2>({}, Vec<2>(a, b), rng),
                        {se[0], se[1], std::pow(a + b, 2) / std::pow(a * b, 2),
                         -std::pow(a - b, 2) / std::pow(a * b, 2)});
  }
  // At rest SD's non-rotational eigenvalues are 8 and the twists 0.
  check_same_spectrum(tangent_spectrum<SymmetricDirichlet, 3>({}, Vec<3>::Ones(), rng), {8, 8, 8, 8, 8, 8, 0, 0, 0});
}

TEST_CASE("the secant (SLIM) projection: slope from rest, one step to sigma = 1, fallback off unit minima") {
  Rng rng(7);
  for (int k = 0; k < 30; ++k) {
    const Vec<2> s(rng.uniform(1e-3, 3.0), rng.uniform(1e-3, 3.0));
    const SymmetricDirichlet sd;
    const SigmaSpaceHessian<2> S = sigma_space_hessian<2>(sd, s, Projection::kSecant);
    const Vec<2> g = sd.dpsi<2>(s);
    for (int i = 0; i < 2; ++i) {
      CHECK(S.scaling(i, i) > 0.0);
      // The model's Newton step in σ lands on the rest value.
      CHECK(s[i] - g[i] / S.scaling(i, i) == doctest::Approx(1.0).epsilon(1e-9));
    }
    CHECK(S.scaling(0, 1) == 0.0);
    CHECK(S.flip[0] == doctest::Approx(0.5 * (S.scaling(0, 0) + S.scaling(1, 1))));
    CHECK(S.twist[0] == S.flip[0]);
    // ARAP's ψ' is linear in σ: the secant is its exact scaling block.
    const SigmaSpaceHessian<2> A = sigma_space_hessian<2>(Arap{}, s, Projection::kSecant);
    CHECK(A.scaling(0, 0) == doctest::Approx(2.0));
    CHECK(A.scaling(1, 1) == doctest::Approx(2.0));
    // MIPS is minimal at σ₁ = σ₂, not at 1: the secant is not positive there and the clamp is used.
    const Vec<2> m(0.5 + k * 0.05, 1.7);
    const SigmaSpaceHessian<2> M = sigma_space_hessian<2>(Mips{}, m, Projection::kSecant);
    const SigmaSpaceHessian<2> C = sigma_space_hessian<2>(Mips{}, m, Projection::kClampNegative);
    CHECK((M.scaling - C.scaling).norm() == 0.0);
    CHECK(M.twist[0] == C.twist[0]);
  }
  // At σ = 1 the scaling block is SD's exact ψ'' = 8.
  const SigmaSpaceHessian<2> R = sigma_space_hessian<2>(SymmetricDirichlet{}, Vec<2>::Ones(), Projection::kSecant);
  CHECK(R.scaling(0, 0) == doctest::Approx(8.0));
}

TEST_CASE("FCR and SNH stresses and PSD-projected tangents equal DOT's closed-form formulas") {
  Rng rng(55);
  const double mu = 1.1, lambda = 3.2;
  const FixedCorotational fcr{mu, lambda};
  const StableNeoHookean snh(mu, lambda);
  for (int k = 0; k < 50; ++k) {
    // A negative value must be the smallest in magnitude (the signed SVD's convention defines R).
    Vec<3> s(rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5), rng.uniform(-0.45, 1.5));
    const double J = s.prod();
    // P = 2μ(F − R) + λ(J − 1) cof F for FCR; P = μF + λ(J − α) cof F for SNH.
    const Mat<3> U = rng.rotation<3>(), V = rng.rotation<3>();
    const Mat<3> F = U * s.asDiagonal() * V.transpose();
    const Mat<3> cof = F.determinant() * F.inverse().transpose();
    Mat<3> P;
    density_derivatives(fcr, F, &P, nullptr);
    CHECK((P - (2 * mu * (F - U * V.transpose()) + lambda * (J - 1) * cof)).norm() < 1e-10);
    density_derivatives(snh, F, &P, nullptr);
    CHECK((P - (mu * F + lambda * (J - snh.alpha) * cof)).norm() < 1e-10);
    // Off-diagonal σ-Hessian entries and DOT's "left coefficients" (½ · flip eigenvalue).
    const Mat<3> A = fcr.d2psi(s);
    CHECK(A(0, 1) == doctest::Approx(lambda * (s[2] * (J - 1) + s[1] * s[2] * s[0] * s[2])));
    CHECK(0.5 * fcr.flip_eigenvalue(0, 1, s) == doctest::Approx(mu - 0.5 * lambda * s[2] * (J - 1)));
    CHECK(snh.d2psi(s)(1, 2) == doctest::Approx(s[0] * lambda * (2 * J - snh.alpha)));
    CHECK(0.5 * snh.flip_eigenvalue(1, 2, s) == doctest::Approx(0.5 * (mu - lambda * (J - snh.alpha) * s[0])));
  }
  // DOT's guard: for σ_i + σ_j < 1e-6 the denominator is 1e-6.
  const Vec<3> collapsing(1.0, 0.5, -0.5 + 1e-9);
  CHECK(std::isfinite(fcr.twist_eigenvalue(1, 2, collapsing)));
  CHECK(fcr.twist_eigenvalue(1, 2, collapsing) ==
        doctest::Approx(2 * mu + lambda * (collapsing.prod() - 1) * 1.0 - 4 * mu / 1e-6));
}

TEST_CASE("parameters: Lamé from Young/Poisson and validation") {
  const LameParameters l = lame_from_young_poisson(1e5, 0.4);
  CHECK(l.mu == doctest::Approx(1e5 / 2.8));
  CHECK(l.lambda == doctest::Approx(1e5 * 0.4 / (1.4 * 0.2)));
  CHECK(lame_from_young_poisson(2.0, 0.0).lambda == 0.0);
  CHECK(lame_from_young_poisson(2.0, -0.5).lambda < 0.0);
  CHECK_THROWS_AS(lame_from_young_poisson(0.0, 0.3), std::invalid_argument);
  CHECK_THROWS_AS(lame_from_young_poisson(-1.0, 0.3), std::invalid_argument);
  CHECK_THROWS_AS(lame_from_young_poisson(1.0, 0.5), std::invalid_argument);
  CHECK_THROWS_AS(lame_from_young_poisson(1.0, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(lame_from_young_poisson(std::nan(""), 0.3), std::invalid_argument);
  CHECK_THROWS_WITH_AS(lame_from_young_poisson(1.0, 0.7), doctest::Contains("Poisson ratio"), std::invalid_argument);
  CHECK_THROWS_AS(StableNeoHookean(1.0, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(StableNeoHookean::from_lame(1.0, 0.0, SnhParametrization::kOriginal), std::invalid_argument);
  CHECK_NOTHROW(StableNeoHookean::from_lame(1.0, 0.0));  // Smith: λ_snh = μ > 0 for ν = 0
  CHECK_THROWS_AS(Amips(0.0), std::invalid_argument);
}
