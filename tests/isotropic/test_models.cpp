// Every model in 2D and 3D through SimplexEnergy: gradient and exact Hessian against finite
// differences (dd_opt::check_element_derivatives), projected Hessian PSD and equal to the exact
// one where that is PSD, at random, near-degenerate, repeated-σ and (non-barrier models)
// inverted F; closed-form flip/twist eigenvalues against difference quotients; the value-only
// path against the full path.

#include <doctest/doctest.h>

#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "isotropic_test_support.hpp"

#include <cmath>
#include <string>
#include <vector>

using namespace dd_opt::isotropic;
using iso_test::OneElement;
using iso_test::Rng;

namespace {

template <class M, int D>
struct Case {
  using Model = M;
  static constexpr int d = D;
};

template <class M>
M make_model();
template <>
FixedCorotational make_model() { return FixedCorotational{1.3, 4.1}; }
template <>
StableNeoHookean make_model() { return StableNeoHookean::from_lame(1.3, 4.1); }
template <>
NeoHookean make_model() { return NeoHookean(1.3, 4.1); }
template <>
SymmetricDirichlet make_model() { return {}; }
template <>
Arap make_model() { return {}; }
template <>
Mips make_model() { return {}; }
template <>
Amips make_model() { return Amips(0.7); }
template <>
Conformal make_model() { return {}; }

/// A labelled set of singular values.
template <int d>
struct Sample {
  std::string label;
  Vec<d> sigma;
  dd_opt::FiniteDifferenceOptions options{};
};

/// The σ samples for a model: random, near-degenerate, repeated, and inverted (non-barriers).
template <class Model, int d>
std::vector<Sample<d>> samples(Rng& rng) {
  std::vector<Sample<d>> out;
  constexpr bool barrier = Model::kNeedsPositiveDeterminant;
  constexpr bool conformal = std::is_same_v<Model, Conformal>;
  constexpr bool amips = std::is_same_v<Model, Amips>;
  for (int k = 0; k < 6; ++k) {
    Vec<d> s;
    for (int i = 0; i < d; ++i) s[i] = rng.uniform(0.5, 1.7);
    out.push_back({"random", s});
  }
  for (int k = 0; k < 3; ++k) {
    Vec<d> s = Vec<d>::Constant(1.0) + 0.01 * Vec<d>::Random();
    out.push_back({"near rest", s});
  }
  {
    // σ_min ~ 1e-3 (AMIPS: 5e-2, since exp(s·Ψ_MIPS) overflows for stronger distortion).
    Vec<d> s;
    for (int i = 0; i < d; ++i) s[i] = rng.uniform(0.8, 1.4);
    s[d - 1] = amips ? 5e-2 : 1e-3;
    dd_opt::FiniteDifferenceOptions o;
    o.step = 1e-7;
    out.push_back({"near degenerate", s, o});
  }
  if constexpr (!conformal) {  // conformal is not differentiable at σ₀ = σ₁
    out.push_back({"identity", Vec<d>::Ones()});
    out.push_back({"repeated (all)", Vec<d>::Constant(1.23)});
    Vec<d> s = Vec<d>::Constant(0.85);
    s[0] = 1.4;
    out.push_back({"repeated (small pair)", s});
    s = Vec<d>::Constant(1.3);
    s[d - 1] = 0.7;
    out.push_back({"repeated (large pair)", s});
    s = Vec<d>::Constant(1.1);
    s[d - 1] += 1e-9;
    out.push_back({"nearly repeated", s});
  }
  if constexpr (!barrier) {
    for (int k = 0; k < 4; ++k) {
      Vec<d> s;
      for (int i = 0; i < d; ++i) s[i] = rng.uniform(0.6, 1.6);
      s[d - 1] = -rng.uniform(0.2, 0.5);
      out.push_back({"inverted", s});
    }
    Vec<d> s = Vec<d>::Constant(1.2);
    s[d - 1] = -0.6;
    out.push_back({"inverted, repeated pair", s});
  }
  return out;
}

#define ALL_CASES                                                                                                 \
  Case<FixedCorotational, 2>, Case<FixedCorotational, 3>, Case<StableNeoHookean, 2>, Case<StableNeoHookean, 3>, \
      Case<NeoHookean, 2>, Case<NeoHookean, 3>, \
      Case<SymmetricDirichlet, 2>, Case<SymmetricDirichlet, 3>, Case<Arap, 2>, Case<Arap, 3>, Case<Mips, 2>,    \
      Case<Mips, 3>, Case<Amips, 2>, Case<Amips, 3>, Case<Conformal, 2>

}  // namespace

TEST_CASE_TEMPLATE("isotropic models: derivatives match finite differences, projected Hessian is PSD", C, ALL_CASES) {
  using Model = typename C::Model;
  constexpr int d = C::d;
  Rng rng(1000 + d);
  const Model model = make_model<Model>();
  const auto element = OneElement<Model, d>::make(model, rng);
  for (const Sample<d>& sample : samples<Model, d>(rng)) {
    for (int rot = 0; rot < 3; ++rot) {
      // rot 0: F = diag(σ); then two random rotations on each side.
      const Mat<d> F = rot == 0 ? Mat<d>(sample.sigma.asDiagonal()) : rng.with_singular_values<d>(sample.sigma);
      const auto x = element.dofs(F);
      const dd_opt::FiniteDifferenceReport report = dd_opt::check_element_derivatives(element.energy, 0, x, sample.options);
      INFO("d = " << d << ", " << sample.label << ", sigma = " << sample.sigma.transpose() << ", rotation " << rot
                  << ": " << report.message << " (gradient error " << report.gradient_error << ", Hessian error "
                  << report.hessian_error << ")");
      CHECK(report.hessian_checked);
      CHECK(report.ok());
    }
  }
}

TEST_CASE_TEMPLATE("isotropic models: closed-form flip/twist eigenvalues equal the difference/sum quotients", C,
                   ALL_CASES) {
  using Model = typename C::Model;
  constexpr int d = C::d;
  Rng rng(77 + d);
  const Model model = make_model<Model>();
  for (int k = 0; k < 200; ++k) {
    Vec<d> s;
    for (int i = 0; i < d; ++i) s[i] = rng.uniform(0.4, 2.0);
    std::sort(s.data(), s.data() + d, std::greater<>());
    if (!Model::kNeedsPositiveDeterminant && k % 2) s[d - 1] = -0.5 * s[d - 1];
    const Vec<d> g = model.dpsi(s);
    for (const auto& [i, j] : kPairs<d>) {
      if (std::abs(s[i] - s[j]) < 1e-2) continue;
      const double flip = (g[i] - g[j]) / (s[i] - s[j]);
      const double twist = (g[i] + g[j]) / (s[i] + s[j]);
      CHECK(model.flip_eigenvalue(i, j, s) == doctest::Approx(flip).epsilon(1e-9));
      CHECK(model.twist_eigenvalue(i, j, s) == doctest::Approx(twist).epsilon(1e-9));
    }
  }
}

TEST_CASE_TEMPLATE("isotropic models: projected dP/dF is the exact PSD projection of the exact dP/dF", C, ALL_CASES) {
  using Model = typename C::Model;
  constexpr int d = C::d;
  constexpr int n = d * d;
  Rng rng(5 + d);
  const Model model = make_model<Model>();
  for (int k = 0; k < 50; ++k) {
    Vec<d> s;
    for (int i = 0; i < d; ++i) s[i] = rng.uniform(0.3, 2.0);
    if (!Model::kNeedsPositiveDeterminant && k % 2) s[d - 1] = -s[d - 1];
    const Mat<d> F = rng.with_singular_values<d>(s);
    Eigen::Matrix<double, n, n> exact, projected;
    Mat<d> P;
    const double v0 = density_derivatives(model, F, &P, &exact, Projection::kNone);
    const double v1 = density_derivatives(model, F, nullptr, &projected, Projection::kClampNegative);
    CHECK(v0 == v1);
    const dd_opt::SymmetricEigen eig = dd_opt::symmetric_eigen(exact);
    const Eigen::Matrix<double, n, n> reference =
        eig.vectors * eig.values.cwiseMax(0.0).asDiagonal() * eig.vectors.transpose();
    CHECK((projected - reference).norm() <= 1e-10 * exact.norm());
    CHECK((projected - projected.transpose()).norm() == 0.0);
  }
}

TEST_CASE_TEMPLATE("isotropic models: value-only path equals the full path", C, ALL_CASES) {
  using Model = typename C::Model;
  constexpr int d = C::d;
  Rng rng(9 + d);
  const Model model = make_model<Model>();
  const auto element = OneElement<Model, d>::make(model, rng);
  int compared = 0, bitwise = 0;
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    Mat<d> F;
    switch (k % 4) {
      case 0: F = rng.matrix<d>(); break;
      case 1: F = rng.rotation<d>() * (Mat<d>::Identity() + 0.05 * rng.matrix<d>()); break;
      case 2: F = rng.with_singular_values<d>(Vec<d>::Constant(0.9)); break;
      default: {
        Vec<d> s = Vec<d>::Constant(1.0);
        s[d - 1] = 1e-3;
        F = rng.with_singular_values<d>(s);
      }
    }
    if (Model::kNeedsPositiveDeterminant && F.determinant() < 0.0) F.col(0) *= -1.0;
    const auto x = element.dofs(F);
    typename SimplexEnergy<Model, d>::ElementVector g;
    typename SimplexEnergy<Model, d>::ElementMatrix H;
    const double v = element.energy.eval(0, x, nullptr, nullptr);
    const double vg = element.energy.eval(0, x, &g, nullptr);
    const double vgh = element.energy.eval(0, x, &g, &H);
    if (!std::isfinite(v)) continue;
    ++compared;
    if (v == vg && v == vgh) ++bitwise;
    worst = std::max({worst, std::abs(v - vg) / std::abs(v), std::abs(v - vgh) / std::abs(v)});
    CHECK(density_value(model, F) == density_derivatives(model, F, nullptr, nullptr));
  }
  INFO(bitwise << " of " << compared << " bitwise equal; worst relative difference " << worst);
  CHECK(compared > 2000);
  CHECK(worst <= 1e-14);
  CHECK(bitwise == compared);
}

TEST_CASE_TEMPLATE("isotropic models: rotation invariance and the SVD-free forms of P", C, ALL_CASES) {
  using Model = typename C::Model;
  constexpr int d = C::d;
  Rng rng(21 + d);
  const Model model = make_model<Model>();
  for (int k = 0; k < 100; ++k) {
    Vec<d> s;
    for (int i = 0; i < d; ++i) s[i] = rng.uniform(0.5, 1.5);
    const Mat<d> F = rng.with_singular_values<d>(s);
    const Mat<d> R = rng.rotation<d>();
    const double v = density_value(model, F);
    CHECK(density_value(model, Mat<d>(R * F)) == doctest::Approx(v).epsilon(1e-12));
    CHECK(density_value(model, Mat<d>(F * R)) == doctest::Approx(v).epsilon(1e-12));
    // Stress is rotation-equivariant: P(RF) = R P(F).
    Mat<d> P, PR;
    density_derivatives(model, F, &P, nullptr);
    density_derivatives(model, Mat<d>(R * F), &PR, nullptr);
    CHECK((PR - R * P).norm() <= 1e-10 * (1.0 + P.norm()));
  }
}
