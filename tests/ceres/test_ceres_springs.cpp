// Reference check 1: the 2D mass-spring net of the core tests (springs ½k(‖xa − xb‖ − L)², a
// per-node pull ½w‖x − t‖², top row pinned), 15 × 12 nodes, 330 free DOFs.
//
// Ceres minimizes the same energy written as a nonlinear least-squares problem: one
// AutoDiffCostFunction residual √k(‖xa − xb‖ − L) per spring and √w(x − t) per node (Ceres'
// cost is ½Σr², which is exactly the energy), pinned nodes as constant parameter blocks,
// Levenberg–Marquardt. Its derivatives come from Ceres' Jets, not from dd_opt's energy.

#include "ceres_first.hpp"  // before doctest: see there

#include "../core/spring_net.hpp"
#include "reference_check.hpp"

#include <cmath>
#include <vector>

namespace {
using ceres_check::Reference;
using test_support::SpringNet;

struct SpringResidual {
  double sqrt_k, rest_length;
  template <typename T>
  bool operator()(const T* const a, const T* const b, T* r) const {
    using std::sqrt;
    const T dx = a[0] - b[0], dy = a[1] - b[1];
    r[0] = T(sqrt_k) * (sqrt(dx * dx + dy * dy) - T(rest_length));
    return true;
  }
};

struct PullResidual {
  double sqrt_w, tx, ty;
  template <typename T>
  bool operator()(const T* const p, T* r) const {
    r[0] = T(sqrt_w) * (p[0] - T(tx));
    r[1] = T(sqrt_w) * (p[1] - T(ty));
    return true;
  }
};

/// The Ceres minimum of the spring net; the net's parameters are re-read from its definition
/// (edges, rest lengths, k), the pull and the pinned set are given here independently.
Reference ceres_spring_net(const SpringNet& net, double w, double dx, double dy) {
  Reference ref;
  ref.x = net.rest_positions;
  ceres::Problem problem;
  double* x = ref.x.data();
  for (std::size_t e = 0; e < net.springs.edges.size(); ++e) {
    const auto [a, b] = net.springs.edges[e];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SpringResidual, 1, 2, 2>(
                                 new SpringResidual{std::sqrt(net.springs.k), net.springs.rest[e]}),
                             nullptr, x + 2 * a, x + 2 * b);
  }
  for (int v = 0; v < net.num_nodes(); ++v)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PullResidual, 2, 2>(new PullResidual{
                                 std::sqrt(w), net.rest_positions[2 * v] + dx, net.rest_positions[2 * v + 1] + dy}),
                             nullptr, x + 2 * v);
  for (int i = 0; i < net.nx; ++i) problem.SetParameterBlockConstant(x + 2 * net.node(i, net.ny - 1));

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 500;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-16;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  INFO(summary.FullReport());
  REQUIRE(summary.termination_type == ceres::CONVERGENCE);
  // Ceres' own gradient at its solution (free parameters only).
  double cost = 0.0;
  std::vector<double> gradient;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, &gradient, nullptr);
  double gmax = 0.0;
  for (double gi : gradient) gmax = std::max(gmax, std::abs(gi));
  // Ceres stops on its function tolerance once cost changes reach rounding (|ΔE| ~ 1e-16 E);
  // its gradient max-norm there is a few 1e-7 (measured 1.6e-7 for the springs, 3.4e-7 for the
  // sheet), and its positions agree with dd_opt's converged ones to about 1e-8.
  INFO("Ceres gradient max-norm at its minimum: " << gmax);
  CHECK(gmax < 1e-6);
  ref.energy = summary.final_cost;
  return ref;
}
}  // namespace

TEST_CASE("spring net: dd_opt PN and L-BFGS reach the Ceres Levenberg-Marquardt minimum") {
  const SpringNet net(15, 12, 1.0);
  const double w = 0.2, dx = 0.3, dy = -2.0;
  const Reference ref = ceres_spring_net(net, w, dx, dy);

  dd_opt::ElementObjective objective(net.num_nodes(), net.pull(w, dx, dy), net.springs);
  objective.set_fixed_dofs(net.top_row_fixed());
  CHECK(objective.num_dofs() - objective.num_fixed_dofs() == 330);
  // Same energy at the same point, independently written.
  CHECK(objective.value(ref.x) == doctest::Approx(ref.energy).epsilon(1e-13));
  // The nodes really moved: this is not the rest state.
  CHECK((ref.x - net.rest_positions).cwiseAbs().maxCoeff() > 1.0);
  ceres_check::check_dd_opt_against(objective, net.rest_positions, ref);
}
