// Signed SVD and closed-form symmetric eigen-decomposition: orthonormality, proper rotations,
// ordering, sign convention and reconstruction on random, rotated, near-singular, exactly
// singular, repeated and inverted matrices; agreement with JacobiSVD.

#include <doctest/doctest.h>

#include "isotropic_test_support.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <string>

using namespace dd_opt::isotropic;
using iso_test::Rng;

namespace {

struct SvdStats {
  double reconstruction = 0.0;  // ‖UΣVᵀ − F‖ / ‖F‖
  double orthonormality = 0.0;  // ‖UᵀU − I‖ + ‖VᵀV − I‖
  double determinant = 0.0;     // |det U − 1| + |det V − 1|
  double sigma_vs_jacobi = 0.0; // max_i ||σ_i| − σ_i^Jacobi| / σ₀
  bool ordering = true;
  bool sign = true;
  bool values_bitwise = true;   // signed_singular_values == signed_svd().sigma
  void merge(const SvdStats& o) {
    reconstruction = std::max(reconstruction, o.reconstruction);
    orthonormality = std::max(orthonormality, o.orthonormality);
    determinant = std::max(determinant, o.determinant);
    sigma_vs_jacobi = std::max(sigma_vs_jacobi, o.sigma_vs_jacobi);
    ordering = ordering && o.ordering;
    sign = sign && o.sign;
    values_bitwise = values_bitwise && o.values_bitwise;
  }
};

template <int d>
SvdStats check_svd(const Mat<d>& F) {
  SvdStats s;
  const SignedSvd<d> r = signed_svd(F);
  const double scale = std::max(F.norm(), 1e-300);
  s.reconstruction = (r.U * r.sigma.asDiagonal() * r.V.transpose() - F).norm() / scale;
  s.orthonormality = (r.U.transpose() * r.U - Mat<d>::Identity()).norm() + (r.V.transpose() * r.V - Mat<d>::Identity()).norm();
  s.determinant = std::abs(r.U.determinant() - 1.0) + std::abs(r.V.determinant() - 1.0);
  for (int i = 0; i + 1 < d; ++i) {
    if (r.sigma[i] < 0.0) s.ordering = false;
    if (r.sigma[i] < std::abs(r.sigma[i + 1]) * (1.0 - 1e-12) - 1e-300) s.ordering = false;
  }
  const double det = F.determinant();
  // The sign of σ_last is that of det F, unless det F is at rounding level (σ_last ≈ 0).
  if (std::abs(det) > 1e-10 * std::pow(scale, d) && (r.sigma[d - 1] > 0.0) != (det > 0.0)) s.sign = false;
  Eigen::JacobiSVD<Mat<d>> jac(F);
  Vec<d> a = r.sigma.cwiseAbs();
  std::sort(a.data(), a.data() + d, std::greater<>());
  s.sigma_vs_jacobi = (a - jac.singularValues()).cwiseAbs().maxCoeff() / std::max(jac.singularValues()[0], 1e-300);
  const Vec<d> v = signed_singular_values(F);
  s.values_bitwise = (v.array() == r.sigma.array()).all();
  return s;
}

template <int d>
void require_good(const SvdStats& s, const std::string& what) {
  INFO(what << " (d = " << d << "): reconstruction " << s.reconstruction << ", orthonormality " << s.orthonormality
            << ", det " << s.determinant << ", |σ| vs Jacobi " << s.sigma_vs_jacobi);
  CHECK(s.reconstruction < 1e-12);
  CHECK(s.orthonormality < 1e-12);
  CHECK(s.determinant < 1e-12);
  CHECK(s.sigma_vs_jacobi < 1e-12);
  CHECK(s.ordering);
  CHECK(s.sign);
  CHECK(s.values_bitwise);
}

/// Runs `count` matrices from `make(rng)` through check_svd and requires the worst case good.
template <int d, class Make>
void sweep(const std::string& what, int count, Make make) {
  Rng rng(42 + d);
  SvdStats worst;
  for (int k = 0; k < count; ++k) worst.merge(check_svd<d>(make(rng)));
  require_good<d>(worst, what);
}

template <int d>
void all_families() {
  const int n = 4000;
  sweep<d>("random", n, [](Rng& r) -> Mat<d> { return r.matrix<d>(); });
  sweep<d>("random, wide range of scales", n,
           [](Rng& r) -> Mat<d> { return std::pow(10.0, 8.0 * r.uniform()) * r.matrix<d>(); });
  sweep<d>("rotations", n, [](Rng& r) -> Mat<d> { return r.rotation<d>(); });
  sweep<d>("near rotations", n, [](Rng& r) -> Mat<d> {
    return Mat<d>(r.rotation<d>() * (Mat<d>::Identity() + 1e-3 * r.matrix<d>()));
  });
  sweep<d>("inverted", n, [](Rng& r) -> Mat<d> {
    Mat<d> F = r.matrix<d>();
    if (F.determinant() > 0.0) F.col(0) *= -1.0;
    return F;
  });
  sweep<d>("improper rotations", n, [](Rng& r) -> Mat<d> {
    Mat<d> F = r.rotation<d>();
    F.col(d - 1) *= -1.0;
    return F;
  });
  sweep<d>("near singular", n, [](Rng& r) -> Mat<d> {
    Vec<d> s = Vec<d>::Constant(1.0);
    for (int i = 0; i < d; ++i) s[i] = 0.5 + r.uniform(0.0, 1.0);
    s[d - 1] = std::pow(10.0, -12.0 * r.uniform(0.0, 1.0)) * (r.uniform() > 0 ? 1.0 : -1.0);
    return r.with_singular_values<d>(s);
  });
  sweep<d>("exactly singular", n, [](Rng& r) -> Mat<d> {
    Mat<d> F = r.matrix<d>();
    F.col(d - 1) = F.col(0) * r.uniform();  // rank d−1
    return F;
  });
  sweep<d>("rank one", n, [](Rng& r) -> Mat<d> {
    Vec<d> a = r.matrix<d>().col(0), b = r.matrix<d>().col(1);
    return Mat<d>(a * b.transpose());
  });
  sweep<d>("repeated singular values", n, [](Rng& r) -> Mat<d> {
    const double a = 0.2 + r.uniform(0.0, 2.0);
    Vec<d> s = Vec<d>::Constant(a);
    if (d == 3 && r.uniform() > 0.0) s[2] = 0.2 + r.uniform(0.0, 2.0);
    if (r.uniform() > 0.5) s[d - 1] = -s[d - 1];
    return r.with_singular_values<d>(s);
  });
  sweep<d>("nearly repeated singular values", n, [](Rng& r) -> Mat<d> {
    Vec<d> s = Vec<d>::Constant(1.3);
    for (int i = 0; i < d; ++i) s[i] += std::pow(10.0, -14.0 * r.uniform(0.0, 1.0)) * r.uniform();
    return r.with_singular_values<d>(s);
  });
  sweep<d>("two tiny singular values", n, [](Rng& r) -> Mat<d> {
    Vec<d> s = Vec<d>::Constant(1e-7 * r.uniform());
    s[0] = 1.0;
    if (d == 3) s[1] = 1e-6;
    return r.with_singular_values<d>(s);
  });
}

}  // namespace

TEST_CASE("signed SVD 2x2: orthonormal proper rotations, ordering, sign, reconstruction") { all_families<2>(); }

TEST_CASE("signed SVD 3x3: orthonormal proper rotations, ordering, sign, reconstruction") { all_families<3>(); }

TEST_CASE("signed SVD: special matrices") {
  auto check3 = [](const Mat<3>& F, const Vec<3>& expected) {
    const SignedSvd<3> r = signed_svd(F);
    INFO("sigma = " << r.sigma.transpose());
    CHECK((r.sigma - expected).norm() < 1e-14);
    require_good<3>(check_svd<3>(F), "special");
  };
  check3(Mat<3>::Zero(), Vec<3>::Zero());
  check3(Mat<3>::Identity(), Vec<3>::Ones());
  check3(-Mat<3>::Identity(), Vec<3>(1, 1, -1));
  check3(Vec<3>(3, -2, 1).asDiagonal(), Vec<3>(3, 2, -1));
  check3(Vec<3>(1, 0, 0).asDiagonal(), Vec<3>(1, 0, 0));
  check3(Vec<3>(0, 0, 2).asDiagonal(), Vec<3>(2, 0, 0));
  check3(1e-200 * Mat<3>::Identity(), Vec<3>::Constant(1e-200));
  check3(1e150 * Mat<3>::Identity(), Vec<3>::Constant(1e150));
  auto check2 = [](const Mat<2>& F, const Vec<2>& expected) {
    const SignedSvd<2> r = signed_svd(F);
    INFO("sigma = " << r.sigma.transpose());
    CHECK((r.sigma - expected).norm() < 1e-14 * std::max(1.0, expected.norm()));
    require_good<2>(check_svd<2>(F), "special");
  };
  check2(Mat<2>::Zero(), Vec<2>::Zero());
  check2(Mat<2>::Identity(), Vec<2>::Ones());
  check2(-Mat<2>::Identity(), Vec<2>(1, 1));  // a rotation by π
  check2(Vec<2>(1, -1).asDiagonal(), Vec<2>(1, -1));
  check2(Vec<2>(0, 2).asDiagonal(), Vec<2>(2, 0));
  check2(Vec<2>(1e-200, 1e-200).asDiagonal(), Vec<2>(1e-200, 1e-200));
}

TEST_CASE("signed SVD: small singular values keep relative accuracy (via det F)") {
  Rng rng(7);
  for (int k = 0; k < 1000; ++k) {
    const double tiny = std::pow(10.0, -2.0 - 10.0 * rng.uniform(0.0, 1.0));
    const Vec<3> s(1.5, 0.8, tiny);
    const Vec<3> sigma = signed_singular_values(rng.with_singular_values<3>(s));
    CHECK(std::abs(sigma[2] - tiny) <= 1e-15 * 1.5 + 1e-12 * tiny);
    const Vec<2> s2(1.5, -tiny);
    const Vec<2> sigma2 = signed_singular_values(rng.with_singular_values<2>(s2));
    CHECK(std::abs(sigma2[1] + tiny) <= 1e-15 * 1.5 + 1e-12 * tiny);
  }
}

TEST_CASE("symmetric eigen 3x3: accuracy on random, clustered and indefinite matrices") {
  Rng rng(3);
  double worst_residual = 0.0, worst_orth = 0.0, worst_values = 0.0;
  for (int k = 0; k < 20000; ++k) {
    Vec<3> lam;
    switch (k % 5) {
      case 0: lam = Vec<3>(rng.uniform(), rng.uniform(), rng.uniform()); break;
      case 1: lam = Vec<3>::Constant(2.0) + 1e-9 * Vec<3>(rng.uniform(), rng.uniform(), rng.uniform()); break;
      case 2: lam = Vec<3>(1.0, 1.0 + 1e-12 * rng.uniform(), -3.0); break;
      case 3: lam = Vec<3>(1e8, 1.0, 1e-8); break;
      default: lam = Vec<3>(5.0, 5.0, 5.0); break;
    }
    const Mat<3> Q = rng.rotation<3>();
    const Mat<3> A = Q * lam.asDiagonal() * Q.transpose();
    const SymmetricEigen<3> eig = symmetric_eigen(A);
    const double scale = A.norm();
    worst_residual = std::max(worst_residual, (A * eig.vectors - eig.vectors * eig.values.asDiagonal()).norm() / scale);
    worst_orth = std::max(worst_orth, (eig.vectors.transpose() * eig.vectors - Mat<3>::Identity()).norm() +
                                          std::abs(eig.vectors.determinant() - 1.0));
    std::sort(lam.data(), lam.data() + 3, std::greater<>());
    worst_values = std::max(worst_values, (eig.values - lam).cwiseAbs().maxCoeff() / scale);
    CHECK(eig.values[0] >= eig.values[1]);
    CHECK(eig.values[1] >= eig.values[2]);
    CHECK((symmetric_eigenvalues(A).array() == eig.values.array()).all());
  }
  INFO("residual " << worst_residual << ", orthonormality " << worst_orth << ", values " << worst_values);
  CHECK(worst_residual < 1e-14);
  CHECK(worst_orth < 1e-14);
  CHECK(worst_values < 1e-14);
}

TEST_CASE("symmetric eigen 2x2") {
  Rng rng(4);
  for (int k = 0; k < 2000; ++k) {
    Mat<2> A = rng.matrix<2>();
    A = (A + A.transpose()).eval();
    if (k % 3 == 0) A = Mat<2>::Identity() * rng.uniform();
    const SymmetricEigen<2> eig = symmetric_eigen(A);
    CHECK((A * eig.vectors - eig.vectors * eig.values.asDiagonal()).norm() <= 1e-15 * (1.0 + A.norm()));
    CHECK(std::abs(eig.vectors.determinant() - 1.0) < 1e-15);
    CHECK(eig.values[0] >= eig.values[1]);
    CHECK((symmetric_eigenvalues(A).array() == eig.values.array()).all());
  }
}
