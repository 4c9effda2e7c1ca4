// DOT's subdomain matrices on 3D tets with 3 DOFs per node, on the elastodynamics time-step
// objective (inertia + h² FCR): each is the principal submatrix of the global lagged Hessian and
// equals an independent assembly of the element Hessians touching it; the decomposed operator is
// symmetric positive definite on the free DOFs.
#include <doctest/doctest.h>

#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "dd_opt/elastodynamics/masses.hpp"
#include "dd_opt/elastodynamics/admm_pd.hpp"
#include "dd_opt/elastodynamics/simulate.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>

using namespace dd_opt;
using namespace dd_opt::elastodynamics;

namespace {

/// nx × ny × nz unit cubes, each split into the 6 tets of its Kuhn triangulation, positively
/// oriented.
void box_tets(int nx, int ny, int nz, Eigen::MatrixXd& V, Eigen::MatrixXi& T) {
  auto id = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
  V.resize((nx + 1) * (ny + 1) * (nz + 1), 3);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) V.row(id(i, j, k)) << i, j, k;
  T.resize(6 * nx * ny * nz, 4);
  int t = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        std::array<int, 3> axes{0, 1, 2};
        do {
          std::array<int, 3> p{i, j, k};
          std::array<int, 4> tet;
          tet[0] = id(p[0], p[1], p[2]);
          for (int s = 0; s < 3; ++s) {
            ++p[axes[s]];
            tet[s + 1] = id(p[0], p[1], p[2]);
          }
          Eigen::Matrix3d D;
          for (int c = 0; c < 3; ++c) D.col(c) = (V.row(tet[c + 1]) - V.row(tet[0])).transpose();
          if (D.determinant() < 0) std::swap(tet[2], tet[3]);
          T.row(t++) << tet[0], tet[1], tet[2], tet[3];
        } while (std::next_permutation(axes.begin(), axes.end()));
      }
}

}  // namespace

TEST_CASE("3D tets, 3 DOFs per node: DOT's subdomain matrices of the time-step Hessian are its principal submatrices") {
  using Model = isotropic::FixedCorotational;
  Eigen::MatrixXd V;
  Eigen::MatrixXi T;
  box_tets(4, 2, 2, V, T);
  V *= 0.25;
  const Index n = static_cast<Index>(V.rows());
  const isotropic::LameParameters lame = isotropic::lame_from_young_poisson(1e4, 0.4);
  const double h = 0.025;
  const Eigen::VectorXd masses = lumped_masses(V, T, 1000.0);
  // A twisted, stretched state with some noise, and its predictor; the x = 0 face fixed.
  Eigen::VectorXd x(3 * n), x_tilde(3 * n);
  std::vector<std::uint8_t> fixed(3 * n, 0);
  for (Index v = 0; v < n; ++v) {
    const double a = 0.6 * V(v, 0), c = std::cos(a), s = std::sin(a);
    const double y = V(v, 1) - 0.25, z = V(v, 2) - 0.25;
    x.segment<3>(3 * v) << 1.2 * V(v, 0), 0.25 + c * y - s * z, 0.25 + s * y + c * z;
    for (int k = 0; k < 3; ++k) x[3 * v + k] += 0.01 * std::sin(1.7 * (3 * v + k));
    x_tilde.segment<3>(3 * v) = V.row(v).transpose() + Eigen::Vector3d(0.0, -0.01, 0.0);
    if (V(v, 0) == 0.0) {
      for (int k = 0; k < 3; ++k) fixed[3 * v + k] = 1;
      x.segment<3>(3 * v) = V.row(v).transpose();
    }
  }
  TimeStepObjective<Model, 3> objective(
      n, NodalQuadratic<3>(std::vector<double>(masses.data(), masses.data() + n), x_tilde),
      isotropic::SimplexEnergy<Model, 3>(V, T, Model{lame.mu, lame.lambda}));
  objective.set_weight(1, h * h);
  objective.set_fixed_dofs(fixed);
  Vector g;
  SparseMatrix H;
  objective.value_gradient_hessian(x, g, H);
  const Eigen::MatrixXd full = Eigen::MatrixXd(symmetric_from_lower(H));
  const auto& elastic = objective.term<1>();
  const ElementIncidence inc = incidence_of(elastic, n);
  const Index parts = 3;
  const Decomposition d = Decomposition::overlapping(inc, MetisPartitioner().partition_elements(inc, parts), parts, 3);
  REQUIRE(d.num_subdomains() == parts);
  REQUIRE(d.num_interface_nodes() > 0);
  SubdomainMatrices sub(objective.hessian_pattern(), d);
  sub.gather_all(H);
  for (Index s = 0; s < d.num_subdomains(); ++s) {
    CAPTURE(s);
    const auto& dofs = d.subdomains[s].dofs;
    REQUIRE(dofs.size() % 3 == 0);
    const Eigen::MatrixXd local = Eigen::MatrixXd(symmetric_from_lower(sub.matrix(s)));
    REQUIRE(local.rows() == static_cast<Eigen::Index>(dofs.size()));
    for (size_t i = 0; i < dofs.size(); ++i)
      for (size_t j = 0; j < dofs.size(); ++j) CHECK(local(i, j) == full(dofs[i], dofs[j]));
    // Independently: h² × the PSD element Hessians of every tet touching the subdomain, restricted
    // to its DOFs, plus the lumped masses; identity rows and columns on fixed DOFs.
    std::vector<Index> pos(3 * n, -1);
    for (size_t k = 0; k < dofs.size(); ++k) pos[dofs[k]] = Index(k);
    Eigen::MatrixXd ref = Eigen::MatrixXd::Zero(dofs.size(), dofs.size());
    for (Index e = 0; e < elastic.num_elements(); ++e) {
      LocalMatrix<4, 3> He;
      elastic.eval(e, gather_element(elastic, e, x), nullptr, &He);
      const auto nd = elastic.element_nodes(e);
      for (int a = 0; a < 12; ++a)
        for (int b = 0; b < 12; ++b) {
          const Index ga = nd[a / 3] * 3 + a % 3, gb = nd[b / 3] * 3 + b % 3;
          if (pos[ga] >= 0 && pos[gb] >= 0) ref(pos[ga], pos[gb]) += h * h * He(a, b);
        }
    }
    for (size_t k = 0; k < dofs.size(); ++k) ref(k, k) += masses[dofs[k] / 3];
    for (size_t i = 0; i < dofs.size(); ++i)
      for (size_t j = 0; j < dofs.size(); ++j)
        if (fixed[dofs[i]] || fixed[dofs[j]]) ref(i, j) = (i == j) ? 1.0 : 0.0;
    CHECK((ref - local).norm() <= 1e-12 * ref.norm());
  }

  // The decomposed operator (METIS, 3 subdomains) on the free DOFs, from unit vectors: symmetric
  // and positive definite, zero on fixed DOFs.
  DecomposedInverseOptions options;
  options.merge = MergeWeighting::kSymmetric;
  auto op = make_dot_operator(objective, elastic, MetisPartitioner(), PartCount{parts}, options);
  PhaseTimes t;
  REQUIRE(op.refresh(objective, x, t) == LinearSolverStatus::kSuccess);
  std::vector<Index> free;
  for (Index i = 0; i < 3 * n; ++i)
    if (!fixed[i]) free.push_back(i);
  Eigen::MatrixXd A(free.size(), free.size());
  Vector e = Vector::Zero(3 * n), r;
  double on_fixed = 0.0;
  for (size_t j = 0; j < free.size(); ++j) {
    e[free[j]] = 1.0;
    op.apply(e, r, t);
    e[free[j]] = 0.0;
    for (size_t i = 0; i < free.size(); ++i) A(i, j) = r[free[i]];
    for (Index i = 0; i < 3 * n; ++i)
      if (fixed[i]) on_fixed = std::max(on_fixed, std::abs(r[i]));
  }
  CHECK((A - A.transpose()).norm() <= 1e-10 * A.norm());
  const Eigen::VectorXd lambda =
      dd_opt::symmetric_eigen(0.5 * (A + A.transpose()), false).values;
  MESSAGE("tet box, 3 subdomains: DOT operator eigenvalues in [" << lambda[0] << ", " << lambda[lambda.size() - 1] << "]");
  CHECK(lambda[0] > 1e-10 * lambda[lambda.size() - 1]);
  CHECK(on_fixed == 0.0);
}
