#include <doctest/doctest.h>

#include "scene_fixtures.hpp"

#include "dd_opt/elastodynamics/simulate.hpp"
#include "dd_opt/elastodynamics/simulation.hpp"

#include <filesystem>
#include <fstream>

using namespace dd_opt::elastodynamics;
namespace fs = std::filesystem;

TEST_CASE("without handles and elastic deformation, free fall follows the predictor exactly") {
  Scene s = test_support::bunny_scene("fall", "dot");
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
    CHECK((x.col(2) - x0.col(2)).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(((x0.col(1) - x.col(1)).array() - drop).abs().maxCoeff() < 1e-10);
  }
}

TEST_CASE("with no gravity and no handles, linear momentum is conserved") {
  Scene s = test_support::bunny_scene("scaleF", "pn");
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
  CHECK(sim->linear_momentum().norm() < 1e-2 * 0.2 * 0.5);  // tiny against M·|v| ~ 200 kg × 0.5 m/s
}

TEST_CASE("a short bunny5K twist-stretch-squash meets the CN target at every frame with PN and DOT") {
  for (const char* method : {"pn", "dot", "lbfgs-h", "lbfgs-pd"}) {
    CAPTURE(method);
    Scene s = test_support::bunny_scene("twistnsns_old", method);
    auto sim = test_support::make_simulation(s);
    for (int k = 0; k < 3; ++k) {
      const FrameRecord r = sim->step();
      CHECK(r.converged);
      CHECK(r.grad_norm <= r.target);
      CHECK(std::isfinite(r.grad_norm));
      CHECK(r.target == doctest::Approx(5.25e-3).epsilon(0.01));  // the original's target
    }
    CHECK(sim->positions().allFinite());
  }
}

TEST_CASE("two runs give identical results, and a resumed run is bit-identical") {
  const fs::path dir = fs::temp_directory_path() / "dd_opt_test_resume";
  fs::remove_all(dir);
  Scene s = test_support::bunny_scene("twistnsns_old", "dot");
  s.time.frames = 4;
  SimulateOptions full;
  full.out_dir = dir / "full";
  const SimulateResult a = simulate(s, full);
  SimulateOptions again = full;
  again.out_dir = dir / "again";
  const SimulateResult b = simulate(s, again);
  SimulateOptions part = full;
  part.out_dir = dir / "part";
  part.frames = 2;
  simulate(s, part);
  part.frames = 4;
  part.resume = true;
  const SimulateResult c = simulate(s, part);
  REQUIRE(c.frames.size() == 4);
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  CHECK(bytes(dir / "full" / "checkpoint.bin") == bytes(dir / "again" / "checkpoint.bin"));
  CHECK(bytes(dir / "full" / "checkpoint.bin") == bytes(dir / "part" / "checkpoint.bin"));
  CHECK(bytes(dir / "full" / "frames" / "0004.obj") == bytes(dir / "part" / "frames" / "0004.obj"));
  for (size_t k = 0; k < 4; ++k) CHECK(a.frames[k].iterations == c.frames[k].iterations);
  // summary.json has the documented fields.
  const auto& j = c.summary;
  CHECK(j["method"] == "dot");
  CHECK(j["mesh"]["nodes"] == 4670);
  CHECK(j["mesh"]["elements"] == 19379);
  CHECK(j["frames"].size() == 4);
  for (const char* key : {"frame", "iterations", "converged", "grad_norm", "target", "time_s"})
    CHECK(j["frames"][0].contains(key));
  for (const char* key : {"total_time_s", "mean_time_per_frame_s", "mean_iterations_per_frame"}) CHECK(j.contains(key));
  // The options DOT's solves ran with, nested at the dots of their names; the resumed run keeps them.
  CHECK(j["solver_options"]["history"] == 5);
  CHECK(j["solver_options"]["initial_step"] == "quadratic_model");
  CHECK(j["solver_options"]["line_search"]["armijo"] == 0.0);
  CHECK(j["solver_options"]["stopping"].contains("gradient_tolerance"));
  CHECK(j["solver_options"] == a.summary["solver_options"]);
  fs::remove_all(dir);
}

TEST_CASE("ADMM-DD on a short bunny5K twist-stretch-squash meets the CN target at every frame") {
  // 4 subdomains, the original's 1000-iteration cap; a second run repeats it exactly.
  Scene s = test_support::bunny_scene("twistnsns_old", "admm-dd");
  s.solver.max_iterations = 1000;
  auto sim = test_support::make_simulation(s), again = test_support::make_simulation(s);
  for (int k = 0; k < 3; ++k) {
    const FrameRecord r = sim->step();
    INFO(sim->last_summary().brief_report());
    MESSAGE("bunny5K twistnsns_old ADMM-DD frame " << r.frame << ": " << r.iterations << " iterations, |g| "
                                                   << r.grad_norm << " (target " << r.target << "), " << r.time_s
                                                   << " s");
    CHECK(r.converged);
    CHECK(r.grad_norm <= r.target);
    CHECK(again->step().iterations == r.iterations);
  }
  CHECK(sim->positions().allFinite());
  CHECK((sim->positions() - again->positions()).cwiseAbs().maxCoeff() == 0.0);
  CHECK(sim->element_subdomains().size() == static_cast<size_t>(sim->num_elements()));
}
