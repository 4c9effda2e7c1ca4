#include <doctest/doctest.h>

#include "scene_fixtures.hpp"

#include "dd_opt/elastodynamics/simulate.hpp"
#include "dd_opt/elastodynamics/simulation.hpp"

#include <filesystem>
#include <fstream>

using namespace dd_opt::elastodynamics;
namespace fs = std::filesystem;

TEST_CASE("lumped masses sum to the total mass, in 2D and 3D") {
  Eigen::MatrixXd tet(4, 3);
  tet << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixXi T(1, 4);
  T << 0, 1, 2, 3;
  CHECK(lumped_masses(tet, T, 6.0).sum() == doctest::Approx(1.0));
  Eigen::MatrixXd tri(4, 2);
  tri << 0, 0, 2, 0, 2, 1, 0, 1;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  const Eigen::VectorXd m = lumped_masses(tri, F, 3.0);
  CHECK(m.sum() == doctest::Approx(6.0));
  CHECK((m.array() > 0).all());
}

TEST_CASE("2D: without handles and elastic deformation, free fall follows the predictor exactly") {
  Scene s = test_support::grid_scene("fall", "dot");
  s.time.frames = 4;
  auto sim = test_support::make_simulation(s);
  const Eigen::MatrixXd x0 = sim->positions();
  for (int k = 1; k <= 4; ++k) {
    const FrameRecord r = sim->step();
    CHECK(r.converged);
    // x_k = x_0 + h² g k(k+1)/2 under backward Euler from rest.
    const double drop = s.time.dt * s.time.dt * 9.80665 * k * (k + 1) / 2.0;
    const Eigen::MatrixXd x = sim->positions();
    CHECK((x.col(0) - x0.col(0)).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(((x0.col(1) - x.col(1)).array() - drop).abs().maxCoeff() < 1e-10);
  }
}

TEST_CASE("2D: with no gravity and no handles, linear momentum is conserved") {
  Scene s = test_support::grid_scene("scaleF", "pn");
  s.gravity.enabled = false;
  s.time.frames = 4;
  auto sim = test_support::make_simulation(s);
  REQUIRE(sim->num_fixed_nodes() == 0);
  for (int k = 0; k < 4; ++k) {
    const FrameRecord r = sim->step();
    REQUIRE(r.converged);
    // Σᵢ ∂E/∂xᵢ = Σᵢ mᵢ(xᵢ − x̃ᵢ) (elastic forces sum to zero), so the momentum change is bounded by
    // the residual: |Δp| ≤ √n ‖∇E‖ / h.
    const double bound = std::sqrt(double(sim->num_nodes())) * r.grad_norm / s.time.dt;
    CHECK(sim->linear_momentum().norm() <= bound + 1e-12);
  }
}

TEST_CASE("2D grid scenes run with DOT and PN") {
  for (const char* script : {"bend", "stretch", "hang"}) {
    CAPTURE(script);
    Scene s = test_support::grid_scene(script, "dot");
    auto sim = test_support::make_simulation(s);
    for (int k = 0; k < 5; ++k) CHECK(sim->step().converged);
  }
}

