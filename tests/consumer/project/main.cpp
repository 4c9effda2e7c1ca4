// Uses the installed headers only: a one-term objective ½ Σᵢ wᵢ ‖xᵢ − tᵢ‖² over 3 nodes in 2D,
// then an automatic (differentiated by dd_opt) spring energy solved by projected Newton.
#include <dd_opt/assembly/element_objective.hpp>
#include <dd_opt/diff/auto_element_energy.hpp>
#include <dd_opt/energy/nodal_quadratic.hpp>
#include <dd_opt/solvers/projected_newton.hpp>
#include <dd_opt/solvers/summary_json.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

int main() {
  using dd_opt::Vector;
  Vector targets(6), x(6);
  targets << 0, 0, 1, 0, 0, 1;
  x << 1, 0, 1, 2, 0, 1;                                  // ‖x − t‖² per node: 1, 4, 0
  dd_opt::NodalQuadratic<2> inertia({2.0, 0.5, 3.0}, targets);
  dd_opt::ElementObjective objective(3, inertia);
  objective.set_weight(0, 2.0);

  Vector g;
  dd_opt::SparseMatrix H;
  const double f = objective.value_gradient_hessian(x, g, H);
  const double expected = 2.0 * 0.5 * (2.0 * 1 + 0.5 * 4 + 3.0 * 0);  // = 4
  const bool ok = std::abs(f - expected) < 1e-12 && std::abs(objective.value(x) - expected) < 1e-12 &&
                  std::abs(g[0] - 4.0) < 1e-12 && std::abs(g[3] - 2.0) < 1e-12 &&
                  std::abs(H.coeff(5, 5) - 6.0) < 1e-12;
  std::printf("dd_opt consumer: f = %.17g (expected %.17g), g[0] = %g, H(5,5) = %g: %s\n", f, expected, g[0],
              H.coeff(5, 5), ok ? "ok" : "WRONG");
  if (!ok) return 1;

  // Two springs of rest length 1 from node 0 (fixed at the origin) to nodes 1 and 2.
  auto spring = [](const auto& y, dd_opt::Index) {
    const auto length = (y.template tail<2>() - y.template head<2>()).norm();
    return 0.5 * (length - 1.0) * (length - 1.0);
  };
  dd_opt::ElementObjective springs(3, dd_opt::make_auto_energy<2, 2>({{0, 1}, {0, 2}}, spring));
  springs.set_fixed_dofs({1, 1, 0, 0, 0, 0});
  Vector y(6);
  y << 0, 0, 3, 0, 0, 1.5;  // both stretched: their projected Hessians are positive definite
  const dd_opt::SolverSummary summary = dd_opt::solve_projected_newton(springs, y);
  // The summary's JSON form (dd_opt::json), with the options the solve ran with.
  const nlohmann::json report = dd_opt::to_json(summary);
  const bool solved = summary.converged() && std::abs(y[2] - 1.0) < 1e-8 && std::abs(y[5] - 1.0) < 1e-8 &&
                      report["termination"] == "converged" &&
                      report["options"]["stopping"]["max_iterations"] == dd_opt::ProjectedNewtonOptions{}.stopping.max_iterations;
  std::printf("dd_opt consumer: automatic springs %s, node 1 at (%g, %g), node 2 at (%g, %g): %s\n",
              std::string(dd_opt::to_string(summary.termination)).c_str(), y[2], y[3], y[4], y[5],
              solved ? "ok" : "WRONG");
  return solved ? 0 : 1;
}
