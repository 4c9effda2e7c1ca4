// A custom energy in a few dozen lines: a minimal surface (Plateau's problem) over a square.
// The unknowns are heights u at the nodes of a triangulated grid; a triangle's energy is the
// area of the lifted triangle, A·√(1 + |∇u|²). The boundary heights are pinned to a saddle and
// a weak per-node pull ½·w·u² (an elastic foundation) is added with dd_opt's NodalQuadratic.
#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/energy/nodal_quadratic.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/solvers/projected_newton.hpp"

#include <Eigen/LU>  // inverse() and determinant() of the rest-shape matrices

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

using dd_opt::Index;

// The element energy: 3 nodes per element, 1 DOF (the height) per node.
struct SurfaceArea {
  static constexpr int kNodes = 3;
  static constexpr int kDofsPerNode = 1;
  std::vector<std::array<Index, 3>> triangles;
  std::vector<Eigen::Matrix<double, 2, 3>> grad;  // ∇u = grad[e] · (u0, u1, u2), constant per triangle
  std::vector<double> area;

  Index num_elements() const { return static_cast<Index>(triangles.size()); }
  std::array<Index, 3> element_nodes(Index e) const { return triangles[e]; }

  double eval(Index e, const Eigen::Vector3d& u, Eigen::Vector3d* g, Eigen::Matrix3d* H) const {
    const Eigen::Vector2d du = grad[e] * u;
    const double s = std::sqrt(1.0 + du.squaredNorm());
    if (g) *g = area[e] / s * grad[e].transpose() * du;
    if (H) {  // A·Gᵀ(I/s − ∇u∇uᵀ/s³)G is positive semi-definite already: no projection needed
      const Eigen::Matrix2d M = Eigen::Matrix2d::Identity() / s - du * du.transpose() / (s * s * s);
      *H = area[e] * grad[e].transpose() * M * grad[e];
    }
    return area[e] * s;
  }
  // Optional: the exact Hessian, so that the finite-difference checker tests it too.
  void exact_hessian(Index e, const Eigen::Vector3d& u, Eigen::Matrix3d& H) const { eval(e, u, nullptr, &H); }
};

int main() {
  const int n = 21;  // n × n nodes on [-1, 1]²
  const double h = 2.0 / (n - 1);
  auto node = [n](int i, int j) { return static_cast<Index>(j * n + i); };
  auto pos = [h](int i) { return -1.0 + i * h; };
  SurfaceArea surface;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i)
      for (std::array<Index, 3> t : {std::array{node(i, j), node(i + 1, j), node(i + 1, j + 1)},
                                     std::array{node(i, j), node(i + 1, j + 1), node(i, j + 1)}}) {
        Eigen::Matrix2d Dm;  // rest edge vectors p1 - p0, p2 - p0 as columns
        for (int c = 0; c < 2; ++c) Dm.col(c) << pos(t[c + 1] % n) - pos(t[0] % n), pos(t[c + 1] / n) - pos(t[0] / n);
        Eigen::Matrix<double, 2, 3> D;
        D << -1, 1, 0, -1, 0, 1;
        surface.triangles.push_back(t);
        surface.grad.push_back(Dm.inverse().transpose() * D);
        surface.area.push_back(0.5 * std::abs(Dm.determinant()));
      }

  // Start: saddle heights x² − y² on the boundary (pinned), flat inside.
  dd_opt::Vector u0 = dd_opt::Vector::Zero(n * n);
  std::vector<std::uint8_t> fixed(n * n, 0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      if (i == 0 || j == 0 || i == n - 1 || j == n - 1) {
        u0[node(i, j)] = pos(i) * pos(i) - pos(j) * pos(j);
        fixed[node(i, j)] = 1;
      }

  // 1. Check the derivatives against finite differences at a non-trivial state.
  const dd_opt::Vector u_test = u0 + 0.3 * dd_opt::Vector::LinSpaced(n * n, 0.0, 20.0).array().sin().matrix();
  const dd_opt::FiniteDifferenceReport check = dd_opt::check_energy_derivatives(surface, u_test);
  std::printf("finite-difference check: %s (gradient error %.1e, Hessian error %.1e)\n", check.ok() ? "ok" : "FAILED",
              check.gradient_error, check.hessian_error);
  if (!check.ok()) return 1;

  // 2. Assemble surface area + pull and fix the boundary DOFs.
  dd_opt::NodalQuadratic<1> pull(std::vector<double>(n * n, 0.1 * h * h), dd_opt::Vector::Zero(n * n));
  dd_opt::ElementObjective objective(n * n, surface, pull);
  objective.set_fixed_dofs(fixed);

  // 3. Solve with projected Newton and with L-BFGS whose initial inverse Hessian is the lagged Hessian.
  dd_opt::Vector u_pn = u0, u_lbfgs = u0;
  dd_opt::ProjectedNewtonOptions pn_options;
  pn_options.stopping.gradient_tolerance = 1e-10;
  const dd_opt::SolverSummary pn = dd_opt::solve_projected_newton(objective, u_pn, pn_options);
  std::printf("%s\n", pn.brief_report().c_str());

  dd_opt::LaggedHessianInverse<decltype(objective)> lagged_hessian;
  dd_opt::LbfgsOptions lbfgs_options;
  lbfgs_options.stopping.gradient_tolerance = 1e-8;
  const dd_opt::SolverSummary lbfgs = dd_opt::solve_lbfgs(objective, u_lbfgs, lagged_hessian, lbfgs_options);
  std::printf("%s\n", lbfgs.brief_report().c_str());

  // 4. DOT: the same L-BFGS around a lagged Hessian decomposed into 4 overlapping subdomains of
  //    the surface's triangles (METIS), factorized in parallel once per solve.
  dd_opt::Vector u_dot = u0;
  auto decomposed = dd_opt::make_dot_operator(objective, surface, dd_opt::MetisPartitioner{}, dd_opt::PartCount{4});
  dd_opt::LbfgsOptions dot_options = dd_opt::dot_default_options();
  dot_options.stopping.gradient_tolerance = 1e-8;
  const dd_opt::SolverSummary dot = dd_opt::solve_lbfgs(objective, u_dot, decomposed, dot_options, "dot");
  std::printf("%s\n", dot.brief_report().c_str());

  const Index probe = node(n / 4, n / 2);  // (x, y) = (-0.5, 0), where x² − y² = 0.25
  std::printf("height at (-0.5, 0): %.6f (PN), %.6f (L-BFGS), %.6f (DOT)\n", u_pn[probe], u_lbfgs[probe],
              u_dot[probe]);
  const bool agree = (u_dot - u_pn).cwiseAbs().maxCoeff() < 1e-6 && (u_lbfgs - u_pn).cwiseAbs().maxCoeff() < 1e-6;
  return pn.converged() && lbfgs.converged() && dot.converged() && agree ? 0 : 1;
}
