// Max non-inverting step of triangles and tets: the determinant is ~0 at the returned step and
// positive on [0, t) (sampled densely), for random and adversarial directions (double and triple
// roots, tangential touches, degenerate leading coefficients, huge/tiny roots, rigid motions).

#include <doctest/doctest.h>

#include "isotropic_test_support.hpp"

#include <cmath>
#include <limits>
#include <string>

using namespace dd_opt::isotropic;
using iso_test::Rng;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// det(E + tQ), evaluated directly.
template <int d>
double det_at(const Mat<d>& E, const Mat<d>& Q, double t) {
  return Mat<d>(E + t * Q).determinant();
}

/// Checks the contract of max_non_inverting_step at (E, Q); `expected` (if finite) is the known
/// first root, which t must not exceed and should match closely.
template <int d>
void check_step(const Mat<d>& E, const Mat<d>& Q, const std::string& label, double expected = std::nan(""),
                double match = 1e-6) {
  const double t = max_non_inverting_step<d>(E, Q);
  const double d0 = E.determinant();
  // Scale of det's terms along the path, for the "~0" test.
  const double scale = std::pow(E.norm() + (std::isfinite(t) ? t : 1.0) * Q.norm(), d);
  INFO(label << ": t = " << t << ", det(0) = " << d0 << ", expected " << expected);
  REQUIRE(t > 0.0);
  if (std::isfinite(t)) {
    CHECK(std::abs(det_at<d>(E, Q, t)) <= 1e-9 * scale);
    // Positive (same sign as det E) on [0, t), sampled uniformly and near t.
    bool positive = true;
    for (int k = 0; k < 2000; ++k) {
      const double s = t * k / 2000.0;
      if (!(det_at<d>(E, Q, s) * d0 > 0.0)) positive = false;
    }
    for (int k = 1; k <= 40; ++k) {
      const double s = t * (1.0 - std::pow(0.5, k));
      if (!(det_at<d>(E, Q, s) * d0 > -1e-12 * scale)) positive = false;
    }
    CHECK(positive);
  } else {
    // No root: positive on a long sampled range.
    bool positive = true;
    for (int k = 0; k < 2000; ++k) {
      const double s = std::pow(10.0, -6.0 + 12.0 * k / 2000.0);
      if (!(det_at<d>(E, Q, s) * d0 > 0.0)) positive = false;
    }
    CHECK(positive);
  }
  if (!std::isnan(expected)) {
    if (std::isinf(expected)) {
      CHECK(std::isinf(t));
    } else {
      CHECK(t <= expected * (1.0 + 1e-12));
      CHECK(t >= expected * (1.0 - match));
    }
  }
}

template <int d>
Mat<d> positive_frame(Rng& rng) {
  Mat<d> E = Mat<d>::Identity() + 0.4 * rng.matrix<d>();
  if (E.determinant() < 0.0) E.col(0) *= -1.0;
  return E;
}

}  // namespace

TEST_CASE("max non-inverting step: random directions, triangles and tets") {
  Rng rng(2024);
  for (int k = 0; k < 500; ++k) {
    const Mat<2> E2 = positive_frame<2>(rng);
    check_step<2>(E2, Mat<2>(std::pow(10.0, 2.0 * rng.uniform()) * rng.matrix<2>()), "random triangle");
    const Mat<3> E3 = positive_frame<3>(rng);
    check_step<3>(E3, Mat<3>(std::pow(10.0, 2.0 * rng.uniform()) * rng.matrix<3>()), "random tet");
    // Negatively oriented frames too (the sign of det E is what is kept).
    Mat<3> N3 = E3;
    N3.col(1) *= -1.0;
    check_step<3>(N3, rng.matrix<3>(), "negatively oriented tet");
  }
}

TEST_CASE("max non-inverting step: adversarial directions") {
  Rng rng(7);
  for (int k = 0; k < 100; ++k) {
    const Mat<2> E2 = positive_frame<2>(rng);
    const Mat<3> E3 = positive_frame<3>(rng);
    const double s = std::pow(10.0, 3.0 * rng.uniform());  // root location
    // Uniform collapse x → x − t x/s: det = det E (1 − t/s)^d, a d-fold root at s.
    check_step<2>(E2, Mat<2>(-E2 / s), "triangle, double root", s, 1e-6);
    check_step<3>(E3, Mat<3>(-E3 / s), "tet, triple root", s, 1e-4);
    // Collapse of one vertex onto the opposite facet: linear det, leading coefficients exactly 0.
    Mat<2> Q2 = Mat<2>::Zero();
    Q2.col(1) = -E2.col(1) / s;
    check_step<2>(E2, Q2, "triangle, linear", s, 1e-12);
    Mat<3> Q3 = Mat<3>::Zero();
    Q3.col(2) = -E3.col(2) / s;
    check_step<3>(E3, Q3, "tet, linear", s, 1e-12);
    // Two edges collapsing: quadratic with a double root in 3D.
    Mat<3> Q3b = Mat<3>::Zero();
    Q3b.col(1) = -E3.col(1) / s;
    Q3b.col(2) = -E3.col(2) / s;
    check_step<3>(E3, Q3b, "tet, double root, cubic term 0", s, 1e-6);
    // Rigid rotation velocity: det(E + tWE) = det E · det(I + tW) > 0 — no root.
    Mat<3> W = rng.matrix<3>();
    W = (W - W.transpose()).eval();
    check_step<3>(E3, Mat<3>(W * E3), "tet, rotation velocity", kInf);
    Mat<2> W2;
    W2 << 0, -1, 1, 0;
    check_step<2>(E2, Mat<2>(W2 * E2), "triangle, rotation velocity", kInf);
    // Translation (all vertices equal velocity): Q = 0.
    check_step<3>(E3, Mat<3>::Zero(), "tet, translation", kInf);
    check_step<2>(E2, Mat<2>::Zero(), "triangle, translation", kInf);
    // Expansion: no root.
    check_step<3>(E3, Mat<3>(E3 / s), "tet, expansion", kInf);
    // Tiny cubic coefficient: Q3 plus a tiny perturbation making det Q ~ 1e-18.
    Mat<3> Qt = Q3;
    Qt += 1e-6 * rng.matrix<3>();
    check_step<3>(E3, Qt, "tet, tiny leading coefficient");
    // Very small root.
    check_step<3>(E3, Mat<3>(-E3 * 1e9), "tet, root 1e-9", 1e-9, 1e-4);
    // Tangential touch: det(E + tQ) = det E (1 − t/s)² (1 + t) with a double root at s.
    {
      const Mat<3> Qd = E3 * Vec<3>(-1.0 / s, -1.0 / s, 1.0).asDiagonal();
      check_step<3>(E3, Qd, "tet, tangential double root before a positive branch", s, 1e-6);
    }
  }
}

TEST_CASE("max non-inverting step: the polynomial solver directly") {
  CHECK(smallest_positive_root({1.0, -1.0, 0.0, 0.0}) == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(smallest_positive_root({1.0, -1.0, 0.0, 0.0}) <= 1.0);
  CHECK(smallest_positive_root({1.0, 1.0, 1.0, 1.0}) == kInf);
  CHECK(smallest_positive_root({1.0, 0.0, 0.0, 0.0}) == kInf);
  CHECK(smallest_positive_root({1.0, -3.0, 2.0, 0.0}) == doctest::Approx(0.5).epsilon(1e-14));  // (1−t)(1−2t)
  CHECK(smallest_positive_root({-1.0, 1.0, 0.0, 0.0}) == 0.0);  // already invalid
  CHECK(smallest_positive_root({0.0, 1.0, 0.0, 0.0}) == 0.0);   // degenerate start
  CHECK(smallest_positive_root({1.0, 0.0, 0.0, -1e-30}) == doctest::Approx(1e10).epsilon(1e-12));
  CHECK(smallest_positive_root({1.0, -1e12, 0.0, 0.0}) == doctest::Approx(1e-12).epsilon(1e-12));
  // (1 − t)² (1 + t) = 1 − t − t² + t³: a tangential touch at 1.
  const double touch = smallest_positive_root({1.0, -1.0, -1.0, 1.0});
  CHECK(touch <= 1.0);
  CHECK(touch >= 1.0 - 1e-6);
  // Local minimum 1e-3 above zero: no root there; the cubic stays positive.
  CHECK(smallest_positive_root({1.0 + 1e-3, -1.0, -1.0, 1.0}) == kInf);
  CHECK(smallest_positive_root({1.0, std::nan(""), 0.0, 0.0}) == 0.0);
}

TEST_CASE("max_feasible_step on SimplexEnergy elements equals the step of det F") {
  Rng rng(5);
  Eigen::MatrixXd V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixXi T(2, 4);
  T << 0, 1, 2, 3, 0, 2, 1, 3;  // the second is negatively oriented at rest
  SimplexEnergy<SymmetricDirichlet, 3> sd(V, T, SymmetricDirichlet{});
  for (int k = 0; k < 200; ++k) {
    for (int e = 0; e < 2; ++e) {
      SimplexEnergy<SymmetricDirichlet, 3>::ElementVector x, dx;
      for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = V.row(T(e, a)).transpose() + 0.05 * Vec<3>::Random();
      for (int i = 0; i < 12; ++i) dx[i] = rng.uniform();
      REQUIRE(sd.is_valid(e, x));
      const double t = sd.max_feasible_step(e, x, dx);
      const double f0 = sd.deformation_gradient(e, x).determinant();
      CHECK(f0 > 0.0);
      if (std::isfinite(t)) {
        CHECK(std::abs(sd.deformation_gradient(e, x + t * dx).determinant()) < 1e-9);
        CHECK(sd.is_valid(e, x + 0.999 * t * dx));
        CHECK(std::isfinite(sd.eval(e, x + 0.999 * t * dx, nullptr, nullptr)));
        CHECK(!sd.is_valid(e, x + 1.001 * t * dx));
        CHECK(std::isinf(sd.eval(e, x + 1.001 * t * dx, nullptr, nullptr)));
      }
    }
  }
  // Already inverted: step 0.
  SimplexEnergy<SymmetricDirichlet, 3>::ElementVector x, dx;
  for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = V.row(T(0, a)).transpose();
  x.segment<3>(9) = Vec<3>(0, 0, -1);
  dx.setOnes();
  CHECK(!sd.is_valid(0, x));
  CHECK(sd.max_feasible_step(0, x, dx) == 0.0);
}
