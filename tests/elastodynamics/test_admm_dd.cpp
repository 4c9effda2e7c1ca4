// ADMM-DD (problems/elastodynamics/admm_dd.hpp): its interface weights, its one-subdomain limit,
// scenes through the simulation, determinism and input checks.
#include <doctest/doctest.h>

#include "scene_fixtures.hpp"

#include "dd_opt/decomposition/decomposition.hpp"
#include "dd_opt/decomposition/partitioner.hpp"
#include "dd_opt/elastodynamics/masses.hpp"
#include "dd_opt/elastodynamics/admm_dd.hpp"
#include "dd_opt/elastodynamics/simulate.hpp"
#include "dd_opt/elastodynamics/simulation.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "dd_opt/solvers/projected_newton.hpp"

#include <tbb/global_control.h>

using namespace dd_opt;
using namespace dd_opt::elastodynamics;

namespace {

using Model = isotropic::FixedCorotational;
using Objective2 = TimeStepObjective<Model, 2>;

/// One strongly stretched time step of a 2D grid (left column fixed), built directly.
struct GridStep {
  GridMesh grid = make_grid_mesh(200, 1.0);
  Index n = static_cast<Index>(grid.nodes.rows());
  Eigen::VectorXd masses = lumped_masses(grid.nodes, grid.triangles, 1.0);
  Eigen::VectorXd x0;
  std::unique_ptr<Objective2> objective;

  GridStep() {
    const isotropic::LameParameters lame = isotropic::lame_from_young_poisson(100.0, 0.4);
    const double h = 0.025;
    Eigen::VectorXd x_tilde(2 * n);
    for (Index v = 0; v < n; ++v) {
      x_tilde[2 * v] = 1.3 * grid.nodes(v, 0) + 0.1 * grid.nodes(v, 1) * grid.nodes(v, 1);
      x_tilde[2 * v + 1] = grid.nodes(v, 1) - 0.05;
    }
    std::vector<std::uint8_t> fixed(2 * n, 0);
    x0 = x_tilde;
    for (Index v : grid.left_column()) {
      fixed[2 * v] = fixed[2 * v + 1] = 1;
      x0[2 * v] = grid.nodes(v, 0);
      x0[2 * v + 1] = grid.nodes(v, 1);
    }
    objective = std::make_unique<Objective2>(
        n, NodalQuadratic<2>(std::vector<double>(masses.data(), masses.data() + n), x_tilde),
        isotropic::SimplexEnergy<Model, 2>(grid.nodes, grid.triangles, Model{lame.mu, lame.lambda}));
    objective->set_weight(1, h * h);
    objective->set_fixed_dofs(fixed);
  }

  Decomposition decomposition(Index parts) const {
    const ElementIncidence inc = incidence_of(objective->term<1>(), n);
    return Decomposition::overlapping(inc, MetisPartitioner().partition_elements(inc, parts), parts, 2);
  }
  /// Partial masses from each subdomain's own triangles.
  std::vector<Vector> local_masses(const Decomposition& dec) const {
    std::vector<Vector> out;
    for (const Subdomain& sd : dec.subdomains) {
      Eigen::MatrixXi own(static_cast<Eigen::Index>(sd.elements.size()), 3);
      for (size_t k = 0; k < sd.elements.size(); ++k) own.row(static_cast<Eigen::Index>(k)) = grid.triangles.row(sd.elements[k]);
      const Eigen::VectorXd m = lumped_masses(grid.nodes, own, 1.0);
      Vector local(static_cast<Eigen::Index>(sd.nodes.size()));
      for (size_t k = 0; k < sd.nodes.size(); ++k) local[static_cast<Eigen::Index>(k)] = m[sd.nodes[k]];
      out.push_back(local);
    }
    return out;
  }
};

Scene admm_dd_grid_scene(const std::string& script) {
  Scene s = test_support::grid_scene(script, "admm-dd");
  s.time.frames = 3;
  s.solver.max_iterations = 1000;
  return s;
}

}  // namespace

TEST_CASE("ADMM-DD's weights: H_i^local + K_i is DOT's subdomain matrix, K_i is PSD and lives on the interface") {
  GridStep step;
  const Decomposition dec = step.decomposition(3);
  REQUIRE(dec.num_interface_nodes() > 0);
  AdmmDd<Model, 2> admm(*step.objective, dec, step.local_masses(dec));
  // A deformed state away from the rest shape.
  Eigen::VectorXd x = step.x0;
  for (Index v = 0; v < step.n; ++v)
    if (!step.objective->fixed_dofs()[2 * v]) x[2 * v + 1] += 0.05 * std::sin(3.0 * step.grid.nodes(v, 0));
  PhaseTimes t;
  REQUIRE(admm.refresh_weights(x, t) == LinearSolverStatus::kSuccess);
  SparseMatrix H;
  Vector g;
  step.objective->value_gradient_hessian(x, g, H);
  SubdomainMatrices reference(step.objective->hessian_pattern(), dec);
  reference.gather_all(H);
  for (Index s = 0; s < dec.num_subdomains(); ++s) {
    CAPTURE(s);
    const SparseMatrix K = admm.interface_weight(s);
    const SparseMatrix Hl = admm.local_hessian(s, x);
    const Eigen::MatrixXd Hi = Eigen::MatrixXd(reference.matrix(s));
    const Eigen::MatrixXd sum = Eigen::MatrixXd(Hl) + Eigen::MatrixXd(K);
    CHECK((sum - Hi).cwiseAbs().maxCoeff() <= 1e-12 * Hi.cwiseAbs().maxCoeff());
    const Subdomain& sd = dec.subdomains[s];
    const Eigen::MatrixXd Kd = Eigen::MatrixXd(K).selfadjointView<Eigen::Lower>();
    double off_interface = 0.0, on_interface = 0.0;
    for (Index i = 0; i < Kd.rows(); ++i)
      for (Index j = 0; j < Kd.cols(); ++j) {
        const bool interface = dec.multiplicity[sd.nodes[i / 2]] > 1 && dec.multiplicity[sd.nodes[j / 2]] > 1 &&
                               !step.objective->fixed_dofs()[sd.dofs[i]] && !step.objective->fixed_dofs()[sd.dofs[j]];
        (interface ? on_interface : off_interface) += std::abs(Kd(i, j));
      }
    CHECK(off_interface == 0.0);
    CHECK(on_interface > 0.0);
    const Eigen::VectorXd eig = dd_opt::symmetric_eigen(Kd, false).values;
    CHECK(eig.minCoeff() >= -1e-12 * eig.maxCoeff());
  }
}

TEST_CASE("ADMM-DD with one subdomain is local Newton on the whole problem and reaches PN's minimum") {
  GridStep step;
  Eigen::VectorXd x_pn = step.x0;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-11;
  REQUIRE(solve_projected_newton(*step.objective, x_pn, pn).converged());
  const Decomposition dec = step.decomposition(1);
  CHECK(dec.num_interface_nodes() == 0);
  AdmmDdOptions o;
  o.stopping.gradient_tolerance = 1e-10;
  o.stopping.max_iterations = 200;
  AdmmDd<Model, 2> admm(*step.objective, dec, step.local_masses(dec), o);
  Eigen::VectorXd x = step.x0;
  const SolverSummary s = admm.solve(x);
  INFO(s.brief_report());
  CHECK(s.converged());
  CHECK(s.solver == "admm-dd");
  CHECK(static_cast<int>(s.records.size()) == s.iterations + 1);
  CHECK(s.iterations < 200);
  for (Index i = 0; i < x.size(); ++i)
    if (step.objective->fixed_dofs()[i]) CHECK(x[i] == step.x0[i]);
  CHECK((x - x_pn).cwiseAbs().maxCoeff() < 1e-8);
  CHECK(std::abs(s.final_energy - step.objective->value(x_pn)) <= 1e-10 * std::abs(s.final_energy));
}

TEST_CASE("ADMM-DD with several subdomains converges to PN's minimum") {
  GridStep step;
  Eigen::VectorXd x_pn = step.x0;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-11;
  REQUIRE(solve_projected_newton(*step.objective, x_pn, pn).converged());
  const double displacement = (x_pn - step.x0).cwiseAbs().maxCoeff();
  const Decomposition dec = step.decomposition(4);
  AdmmDdOptions o;
  o.stopping.gradient_tolerance = 1e-9;
  o.stopping.max_iterations = 1000;
  AdmmDd<Model, 2> admm(*step.objective, dec, step.local_masses(dec), o);
  Eigen::VectorXd x = step.x0;
  const SolverSummary s = admm.solve(x);
  const double error = (x - x_pn).cwiseAbs().maxCoeff();
  MESSAGE("stretched 2D grid, 4 subdomains: " << s.brief_report() << "; position error " << error
                                              << " (displacement " << displacement << ")");
  // (Measured: 112 ADMM iterations to |g| 8.9e-10, position error 7.8e-9 of a 0.106 displacement.)
  CHECK(s.converged());
  CHECK(s.iterations < 500);
  CHECK(x.allFinite());
  CHECK(error < 1e-6 * displacement);
  for (Index i = 0; i < x.size(); ++i)
    if (step.objective->fixed_dofs()[i]) CHECK(x[i] == step.x0[i]);
  // Local refactorizations every 20 iterations, plus one consensus factorization per refresh
  // (at the start, the weights being new, and at the end).
  const int local = (s.iterations + 19) / 20 * 4;
  CHECK(s.factorizations == local + 2);
  // The summary records the options the solve ran with.
  CHECK(s.options == o.record());
  REQUIRE(s.options.get<long long>("stopping.max_iterations") != nullptr);
  CHECK(*s.options.get<long long>("stopping.max_iterations") == 1000);
  REQUIRE(s.options.get<std::string>("weight_refresh") != nullptr);
  CHECK(*s.options.get<std::string>("weight_refresh") == "end_of_solve");
}

TEST_CASE("ADMM-DD runs 2D grid scenes through the simulation to the CN target") {
  for (const std::string script : {"stretch", "bend", "hang"}) {
    CAPTURE(script);
    auto sim = test_support::make_simulation(admm_dd_grid_scene(script));
    CHECK(sim->method() == "admm-dd");
    CHECK(sim->element_subdomains().size() == static_cast<size_t>(sim->num_elements()));
    for (int k = 0; k < 3; ++k) {
      const FrameRecord r = sim->step();
      const SolverSummary& sum = sim->last_summary();
      INFO(sum.brief_report());
      CHECK(sum.solver == "admm-dd");
      CHECK(r.converged);
      CHECK(r.iterations >= 1);
      REQUIRE(static_cast<int>(sum.records.size()) == sum.iterations + 1);
      CHECK(sum.records.back().gradient_norm == sum.final_gradient_norm);
      CHECK(sim->positions().allFinite());
    }
  }
}

TEST_CASE("ADMM-DD is deterministic for a given scene, for 1 and 2 threads") {
  auto run = [](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    Scene s = admm_dd_grid_scene("bend");
    s.solver.subdomains = 4;
    auto sim = test_support::make_simulation(s);
    std::vector<int> iterations;
    for (int k = 0; k < 2; ++k) iterations.push_back(sim->step().iterations);
    return std::make_pair(Eigen::MatrixXd(sim->positions()), iterations);
  };
  const auto a = run(2), b = run(2), c = run(1);
  CHECK(a.second == b.second);
  CHECK((a.first - b.first).cwiseAbs().maxCoeff() == 0.0);
  CHECK(a.second == c.second);
  CHECK((a.first - c.first).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("ADMM-DD rejects bad options and inputs with clear errors") {
  std::string error;
  AdmmDdOptions o;
  CHECK(o.validate(&error));
  o.relaxation = 2.0;
  CHECK_FALSE(o.validate(&error));
  CHECK(error == "relaxation must be in (0, 2)");
  o = {};
  o.local_refactor_interval = 0;
  CHECK_FALSE(o.validate(&error));
  CHECK(error == "local_refactor_interval must be >= 1");
  o = {};
  o.max_local_halvings = 0;
  CHECK_FALSE(o.validate(&error));
  o = {};
  o.stopping.max_iterations = -1;
  CHECK_FALSE(o.validate(&error));

  GridStep step;
  const Decomposition dec = step.decomposition(3);
  using Admm = AdmmDd<Model, 2>;
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  AdmmDdOptions bad;
  bad.relaxation = 0.0;
  CHECK(message([&] { Admm(*step.objective, dec, step.local_masses(dec), bad); }) ==
        "ADMM-DD: relaxation must be in (0, 2)");
  std::vector<Vector> masses = step.local_masses(dec);
  masses[0] *= 2.0;
  CHECK(message([&] { Admm(*step.objective, dec, masses, {}); }).find("sum to") != std::string::npos);
  masses.pop_back();
  CHECK(message([&] { Admm(*step.objective, dec, masses, {}); }).find("local mass vectors") != std::string::npos);
  Decomposition wrong = dec;
  wrong.subdomains[0].elements.push_back(wrong.subdomains[1].elements.front());
  CHECK(message([&] { Admm(*step.objective, wrong, step.local_masses(dec), {}); }).find("in two subdomains") !=
        std::string::npos);
  Decomposition none = dec;
  none.subdomains.clear();
  CHECK(message([&] { Admm(*step.objective, none, {}, {}); }).find("no subdomains") != std::string::npos);
  CHECK_THROWS_AS(Decomposition::overlapping(incidence_of(step.objective->term<1>(), step.n),
                                             std::vector<Index>(step.objective->term<1>().num_elements(), 0), 0, 2),
                  std::invalid_argument);
  // Invalid stopping options at solve time: reported, nothing run, x untouched.
  Admm admm(*step.objective, dec, step.local_masses(dec));
  StoppingCriteria stop;
  stop.gradient_tolerance = -1.0;
  admm.set_stopping(stop);
  Eigen::VectorXd x = step.x0;
  const SolverSummary s = admm.solve(x);
  CHECK(s.termination == TerminationType::kInvalidOptions);
  CHECK(s.message == "gradient_tolerance must be >= 0");
  CHECK(x == step.x0);
  // A scene asking for fewer than one subdomain does not validate.
  Scene scene = admm_dd_grid_scene("stretch");
  scene.solver.subdomains = 0;
  CHECK_THROWS_AS(test_support::make_simulation(scene), SceneError);
}
