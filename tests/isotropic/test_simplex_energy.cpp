// SimplexEnergy as a dd_opt::ElementEnergy: concepts, construction from a rest mesh and from
// per-element D_m, |det D_m| weights, scale, per-element models, errors, and assembly through
// ElementObjective (global gradient against finite differences, PSD Hessian, translation
// invariance).

#include <doctest/doctest.h>

#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "isotropic_test_support.hpp"

#include <Eigen/SVD>

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

using namespace dd_opt::isotropic;
using iso_test::Rng;

static_assert(dd_opt::ElementEnergy<SimplexEnergy<FixedCorotational, 3>>);
static_assert(dd_opt::ElementEnergy<SimplexEnergy<SymmetricDirichlet, 2>>);
static_assert(dd_opt::HasExactHessian<SimplexEnergy<StableNeoHookean, 2>>);
static_assert(dd_opt::HasValidity<SimplexEnergy<Arap, 3>>);
static_assert(dd_opt::HasMaxFeasibleStep<SimplexEnergy<SymmetricDirichlet, 3>>);
static_assert(dd_opt::HasMaxFeasibleStep<SimplexEnergy<Conformal, 2>>);
static_assert(!dd_opt::HasMaxFeasibleStep<SimplexEnergy<FixedCorotational, 3>>);
static_assert(!dd_opt::HasMaxFeasibleStep<SimplexEnergy<Arap, 2>>);
static_assert(SimplexEnergy<Mips, 3>::kNodes == 4 && SimplexEnergy<Mips, 3>::kDofsPerNode == 3);
static_assert(SimplexEnergy<Mips, 2>::kNodes == 3 && SimplexEnergy<Mips, 2>::kDofsPerNode == 2);
static_assert(IsotropicModel<Conformal, 2> && !IsotropicModel<Conformal, 3>);

namespace {

/// A structured tet mesh of an nx×ny×nz box (6 tets per cell), every third one reversed.
struct BoxMesh {
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  BoxMesh(int nx, int ny, int nz) {
    V.resize((nx + 1) * (ny + 1) * (nz + 1), 3);
    auto id = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
    for (int k = 0; k <= nz; ++k)
      for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) V.row(id(i, j, k)) << 0.5 * i, 0.4 * j, 0.3 * k;
    std::vector<std::array<int, 4>> tets;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          const int c[8] = {id(i, j, k),     id(i + 1, j, k),     id(i + 1, j + 1, k),     id(i, j + 1, k),
                            id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
          const int t6[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6}, {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
          for (const auto& t : t6) {
            tets.push_back({c[t[0]], c[t[1]], c[t[2]], c[t[3]]});
            if (tets.size() % 3 == 0) std::swap(tets.back()[1], tets.back()[2]);  // some reversed
          }
        }
    T.resize(static_cast<Eigen::Index>(tets.size()), 4);
    for (std::size_t e = 0; e < tets.size(); ++e)
      for (int a = 0; a < 4; ++a) T(static_cast<Eigen::Index>(e), a) = tets[e][a];
  }
};

}  // namespace

TEST_CASE("SimplexEnergy: rest mesh construction, |det| weights, F = I at rest for either orientation") {
  BoxMesh mesh(2, 2, 1);
  SimplexEnergy<FixedCorotational, 3> energy(mesh.V, mesh.T, FixedCorotational{1.0, 2.0});
  REQUIRE(energy.num_elements() == 24);
  double total = 0.0;
  int negative = 0;
  for (dd_opt::Index e = 0; e < energy.num_elements(); ++e) {
    CHECK(energy.rest_volume(e) > 0.0);
    total += energy.rest_volume(e);
    if (energy.rest_edge_inverse(e).determinant() < 0.0) ++negative;
    const auto x = dd_opt::gather_element(energy, e, Eigen::Map<const Eigen::VectorXd>(
                                                         Eigen::MatrixXd(mesh.V.transpose()).data(), mesh.V.size()));
    CHECK((energy.deformation_gradient(e, x) - Mat<3>::Identity()).norm() < 1e-13);
    CHECK(energy.eval(e, x, nullptr, nullptr) == doctest::Approx(0.0).scale(1.0));
  }
  CHECK(negative > 0);  // the 6-tet split has both orientations
  CHECK(total == doctest::Approx(1.0 * 0.8 * 0.3));
  CHECK(energy.uniform_model());
  energy.set_scale(0.25);
  CHECK(energy.weight(3) == doctest::Approx(0.25 * energy.rest_volume(3)));
  CHECK_THROWS_AS(energy.set_scale(-1.0), std::invalid_argument);
}

TEST_CASE("SimplexEnergy: scale multiplies value, gradient and Hessian") {
  Rng rng(3);
  Eigen::MatrixXd V(3, 2);
  V << 0, 0, 2, 0, 0.5, 1.5;
  Eigen::MatrixXi T(1, 3);
  T << 0, 2, 1;  // negatively oriented
  SimplexEnergy<StableNeoHookean, 2> a(V, T, StableNeoHookean::from_lame(1.0, 3.0));
  SimplexEnergy<StableNeoHookean, 2> b = a;
  b.set_scale(0.01);
  CHECK(a.rest_volume(0) == doctest::Approx(1.5));
  SimplexEnergy<StableNeoHookean, 2>::ElementVector x, ga, gb;
  SimplexEnergy<StableNeoHookean, 2>::ElementMatrix Ha, Hb;
  for (int i = 0; i < 6; ++i) x[i] = rng.uniform();
  const double va = a.eval(0, x, &ga, &Ha), vb = b.eval(0, x, &gb, &Hb);
  CHECK(vb == doctest::Approx(0.01 * va));
  CHECK((gb - 0.01 * ga).norm() <= 1e-14 * ga.norm());
  CHECK((Hb - 0.01 * Ha).norm() <= 1e-14 * Ha.norm());
}

TEST_CASE("SimplexEnergy: per-element D_m and weights (UV-style), per-element models") {
  Rng rng(11);
  const int m = 5;
  std::vector<std::array<dd_opt::Index, 3>> tris;
  std::vector<Mat<2>> Dm;
  std::vector<double> w;
  std::vector<FixedCorotational> models;
  for (int e = 0; e < m; ++e) {
    tris.push_back({e, e + 1, e + 2});
    Mat<2> D = Mat<2>::Identity() + 0.2 * rng.matrix<2>();
    Dm.push_back(D);
    w.push_back(0.5 * std::abs(D.determinant()));
    models.push_back(FixedCorotational{1.0 + e, 2.0 * e});
  }
  SimplexEnergy<FixedCorotational, 2> energy(tris, Dm, w, models);
  CHECK(!energy.uniform_model());
  CHECK(energy.model(3).mu == 4.0);
  for (int e = 0; e < m; ++e) {
    CHECK(energy.rest_volume(e) == w[e]);
    CHECK((energy.rest_edge_inverse(e) * Dm[e] - Mat<2>::Identity()).norm() < 1e-13);
    SimplexEnergy<FixedCorotational, 2>::ElementVector x;
    for (int i = 0; i < 6; ++i) x[i] = rng.uniform();
    const auto report = dd_opt::check_element_derivatives(energy, e, x);
    INFO(report.message);
    CHECK(report.ok());
    // The value is w_e Ψ(F) with that element's model.
    CHECK(energy.eval(e, x, nullptr, nullptr) ==
          doctest::Approx(w[e] * density_value(models[e], energy.deformation_gradient(e, x))));
  }
  // Errors.
  using E2 = SimplexEnergy<FixedCorotational, 2>;
  const std::vector<double> short_w(m - 1, 1.0);
  CHECK_THROWS_AS(E2(tris, Dm, short_w, models[0]), std::invalid_argument);
  std::vector<Mat<2>> bad = Dm;
  bad[2].col(1) = bad[2].col(0);
  CHECK_THROWS_WITH_AS(E2(tris, bad, w, models[0]), doctest::Contains("element 2"), std::invalid_argument);
  std::vector<double> negw = w;
  negw[1] = -1.0;
  CHECK_THROWS_AS(E2(tris, Dm, negw, models[0]), std::invalid_argument);
  const std::vector<FixedCorotational> two_models(2);
  CHECK_THROWS_AS(E2(tris, Dm, w, two_models), std::invalid_argument);
}

TEST_CASE("SimplexEnergy: rest mesh errors") {
  Eigen::MatrixXd V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixXi T(1, 4);
  T << 0, 1, 2, 3;
  using E3 = SimplexEnergy<Arap, 3>;
  CHECK_NOTHROW(E3(V, T, Arap{}));
  Eigen::MatrixXi Tbad = T;
  Tbad(0, 3) = 4;
  CHECK_THROWS_WITH_AS(E3(V, Tbad, Arap{}), doctest::Contains("vertex 4"), std::invalid_argument);
  Eigen::MatrixXd Vflat = V;
  Vflat(3, 2) = 0.0;  // all four in a plane
  CHECK_THROWS_WITH_AS(E3(Vflat, T, Arap{}), doctest::Contains("degenerate"), std::invalid_argument);
  CHECK_THROWS_AS(E3(Eigen::MatrixXd(V.leftCols(2)), T, Arap{}), std::invalid_argument);
  CHECK_THROWS_AS(E3(V, Eigen::MatrixXi(T.leftCols(3)), Arap{}), std::invalid_argument);
}

TEST_CASE("SimplexEnergy in ElementObjective: gradient, PSD Hessian, translation invariance") {
  Rng rng(17);
  BoxMesh mesh(3, 2, 2);
  const LameParameters lame = lame_from_young_poisson(1e3, 0.4);
  SimplexEnergy<FixedCorotational, 3> fcr(mesh.V, mesh.T, FixedCorotational{lame.mu, lame.lambda});
  fcr.set_scale(0.5);
  const dd_opt::Index n = static_cast<dd_opt::Index>(mesh.V.rows());
  dd_opt::ElementObjective objective(n, fcr);
  dd_opt::Vector x(3 * n);
  for (dd_opt::Index v = 0; v < n; ++v)
    x.segment<3>(3 * v) = mesh.V.row(v).transpose() + 0.05 * Vec<3>(rng.uniform(), rng.uniform(), rng.uniform());
  CHECK(dd_opt::check_objective_gradient(objective, x).ok());
  dd_opt::Vector g;
  dd_opt::SparseMatrix H;
  const double f = objective.value_gradient_hessian(x, g, H);
  CHECK(f == doctest::Approx(objective.value(x)));
  const Eigen::MatrixXd Hd = Eigen::MatrixXd(dd_opt::symmetric_from_lower(H));
  const Eigen::VectorXd eig = dd_opt::symmetric_eigen(Hd, false).values;
  CHECK(eig.minCoeff() >= -1e-10 * eig.maxCoeff());
  // Translations are in the kernel of the Hessian and leave the energy unchanged.
  for (int k = 0; k < 3; ++k) {
    dd_opt::Vector t = dd_opt::Vector::Zero(3 * n);
    for (dd_opt::Index v = 0; v < n; ++v) t[3 * v + k] = 1.0;
    CHECK((Hd * t).norm() <= 1e-10 * Hd.norm());
    CHECK(objective.value(x + 0.3 * t) == doctest::Approx(f).epsilon(1e-12));
    CHECK(std::abs(g.dot(t)) <= 1e-10 * g.norm() * t.norm());
  }
  // Per-element finite differences of every element.
  const auto report = dd_opt::check_energy_derivatives(fcr, x);
  INFO(report.message);
  CHECK(report.ok());
}

TEST_CASE("SimplexEnergy with the secant Hessian: PSD, translation kernel, same value and gradient") {
  Rng rng(23);
  BoxMesh mesh(2, 2, 2);
  SimplexEnergy<SymmetricDirichlet, 3> secant(mesh.V, mesh.T, SymmetricDirichlet{});
  const SimplexEnergy<SymmetricDirichlet, 3> projected = secant;
  secant.set_hessian_projection(Projection::kSecant);
  CHECK(secant.hessian_projection() == Projection::kSecant);
  CHECK_THROWS_AS(secant.set_hessian_projection(Projection::kNone), std::invalid_argument);
  const dd_opt::Index n = static_cast<dd_opt::Index>(mesh.V.rows());
  dd_opt::ElementObjective a(n, secant), b(n, projected);
  dd_opt::Vector x(3 * n);
  for (dd_opt::Index v = 0; v < n; ++v)
    x.segment<3>(3 * v) = mesh.V.row(v).transpose() + 0.05 * Vec<3>(rng.uniform(), rng.uniform(), rng.uniform());
  dd_opt::Vector ga, gb;
  dd_opt::SparseMatrix Ha, Hb;
  CHECK(a.value_gradient_hessian(x, ga, Ha) == b.value_gradient_hessian(x, gb, Hb));
  CHECK((ga - gb).norm() == 0.0);
  const Eigen::MatrixXd Hd = Eigen::MatrixXd(dd_opt::symmetric_from_lower(Ha));
  CHECK((Hd - Eigen::MatrixXd(dd_opt::symmetric_from_lower(Hb))).norm() > 1e-6 * Hd.norm());
  const Eigen::VectorXd eig = dd_opt::symmetric_eigen(Hd, false).values;
  CHECK(eig.minCoeff() >= -1e-10 * eig.maxCoeff());
  for (int k = 0; k < 3; ++k) {
    dd_opt::Vector t = dd_opt::Vector::Zero(3 * n);
    for (dd_opt::Index v = 0; v < n; ++v) t[3 * v + k] = 1.0;
    CHECK((Hd * t).norm() <= 1e-10 * Hd.norm());
  }
}

TEST_CASE("SimplexEnergy with a barrier model in ElementObjective: feasible step and +inf outside") {
  Rng rng(23);
  BoxMesh mesh(2, 1, 1);
  SimplexEnergy<SymmetricDirichlet, 3> sd(mesh.V, mesh.T, SymmetricDirichlet{});
  const dd_opt::Index n = static_cast<dd_opt::Index>(mesh.V.rows());
  dd_opt::ElementObjective objective(n, sd);
  dd_opt::Vector x(3 * n), dx(3 * n);
  for (dd_opt::Index v = 0; v < n; ++v) x.segment<3>(3 * v) = mesh.V.row(v).transpose();
  for (int i = 0; i < dx.size(); ++i) dx[i] = rng.uniform();
  CHECK(objective.value(x) == doctest::Approx(6.0 * 1.0 * 0.4 * 0.3));
  const double t = objective.max_feasible_step(x, dx);
  REQUIRE(std::isfinite(t));
  CHECK(std::isfinite(objective.value(x + 0.99 * t * dx)));
  CHECK(std::isinf(objective.value(x + 1.01 * t * dx)));
}

namespace {
template <class Model, int d>
void check_collapsed(const Model& model) {
  Rng rng(41);
  const auto element = iso_test::OneElement<Model, d>::make(model, rng);
  std::vector<Mat<d>> Fs;
  Fs.push_back(Mat<d>::Zero());                              // all nodes at one point
  Vec<d> line = Vec<d>::Zero();
  line[0] = 1.0;
  Fs.push_back(Mat<d>(line.asDiagonal()));  // collapsed onto a line
  Vec<d> s = Vec<d>::Constant(0.8);
  s[d - 1] = 0.0;
  Fs.push_back(rng.with_singular_values<d>(s));  // flat (rank d−1)
  s[d - 1] = -1e-12;
  Fs.push_back(rng.with_singular_values<d>(s));  // barely inverted
  s = Vec<d>::Constant(1.0);
  s[d - 1] = -1.0;
  Fs.push_back(rng.with_singular_values<d>(s));  // mirrored: σ_i + σ_last = 0 (DOT's guard)
  for (const Mat<d>& F : Fs) {
    const auto x = element.dofs(F);
    typename SimplexEnergy<Model, d>::ElementVector g;
    typename SimplexEnergy<Model, d>::ElementMatrix H, He;
    const double v = element.energy.eval(0, x, &g, &H);
    element.energy.exact_hessian(0, x, He);
    INFO("F =\n" << F);
    CHECK(std::isfinite(v));
    CHECK(g.allFinite());
    CHECK(H.allFinite());
    CHECK(He.allFinite());
    CHECK(v == element.energy.eval(0, x, nullptr, nullptr));
    const Eigen::VectorXd eig = dd_opt::symmetric_eigen(H, false).values;
    CHECK(eig.minCoeff() >= -1e-12 * std::max(1.0, H.norm()));
  }
}
}  // namespace

TEST_CASE("SimplexEnergy: collapsed, flat and mirrored elements stay finite for non-barrier models") {
  check_collapsed<FixedCorotational, 3>(FixedCorotational{1.0, 4.0});
  check_collapsed<FixedCorotational, 2>(FixedCorotational{1.0, 4.0});
  check_collapsed<StableNeoHookean, 3>(StableNeoHookean::from_lame(1.0, 4.0));
  check_collapsed<StableNeoHookean, 2>(StableNeoHookean::from_lame(1.0, 4.0));
  check_collapsed<Arap, 3>(Arap{});
  check_collapsed<Arap, 2>(Arap{});
}

TEST_CASE("SimplexEnergy 2D mesh in ElementObjective (triangles, both orientations)") {
  // A 4×3 grid of squares, each split into two triangles; every other square reversed.
  const int nx = 4, ny = 3;
  Eigen::MatrixXd V((nx + 1) * (ny + 1), 2);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) V.row(j * (nx + 1) + i) << 0.25 * i, 0.3 * j;
  Eigen::MatrixXi T(2 * nx * ny, 3);
  int t = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      if ((i + j) % 2) {
        T.row(t++) << a, b, c;
        T.row(t++) << a, c, d;
      } else {
        T.row(t++) << a, c, b;
        T.row(t++) << a, d, c;
      }
    }
  SimplexEnergy<SymmetricDirichlet, 2> sd(V, T, SymmetricDirichlet{});
  double area = 0.0;
  for (dd_opt::Index e = 0; e < sd.num_elements(); ++e) area += sd.rest_volume(e);
  CHECK(area == doctest::Approx(1.0 * 0.9));
  const dd_opt::Index n = static_cast<dd_opt::Index>(V.rows());
  dd_opt::ElementObjective objective(n, sd);
  dd_opt::Vector x(2 * n);
  Rng rng(2);
  for (dd_opt::Index v = 0; v < n; ++v) x.segment<2>(2 * v) = V.row(v).transpose();
  CHECK(objective.value(x) == doctest::Approx(4.0 * 0.9));
  for (dd_opt::Index v = 0; v < n; ++v) x.segment<2>(2 * v) += 0.02 * Vec<2>(rng.uniform(), rng.uniform());
  CHECK(dd_opt::check_objective_gradient(objective, x).ok());
  const auto report = dd_opt::check_energy_derivatives(sd, x);
  INFO(report.message);
  CHECK(report.ok());
}

namespace {
/// det F and its gradient from `domain_constraint` against F itself and central differences,
/// at positive, inverted and flat F.
template <int d>
void check_domain_constraint() {
  Rng rng(59);
  const auto element = iso_test::OneElement<SymmetricDirichlet, d>::make(SymmetricDirichlet{}, rng);
  using V = typename SimplexEnergy<SymmetricDirichlet, d>::ElementVector;
  Vec<d> flat = Vec<d>::Constant(0.9);
  flat[d - 1] = 0.0;
  Vec<d> inverted = Vec<d>::Constant(1.1);
  inverted[0] = -0.7;
  for (const Mat<d>& F : {Mat<d>(rng.matrix<d>() + Mat<d>::Identity()), rng.with_singular_values<d>(flat),
                          rng.with_singular_values<d>(inverted)}) {
    INFO("F =\n" << F);
    const V x = element.dofs(F);
    V g;
    const double c = element.energy.domain_constraint(0, x, &g);
    CHECK(c == doctest::Approx(F.determinant()).epsilon(1e-12));
    CHECK(element.energy.domain_constraint(0, x, nullptr) == c);
    for (int i = 0; i < x.size(); ++i) {
      const double h = 1e-6;
      V xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const double fd = (element.energy.domain_constraint(0, xp, nullptr) - element.energy.domain_constraint(0, xm, nullptr)) / (2 * h);
      CHECK(g[i] == doctest::Approx(fd).epsilon(1e-7).scale(1.0));
    }
  }
}
}  // namespace

static_assert(dd_opt::HasDomainConstraint<SimplexEnergy<SymmetricDirichlet, 2>>);
static_assert(!dd_opt::HasDomainConstraint<SimplexEnergy<Arap, 3>>);

TEST_CASE("SimplexEnergy: the domain constraint of a barrier model is det F, with its exact gradient") {
  check_domain_constraint<2>();
  check_domain_constraint<3>();
}

TEST_CASE("ElementObjective::domain_constraints stacks every element's det F and gradient, zero at fixed DOFs") {
  BoxMesh mesh(2, 1, 1);
  Rng rng(61);
  SimplexEnergy<SymmetricDirichlet, 3> sd(mesh.V, mesh.T, SymmetricDirichlet{});
  const dd_opt::Index n = static_cast<dd_opt::Index>(mesh.V.rows());
  dd_opt::ElementObjective objective(n, sd);
  std::vector<std::uint8_t> fixed(static_cast<std::size_t>(3 * n), 0);
  fixed[0] = fixed[4] = 1;
  objective.set_fixed_dofs(fixed);
  dd_opt::Vector x(3 * n);
  for (dd_opt::Index v = 0; v < n; ++v) x.segment<3>(3 * v) = mesh.V.row(v).transpose() + 0.05 * Vec<3>(rng.uniform(), rng.uniform(), rng.uniform());
  dd_opt::DomainConstraints c;
  objective.domain_constraints(x, c);
  REQUIRE(c.values.size() == sd.num_elements());
  REQUIRE(c.jacobian_transpose.rows() == 3 * n);
  REQUIRE(c.jacobian_transpose.cols() == sd.num_elements());
  const Eigen::MatrixXd J = Eigen::MatrixXd(c.jacobian_transpose);
  for (dd_opt::Index e = 0; e < sd.num_elements(); ++e) {
    const auto local = dd_opt::gather_element(sd, e, x);
    typename SimplexEnergy<SymmetricDirichlet, 3>::ElementVector g;
    CHECK(c.values[e] == sd.domain_constraint(e, local, &g));
    const auto nodes = sd.element_nodes(e);
    dd_opt::Vector expected = dd_opt::Vector::Zero(3 * n);
    for (int a = 0; a < 4; ++a)
      for (int k = 0; k < 3; ++k)
        if (!fixed[nodes[a] * 3 + k]) expected[nodes[a] * 3 + k] = g[3 * a + k];
    CHECK((J.col(e) - expected).norm() == 0.0);
  }
}

namespace {
/// SLIM's surrogate Hessian of one element at a random F: its Newton step from x lands on the
/// surrogate's minimizer x_R (D_s = R D_m, R the polar rotation of F), i.e. H (x − x_R) = g, the
/// energy's own gradient; it is PSD with the translations as kernel; for ARAP (c ≡ 2) it is
/// 2 w (GGᵀ ⊗ I), the local-global Laplacian.
template <class Model, int d>
void check_slim_hessian(const Model& model) {
  Rng rng(67);
  auto element = iso_test::OneElement<Model, d>::make(model, rng);
  element.energy.set_hessian_projection(Projection::kSlim);
  using V = typename SimplexEnergy<Model, d>::ElementVector;
  using M = typename SimplexEnergy<Model, d>::ElementMatrix;
  Vec<d> s;
  for (int k = 0; k < d; ++k) s[k] = 0.6 + 0.25 * k;
  const Mat<d> F = rng.with_singular_values<d>(s);
  const V x = element.dofs(F);
  V g;
  M H;
  element.energy.eval(0, x, &g, &H);
  Eigen::JacobiSVD<Mat<d>> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat<d> R = svd.matrixU() * svd.matrixV().transpose();
  REQUIRE(R.determinant() > 0.0);
  const V x_R = element.dofs(R);
  CHECK((H * (x - x_R) - g).norm() <= 1e-10 * g.norm());
  const Eigen::VectorXd eig = dd_opt::symmetric_eigen(H, false).values;
  CHECK(eig.minCoeff() >= -1e-12 * eig.maxCoeff());
  CHECK(eig(d) > 1e-8 * eig.maxCoeff());  // only the d translations vanish
  for (int k = 0; k < d; ++k) {
    V t = V::Zero();
    for (int a = 0; a <= d; ++a) t[a * d + k] = 1.0;
    CHECK((H * t).norm() <= 1e-12 * H.norm());
  }
}
}  // namespace

TEST_CASE("SimplexEnergy with SLIM's surrogate Hessian: its Newton step reaches the surrogate's minimizer") {
  check_slim_hessian<SymmetricDirichlet, 2>(SymmetricDirichlet{});
  check_slim_hessian<SymmetricDirichlet, 3>(SymmetricDirichlet{});
  check_slim_hessian<Arap, 2>(Arap{});
  check_slim_hessian<Arap, 3>(Arap{});
  // ARAP: c ≡ 2, so the surrogate Hessian is the rest Laplacian 2 w GGᵀ per coordinate at any F.
  Rng rng(71);
  auto element = iso_test::OneElement<Arap, 2>::make(Arap{}, rng);
  element.energy.set_hessian_projection(Projection::kSlim);
  typename SimplexEnergy<Arap, 2>::ElementMatrix H0, H1;
  typename SimplexEnergy<Arap, 2>::ElementVector g;
  element.energy.eval(0, element.dofs(Mat<2>::Identity()), &g, &H0);
  element.energy.eval(0, element.dofs(rng.with_singular_values<2>(Vec<2>(0.5, 1.7))), &g, &H1);
  CHECK((H0 - H1).norm() <= 1e-12 * H0.norm());
}
