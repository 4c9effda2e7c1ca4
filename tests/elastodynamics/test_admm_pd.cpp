// ADMM-PD (problems/elastodynamics/admm_pd.hpp) and the other baselines of the original DOT code
// (lbfgs-hi, gsdd) on elastodynamics scenes.
#include <doctest/doctest.h>

#include "scene_fixtures.hpp"

#include "dd_opt/elastodynamics/masses.hpp"
#include "dd_opt/elastodynamics/admm_pd.hpp"
#include "dd_opt/elastodynamics/simulate.hpp"
#include "dd_opt/elastodynamics/simulation.hpp"
#include "dd_opt/solvers/projected_newton.hpp"

#include <filesystem>
#include <random>

using namespace dd_opt;
using namespace dd_opt::elastodynamics;

namespace {

template <class Model, int d>
void check_local_step(const Model& model, double K) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.3, 1.8);
  AdmmPdOptions tight;
  tight.local_tolerance = 1e-14;
  const AdmmPdOptions loose;  // the original's: relative local energy change < 1e-3·α
  auto f = [&](const isotropic::Vec<d>& s, const isotropic::Vec<d>& sy) {
    return model.template psi<d>(s) + 0.5 * K * (s - sy).squaredNorm();
  };
  for (int trial = 0; trial < 50; ++trial) {
    isotropic::Vec<d> sy;
    for (int i = 0; i < d; ++i) sy[i] = u(rng);
    std::sort(sy.data(), sy.data() + d, std::greater<>());
    if (trial % 5 == 0) sy[d - 1] = -0.2 * sy[d - 1];  // inverted
    int its = 0;
    const isotropic::Vec<d> s = admm_pd_local_singular_values<Model, d>(model, sy, K, tight, &its);
    CAPTURE(trial);
    CHECK(s.allFinite());
    CHECK(its <= tight.max_local_iterations);
    // Stationary: ∂ψ̂/∂σ + K (σ − σ_y) = 0.
    const isotropic::Vec<d> grad = model.template dpsi<d>(s) + K * (s - sy);
    CHECK(grad.norm() <= 1e-8 * K * (1.0 + sy.norm()));
    CHECK(f(s, sy) <= f(sy, sy));
    // The original's loose stopping rule lands close to it.
    const isotropic::Vec<d> s_loose = admm_pd_local_singular_values<Model, d>(model, sy, K, loose);
    CHECK(f(s_loose, sy) <= f(sy, sy));
    CHECK((s_loose - s).norm() <= 1e-2 * (1.0 + s.norm()));
  }
}

}  // namespace

TEST_CASE("ADMM-PD's z-update solves the singular-value proximal problem") {
  const isotropic::LameParameters lame = isotropic::lame_from_young_poisson(1e5, 0.4);
  const double K = admm_pd_stiffness(lame);
  CHECK(K == doctest::Approx(lame.lambda + 2.0 * lame.mu / 3.0));
  check_local_step<isotropic::FixedCorotational, 2>(isotropic::FixedCorotational{lame.mu, lame.lambda}, K);
  check_local_step<isotropic::FixedCorotational, 3>(isotropic::FixedCorotational{lame.mu, lame.lambda}, K);
  check_local_step<isotropic::StableNeoHookean, 2>(isotropic::StableNeoHookean::from_lame(lame), K);
  check_local_step<isotropic::StableNeoHookean, 3>(isotropic::StableNeoHookean::from_lame(lame), K);
}

TEST_CASE("ADMM-PD is offered by the simulation, decreases the gradient and stays finite") {
  for (const std::string script : {"stretch", "bend", "hang", "random"}) {
    CAPTURE(script);
    Scene s = test_support::grid_scene(script, "admm-pd");
    s.solver.max_iterations = 100;
    auto sim = test_support::make_simulation(s);
    CHECK(sim->method() == "admm-pd");
    for (int k = 0; k < 3; ++k) {
      const FrameRecord r = sim->step();
      const SolverSummary& sum = sim->last_summary();
      INFO(sum.brief_report());
      CHECK(sum.solver == "admm-pd");
      CHECK((sum.termination == TerminationType::kConverged || sum.termination == TerminationType::kMaxIterations));
      CHECK(r.iterations == sum.iterations);
      CHECK(r.iterations >= 1);
      // Either it reached the CN target or it used exactly the 100 iterations it was given.
      if (sum.termination == TerminationType::kConverged)
        CHECK(r.grad_norm <= r.target);
      else
        CHECK(r.iterations == 100);
      CHECK(sum.final_gradient_norm == r.grad_norm);
      REQUIRE(static_cast<int>(sum.records.size()) == sum.iterations + 1);
      for (const IterationRecord& rec : sum.records) {
        CHECK(std::isfinite(rec.energy));
        CHECK(std::isfinite(rec.gradient_norm));
      }
      CHECK(sum.final_gradient_norm < 0.5 * sum.initial_gradient_norm);
      CHECK(sim->positions().allFinite());
      CHECK(sim->velocities().allFinite());
    }
  }
}

TEST_CASE("ADMM-PD forces warm start 2") {
  // Free fall without handles: the predictor x̃ is the exact solution, so a solve that starts
  // from it (warm start 2) starts at a zero gradient, one from xⁿ (warm start 0) does not.
  Scene fall = test_support::grid_scene("fall", "admm-pd");
  fall.warm_start = WarmStart::kPrevious;
  fall.solver.max_iterations = 20;
  Scene fall_pn = fall;
  fall_pn.solver.method = "pn";
  auto admm = test_support::make_simulation(fall), pn = test_support::make_simulation(fall_pn);
  REQUIRE(admm->num_fixed_nodes() == 0);
  admm->step();
  pn->step();
  INFO(admm->last_summary().brief_report());
  CHECK(pn->last_summary().initial_gradient_norm > 1e-6);  // warm start 0 honoured for PN
  CHECK(admm->last_summary().initial_gradient_norm <= 1e-12 * pn->last_summary().initial_gradient_norm);

  // With handles, the scene's warm start 0 and 2 give ADMM-PD the same bits.
  Scene a = test_support::grid_scene("stretch", "admm-pd");
  a.solver.max_iterations = 20;
  Scene b = a;
  b.warm_start = WarmStart::kPrevious;
  auto sa = test_support::make_simulation(a), sb = test_support::make_simulation(b);
  for (int k = 0; k < 2; ++k) {
    sa->step();
    sb->step();
  }
  CHECK((sa->positions() - sb->positions()).norm() == 0.0);
}

TEST_CASE("ADMM-PD approaches the PN solution of the same time step") {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "dd_opt_test_admm_pd";
  std::filesystem::create_directories(dir);
  for (const std::string script : {"stretch", "bend", "hang"}) {
    for (int warmup : {0, 15}) {
      CAPTURE(script);
      CAPTURE(warmup);
      Scene pn = test_support::grid_scene(script, "pn");
      pn.tolerance.cn = 1e-9;
      pn.time.frames = warmup + 1;
      Scene admm = pn;
      admm.solver.method = "admm-pd";
      admm.solver.max_iterations = 1000;
      auto sp = test_support::make_simulation(pn), sa = test_support::make_simulation(admm);
      // Both start the compared step from the same (PN-simulated) state.
      for (int k = 0; k < warmup; ++k) REQUIRE(sp->step().converged);
      const std::filesystem::path checkpoint = dir / (script + ".ckpt");
      sp->save_checkpoint(checkpoint);
      sa->load_checkpoint(checkpoint);
      const Eigen::MatrixXd x0 = sp->positions();
      REQUIRE((sa->positions() - x0).norm() == 0.0);
      REQUIRE(sp->step().converged);
      const FrameRecord r = sa->step();
      const SolverSummary& sum = sa->last_summary();
      INFO(sum.brief_report());
      // The summary records the options the solve ran with: the scene's iteration cap among them.
      REQUIRE(sum.options.get<long long>("stopping.max_iterations") != nullptr);
      CHECK(*sum.options.get<long long>("stopping.max_iterations") == 1000);
      CHECK(sum.options.get<double>("local_tolerance") != nullptr);
      const Eigen::MatrixXd xp = sp->positions(), xa = sa->positions();
      const double error = (xa - xp).cwiseAbs().maxCoeff();
      const double displacement = (xp - x0).cwiseAbs().maxCoeff();
      MESSAGE("ADMM-PD vs PN, 2D grid " << script << " step " << warmup + 1 << " (CN 1e-9): " << r.iterations
                                        << " ADMM iterations (" << sum.message << "), |g| "
                                        << sum.initial_gradient_norm << " -> " << sum.final_gradient_norm
                                        << ", max position error " << error << " (step displacement " << displacement
                                        << "); PN " << sp->last_summary().iterations << " iterations");
      CHECK(error <= 1e-3);                 // positions (the grid is 1 m wide)
      CHECK(error <= 1e-2 * displacement);  // and relative to the step's motion
      // The gradient norm falls by orders of magnitude, if not monotonically. (With the
      // original's inexact z-updates, 1e-3·α relative local energy change, ADMM-PD stalls at a
      // biased fixed point: ‖∇E‖ ≈ 3e-3 ‖∇E₀‖ on `hang`, step 16. Exact local solves converge,
      // see the next test.)
      CHECK(sum.final_gradient_norm < 1e-2 * sum.initial_gradient_norm);
    }
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("ADMM-PD with exact local solves converges to the PN minimum; with the original's 1e-3·α local rule it gets close") {
  // One strongly stretched step of a 2D grid, its left column fixed, built directly.
  using Model = isotropic::FixedCorotational;
  const GridMesh grid = make_grid_mesh(200, 1.0);
  const Index n = static_cast<Index>(grid.nodes.rows());
  const isotropic::LameParameters lame = isotropic::lame_from_young_poisson(100.0, 0.4);
  const double h = 0.025, K = admm_pd_stiffness(lame);
  const Eigen::VectorXd masses = lumped_masses(grid.nodes, grid.triangles, 1.0);
  Eigen::VectorXd x_tilde(2 * n);
  for (Index v = 0; v < n; ++v) {
    x_tilde[2 * v] = 1.3 * grid.nodes(v, 0) + 0.1 * grid.nodes(v, 1) * grid.nodes(v, 1);
    x_tilde[2 * v + 1] = grid.nodes(v, 1) - 0.05;
  }
  std::vector<std::uint8_t> fixed(2 * n, 0);
  Eigen::VectorXd x0 = x_tilde;
  for (Index v : grid.left_column()) {
    fixed[2 * v] = fixed[2 * v + 1] = 1;
    x0[2 * v] = grid.nodes(v, 0);
    x0[2 * v + 1] = grid.nodes(v, 1);
  }
  TimeStepObjective<Model, 2> objective(
      n, NodalQuadratic<2>(std::vector<double>(masses.data(), masses.data() + n), x_tilde),
      isotropic::SimplexEnergy<Model, 2>(grid.nodes, grid.triangles, Model{lame.mu, lame.lambda}));
  objective.set_weight(1, h * h);
  objective.set_fixed_dofs(fixed);
  // M + Dᵀ W D per coordinate, written independently of the simulation's pd_matrix.
  const auto& elastic = objective.term<1>();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (Index v = 0; v < n; ++v) A(v, v) = fixed[2 * v] ? 1.0 : masses[v];
  for (Index e = 0; e < elastic.num_elements(); ++e) {
    const Eigen::Matrix2d B = elastic.rest_edge_inverse(e);
    const Eigen::Vector2d g[3] = {-(B.row(0) + B.row(1)).transpose(), B.row(0).transpose(), B.row(1).transpose()};
    const auto nodes = elastic.element_nodes(e);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (!fixed[2 * nodes[a]] && !fixed[2 * nodes[b]])
          A(nodes[a], nodes[b]) += h * h * elastic.rest_volume(e) * K * g[a].dot(g[b]);
  }
  const SparseMatrix full = A.sparseView();
  const SparseMatrix lower = full.triangularView<Eigen::Lower>();

  Eigen::VectorXd x_pn = x0;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-12;
  REQUIRE(solve_projected_newton(objective, x_pn, pn).converged());
  const double displacement = (x_pn - x0).cwiseAbs().maxCoeff();

  AdmmPdOptions exact;
  exact.local_tolerance = 1e-13;
  exact.stopping.gradient_tolerance = 1e-10;
  exact.stopping.max_iterations = 3000;
  AdmmPd<Model, 2> admm(objective, lower, K, exact);
  Eigen::VectorXd x = x0;
  const SolverSummary s = admm.solve(x);
  INFO(s.brief_report());
  CHECK(s.converged());
  CHECK(s.factorizations == 1);
  for (Index i = 0; i < 2 * n; ++i)
    if (fixed[i]) CHECK(x[i] == x0[i]);
  CHECK((x - x_pn).cwiseAbs().maxCoeff() < 1e-8);

  AdmmPdOptions reference;  // 1e-3·α local rule
  reference.stopping = exact.stopping;
  reference.stopping.max_iterations = 500;
  AdmmPd<Model, 2> admm_ref(objective, lower, K, reference);
  Eigen::VectorXd y = x0;
  const SolverSummary r = admm_ref.solve(y);
  const double error = (y - x_pn).cwiseAbs().maxCoeff();
  MESSAGE("stretched 2D grid: PN displacement " << displacement << "; ADMM-PD exact local solves " << s.iterations
                                                << " iterations to |g| " << s.final_gradient_norm
                                                << "; reference local rule after " << r.iterations << ": |g| "
                                                << r.initial_gradient_norm << " -> " << r.final_gradient_norm
                                                << ", position error " << error);
  CHECK(r.termination == TerminationType::kMaxIterations);
  CHECK(y.allFinite());
  CHECK(error < 1e-3);
  CHECK(error < 1e-1 * displacement);
  // A second solve reuses the factorization.
  y = x0;
  CHECK(admm_ref.solve(y).factorizations == 0);
  // A matrix with other weights is refused.
  using Admm = AdmmPd<Model, 2>;
  CHECK_THROWS_AS(Admm(objective, lower, 2.0 * K, reference), std::invalid_argument);
}

TEST_CASE("ADMM-PD on the 3D bunny: finite, decreasing gradient, more iterations per frame than PN") {
  Scene s;
  s.name = "test";
  s.mesh.path = (std::filesystem::path(DD_OPT_PROJECT_DATA_DIR) / "bunny5K.msh").string();
  s.mesh.dimension = 3;
  s.time.frames = 2;
  s.script.name = "stretch";
  s.solver.method = "admm-pd";
  s.solver.max_iterations = 200;
  auto sim = test_support::make_simulation(s);
  std::vector<int> admm_iterations;
  for (int k = 0; k < 2; ++k) {
    const FrameRecord r = sim->step();
    const SolverSummary& sum = sim->last_summary();
    INFO(sum.brief_report());
    MESSAGE("bunny5K stretch frame " << r.frame << ": " << sum.brief_report());
    CHECK(sim->positions().allFinite());
    CHECK(std::isfinite(sum.final_energy));
    CHECK(sum.final_gradient_norm < 0.1 * sum.initial_gradient_norm);
    admm_iterations.push_back(sum.iterations);
  }
  // PN on the same scene reaches the CN target every frame in fewer iterations than ADMM-PD uses.
  // (Not in less time: ADMM-PD's iterations are cheap, one back-solve with a constant matrix.)
  Scene p = s;
  p.solver.method = "pn";
  auto pn = test_support::make_simulation(p);
  for (int k = 0; k < 2; ++k) {
    CAPTURE(k);
    const FrameRecord r = pn->step();
    INFO(pn->last_summary().brief_report());
    MESSAGE("bunny5K stretch frame " << r.frame << " PN: " << pn->last_summary().brief_report());
    CHECK(r.converged);
    CHECK(r.iterations < admm_iterations[k]);
  }
}

TEST_CASE("2D grid scenes run with lbfgs-hi and gsdd") {
  for (const std::string method : {"lbfgs-hi", "gsdd"}) {
    for (const std::string script : {"bend", "stretch"}) {
      CAPTURE(method);
      CAPTURE(script);
      Scene s = test_support::grid_scene(script, method);
      s.time.frames = 3;
      auto sim = test_support::make_simulation(s);
      CHECK(sim->method() == method);
      for (int k = 0; k < 3; ++k) {
        const FrameRecord r = sim->step();
        INFO(sim->last_summary().brief_report());
        CHECK(r.converged);
      }
      if (method == "gsdd") CHECK(sim->element_subdomains().size() == sim->num_elements());
    }
  }
}

TEST_CASE("the 3D bunny runs with lbfgs-hi and gsdd to the CN target") {
  for (const std::string method : {"lbfgs-hi", "gsdd"}) {
    CAPTURE(method);
    Scene s;
    s.name = "test";
    s.mesh.path = (std::filesystem::path(DD_OPT_PROJECT_DATA_DIR) / "bunny5K.msh").string();
    s.mesh.dimension = 3;
    s.time.frames = 2;
    s.script.name = "stretch";
    s.solver.method = method;
    s.solver.subdomains = 4;
    auto sim = test_support::make_simulation(s);
    for (int k = 0; k < 2; ++k) {
      const FrameRecord r = sim->step();
      INFO(sim->last_summary().brief_report());
      MESSAGE("bunny5K stretch frame " << r.frame << ": " << sim->last_summary().brief_report());
      CHECK(r.converged);
    }
  }
}
