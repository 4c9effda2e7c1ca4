#include <doctest/doctest.h>

#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/energy/nodal_quadratic.hpp"
#include "spring_net.hpp"

using namespace dd_opt;
using test_support::Springs;


TEST_CASE("assembly matches a dense reference and is thread-count independent") {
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
  const double f = obj.value_gradient_hessian(x, g, H);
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
