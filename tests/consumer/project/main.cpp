// Uses the installed headers only: a one-term objective ½ Σᵢ wᵢ ‖xᵢ − tᵢ‖² over 3 nodes in 2D.
#include <dd_opt/assembly/element_objective.hpp>
#include <dd_opt/energy/nodal_quadratic.hpp>

#include <cmath>
#include <cstdio>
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
  return ok ? 0 : 1;
}
