// Denoising a signal on the nodes of a random geometric graph: no mesh, one DOF per node. Each
// node has a data term ½ (u_i − f_i)², each edge the robust Welsch penalty ρ(u_j − u_i), which
// smooths small differences and lets large ones (the signal's jump) stand. ρ is not convex; the
// projected element Hessians let projected Newton run on it all the same. Plain L-BFGS too.
#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/diff/auto_element_energy.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/solvers/projected_newton.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using dd_opt::Index;

int main() {
  const int n = 500;  // nodes at random points of the unit square, joined when closer than r
  const double r = 0.08, beta = 5.0, c = 0.3;  // the penalty's weight and scale (noise 0.2, jump 1)
  std::mt19937 random(1);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::vector<Eigen::Vector2d> p(n);
  dd_opt::Vector clean(n), f(n);
  std::vector<std::array<Index, 1>> nodes;
  std::vector<std::array<Index, 2>> edges;
  for (Index i = 0; i < n; ++i) {
    p[i] = {uniform(random), uniform(random)};
    clean[i] = p[i].x() < 0.5 ? 0.0 : 1.0;
    f[i] = clean[i] + noise(random);
    nodes.push_back({i});
    for (Index j = 0; j < i; ++j)
      if ((p[i] - p[j]).norm() < r) edges.push_back({j, i});
  }

  auto data = dd_opt::make_auto_energy<1, 1>(nodes, [&](const auto& u, Index i) {
    const auto d = u[0] - f[i];
    return 0.5 * d * d;
  });
  // Welsch: ρ(d) = β c²/2 (1 − exp(−d²/c²)), convex only where |d| < c/√2.
  auto welsch = dd_opt::make_auto_energy<2, 1>(edges, [&](const auto& u, Index) {
    using std::exp;
    const auto d = u[1] - u[0];
    return 0.5 * beta * c * c * (1.0 - exp(-d * d / (c * c)));
  });
  dd_opt::ElementObjective objective(n, data, welsch);

  dd_opt::Vector u_pn = f, u_lbfgs = f;
  const auto pn = dd_opt::solve_projected_newton(objective, u_pn);
  dd_opt::ScaledIdentityInverse scaled_identity;  // plain L-BFGS: no Hessian at all
  const auto lbfgs = dd_opt::solve_lbfgs(objective, u_lbfgs, scaled_identity);
  auto rms = [&](const dd_opt::Vector& u) { return std::sqrt((u - clean).squaredNorm() / n); };
  std::printf("%s\n%s\n", pn.brief_report().c_str(), lbfgs.brief_report().c_str());
  std::printf("%zu edges; RMS error: %.4f noisy, %.4f PN, %.4f L-BFGS\n", edges.size(), rms(f), rms(u_pn),
              rms(u_lbfgs));
  const bool denoised = rms(u_pn) < 0.25 * rms(f) && rms(u_lbfgs) < 0.25 * rms(f);
  return pn.converged() && lbfgs.converged() && denoised ? 0 : 1;
}
