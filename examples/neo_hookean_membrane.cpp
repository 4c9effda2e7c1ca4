// A compressible neo-Hookean membrane, pinned at its bottom edge and its top edge stretched and
// sheared, solved with DOT on four METIS subdomains and with projected Newton. Its variables are
// u = vec(F), F = D_s D_m⁻¹ (a linear map of the vertices): 4 per triangle instead of 6 DOFs.
#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/diff/auto_element_energy.hpp"
#include "dd_opt/solvers/projected_newton.hpp"

#include <array>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <vector>

using dd_opt::Index;

int main() {
  const int n = 21;  // n × n nodes on [0, 1]², two triangles of area h²/2 per grid square
  const double mu = 1.0, lambda = 4.0, area = 0.5 / ((n - 1) * (n - 1));
  auto rest = [n](Index v) -> Eigen::Vector2d { return Eigen::Vector2d(v % n, v / n) / (n - 1.0); };
  std::vector<std::array<Index, 3>> triangles;
  std::vector<Eigen::Matrix<double, 4, 6>> maps;  // vec(F) = maps[e] · (x₀, x₁, x₂)
  dd_opt::Vector x_pn(2 * n * n);  // the start: the boundary's stretch and shear, interpolated
  std::vector<std::uint8_t> pinned(2 * n * n, 0);
  for (Index v = 0; v < n * n; ++v) {
    x_pn.segment<2>(2 * v) = Eigen::Matrix2d{{1.0, 0.3}, {0.0, 1.3}} * rest(v);
    pinned[2 * v] = pinned[2 * v + 1] = v < n || v >= n * (n - 1);  // the bottom and top edges
    if (v % n == n - 1 || v >= n * (n - 1)) continue;               // v: a grid square's corner
    for (std::array<Index, 3> t : {std::array{v, v + 1, v + n + 1}, std::array{v, v + n + 1, v + n}}) {
      Eigen::Matrix2d Dm;  // the rest edges x₁ − x₀, x₂ − x₀ as columns
      Dm << rest(t[1]) - rest(t[0]), rest(t[2]) - rest(t[0]);
      Eigen::Matrix<double, 3, 2> B;  // F = D_s D_m⁻¹ = (x₀ x₁ x₂) B
      B << -Dm.inverse().colwise().sum(), Dm.inverse();
      Eigen::Matrix<double, 4, 6> A;  // vec(F) = (Bᵀ ⊗ I₂) (x₀, x₁, x₂)
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 2; ++c) A.block<2, 2>(2 * c, 2 * a) = B(a, c) * Eigen::Matrix2d::Identity();
      triangles.push_back(t);
      maps.push_back(A);
    }
  }
  // ψ(F) = μ/2 (|F|² − 2) − μ log J + λ/2 (log J)², J = det F, and +∞ for an inverted triangle.
  auto membrane = dd_opt::make_auto_energy<3, 2, 4>(triangles, maps, [&](const auto& u, Index) {
    using T = dd_opt::ScalarOf<decltype(u)>;
    using std::log;
    const T J = u[0] * u[3] - u[2] * u[1];  // det F, u = (F₀₀, F₁₀, F₀₁, F₁₁)
    if (J <= 0.0) return T(std::numeric_limits<double>::infinity());
    return area * (0.5 * mu * (u.squaredNorm() - 2.0) - mu * log(J) + 0.5 * lambda * log(J) * log(J));
  });
  dd_opt::ElementObjective objective(n * n, membrane);
  objective.set_fixed_dofs(pinned);
  dd_opt::Vector x_dot = x_pn;
  const auto pn = dd_opt::solve_projected_newton(objective, x_pn);
  // DOT's operator: the lagged Hessian of the membrane's triangles in 4 overlapping METIS parts.
  auto dot_operator = dd_opt::make_dot_operator(objective, membrane, dd_opt::MetisPartitioner{}, dd_opt::PartCount{4});
  const auto dot = dd_opt::solve_lbfgs(objective, x_dot, dot_operator, dd_opt::dot_default_options(), "DOT");
  const double difference = (x_dot - x_pn).cwiseAbs().maxCoeff();
  std::printf("%s\n%s\nmax |x_DOT - x_PN| = %.1e\n", pn.brief_report().c_str(), dot.brief_report().c_str(), difference);
  return pn.converged() && dot.converged() && difference < 1e-6 ? 0 : 1;
}
