#pragma once
// Runs dd_opt's solvers (projected Newton, L-BFGS with a scaled identity, L-BFGS with the lagged
// Hessian) on one objective and compares each result with a Ceres reference minimum.

#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/solvers/projected_newton.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

namespace ceres_check {

/// A minimum found by Ceres: the full node-major position vector and its energy.
struct Reference {
  Eigen::VectorXd x;
  double energy = 0.0;
};

/// Minimizes `objective` from `x0` with each dd_opt solver and checks the result against `ref`:
/// energies to `energy_rtol` (relative), positions to `position_atol` (max abs).
template <class Objective>
void check_dd_opt_against(const Objective& objective, const Eigen::VectorXd& x0, const Reference& ref,
                          double energy_rtol = 1e-8, double position_atol = 1e-6) {
  auto compare = [&](const dd_opt::SolverSummary& s, const Eigen::VectorXd& x) {
    INFO(s.full_report());
    CHECK(s.converged());
    const double rel = std::abs(s.final_energy - ref.energy) / std::abs(ref.energy);
    const double dx = (x - ref.x).cwiseAbs().maxCoeff();
    INFO(s.solver << ": energy " << s.final_energy << " vs Ceres " << ref.energy << " (rel " << rel
                  << "), max |x - x_ceres| = " << dx);
    CHECK(rel <= energy_rtol);
    CHECK(dx <= position_atol);
    // The energy dd_opt reports is the energy of the point it returns.
    CHECK(objective.value(x) == doctest::Approx(s.final_energy).epsilon(1e-14));
  };
  {
    Eigen::VectorXd x = x0;
    dd_opt::ProjectedNewtonOptions options;
    options.stopping.gradient_tolerance = 1e-10;
    const dd_opt::SolverSummary s = dd_opt::solve_projected_newton(objective, x, options);
    compare(s, x);
  }
  dd_opt::LbfgsOptions options;
  options.stopping.gradient_tolerance = 1e-9;
  options.stopping.max_iterations = 20000;
  options.history = 8;
  {
    Eigen::VectorXd x = x0;
    dd_opt::ScaledIdentityInverse op;
    const dd_opt::SolverSummary s = dd_opt::solve_lbfgs(objective, x, op, options);
    compare(s, x);
  }
  {
    Eigen::VectorXd x = x0;
    dd_opt::LaggedHessianInverse<Objective> op;
    dd_opt::LbfgsOptions lagged = options;
    lagged.initial_step = dd_opt::InitialStep::kQuadraticModel;
    const dd_opt::SolverSummary s = dd_opt::solve_lbfgs(objective, x, op, lagged);
    compare(s, x);
  }
}

}  // namespace ceres_check
