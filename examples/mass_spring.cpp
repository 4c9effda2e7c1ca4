// A 2D mass-spring net (a grid with diagonals) hanging from its pinned top row under gravity.
// Each energy is written once as a function of its element's positions, generic over the scalar
// type; dd_opt differentiates it and projects the Hessian onto the PSD cone (a compressed
// spring's Hessian is indefinite), so projected Newton runs on it as it is.
#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/diff/auto_element_energy.hpp"
#include "dd_opt/solvers/projected_newton.hpp"

#include <array>
#include <cstdint>
#include <cstdio>
#include <vector>

using dd_opt::Index;

int main() {
  const int n = 12;                     // n × n nodes, spacing 1
  const double k = 50.0, weight = 0.5;  // spring stiffness, weight of a node
  auto node = [n](int i, int j) { return static_cast<Index>(j * n + i); };
  dd_opt::Vector positions(2 * n * n);
  std::vector<std::array<Index, 2>> edges;
  std::vector<std::array<Index, 1>> nodes;
  std::vector<std::uint8_t> pinned(2 * n * n, 0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      positions.segment<2>(2 * node(i, j)) << i, j;
      nodes.push_back({node(i, j)});
      if (j == n - 1) pinned[2 * node(i, j)] = pinned[2 * node(i, j) + 1] = 1;
      if (i + 1 < n) edges.push_back({node(i, j), node(i + 1, j)});
      if (j + 1 < n) edges.push_back({node(i, j), node(i, j + 1)});
      if (i + 1 < n && j + 1 < n) edges.push_back({node(i, j), node(i + 1, j + 1)});
      if (i + 1 < n && j + 1 < n) edges.push_back({node(i + 1, j), node(i, j + 1)});
    }
  std::vector<double> rest;  // rest lengths: the grid as built
  for (auto [a, b] : edges) rest.push_back((positions.segment<2>(2 * a) - positions.segment<2>(2 * b)).norm());

  // ½ k (|x_a − x_b| − L)² per spring, m g y per node.
  auto springs = dd_opt::make_auto_energy<2, 2>(edges, [&](const auto& x, Index e) {
    const auto d = (x.template head<2>() - x.template tail<2>()).eval();
    const auto s = d.norm() - rest[e];
    return 0.5 * k * s * s;
  });
  auto gravity = dd_opt::make_auto_energy<1, 2>(nodes, [&](const auto& x, Index) { return weight * x[1]; });
  dd_opt::ElementObjective objective(n * n, springs, gravity);
  objective.set_fixed_dofs(pinned);
  const dd_opt::SolverSummary pn = dd_opt::solve_projected_newton(objective, positions);

  // The automatic derivatives against finite differences, at a state with compressed springs.
  const dd_opt::Vector wiggle = dd_opt::Vector::LinSpaced(positions.size(), 0.0, 50.0).array().sin();
  const dd_opt::FiniteDifferenceReport check = dd_opt::check_energy_derivatives(springs, positions + 0.3 * wiggle);
  std::printf("finite-difference check: %s (gradient error %.1e, Hessian error %.1e)\n", check.ok() ? "ok" : "FAILED",
              check.gradient_error, check.hessian_error);
  std::printf("%s\n", pn.brief_report().c_str());
  std::printf("bottom corners sag to y = %.4f and %.4f (rest: 0)\n", positions[2 * node(0, 0) + 1],
              positions[2 * node(n - 1, 0) + 1]);
  return check.ok() && pn.converged() ? 0 : 1;
}
