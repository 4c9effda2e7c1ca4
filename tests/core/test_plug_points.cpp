// The plug points as a user writes them: a direction strategy and an initial inverse Hessian of
// one's own (the examples of descent_loop.hpp and initial_inverse_hessian.hpp), and the backend
// seam: DOT's operator, the L-BFGS two-loop on it and GSDD do their per-subdomain loops, the
// merge and their reductions through the `SubdomainBackend` they are given. A backend that
// counts its calls (and otherwise is `SharedMemoryBackend`) must see every one of them, and the
// results must be bit-identical to the default backend's.

#include <doctest/doctest.h>

#include <atomic>
#include <memory>
#include <utility>

#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/solvers/gsdd.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/solvers/projected_newton.hpp"
#include "spring_net.hpp"

using namespace dd_opt;
using test_support::make_problem;
using test_support::SpringNet;

namespace {

struct BackendCalls {
  std::atomic<int> subdomain_loops{0}, subdomain_tasks{0}, range_loops{0}, merges{0}, dots{0};
};

/// SharedMemoryBackend with every call counted (the counters are shared by copies).
class CountingBackend {
 public:
  CountingBackend() : calls_(std::make_shared<BackendCalls>()) {}

  template <class F>
  void for_each_subdomain(Index count, F&& f) const {
    ++calls_->subdomain_loops;
    inner_.for_each_subdomain(count, [&](Index s) {
      ++calls_->subdomain_tasks;
      f(s);
    });
  }
  template <class F>
  void for_each_range(Index count, F&& f) const {
    ++calls_->range_loops;
    inner_.for_each_range(count, f);
  }
  bool owns(Index s) const { return inner_.owns(s); }
  void merge_sum(Vector& v) const {
    ++calls_->merges;
    inner_.merge_sum(v);
  }
  double sum(double local) const { return inner_.sum(local); }
  double min(double local) const { return inner_.min(local); }
  double dot(const Vector& a, const Vector& b) const {
    ++calls_->dots;
    return inner_.dot(a, b);
  }
  int num_ranks() const { return inner_.num_ranks(); }

  const BackendCalls& calls() const { return *calls_; }

 private:
  SharedMemoryBackend inner_;
  std::shared_ptr<BackendCalls> calls_;
};

static_assert(SubdomainBackend<CountingBackend>);
static_assert(!SubdomainBackend<int>);


/// A DOT operator with 4 subdomains on `backend`, decomposed on it too.
template <class P, class Backend>
DecomposedInverse<P, Backend> make_operator(const P& obj, const SpringNet& net, const Backend& backend,
                                            int overlap_layers) {
  const ElementIncidence inc = incidence_of(net.springs, net.num_nodes());
  Decomposition d = partition_into_subdomains(inc, DecompositionLayout::kOverlapping, PartCount{4}, 2,
                                              overlap_layers, MetisPartitioner(), backend);
  return DecomposedInverse<P, Backend>(obj, std::move(d), {}, backend);
}

/// The example of solvers/descent_loop.hpp.
struct SteepestDescent {
  template <class P>
  void begin(const P&, const Vector&, const Vector&, PhaseTimes&) {}
  template <class P>
  DirectionStatus direction(const P&, const Vector&, double, const Vector& g, Vector& p, PhaseTimes&) {
    p = -g;
    return {};
  }
  void accepted(const Vector&, const Vector&) {}
  bool restart() { return false; }
};

/// The example of initial_inverse/initial_inverse_hessian.hpp: H₀⁻¹ = diag(d)⁻¹.
struct DiagonalInverse {
  Vector d;
  template <class P>
  LinearSolverStatus prepare(const P&, const Vector&, PhaseTimes&) {
    return LinearSolverStatus::kSuccess;
  }
  void apply(const Vector& q, Vector& r, PhaseTimes&) { r = q.cwiseQuotient(d); }
  void update(const Vector&, const Vector&) {}
  std::string name() const { return "diagonal"; }
  const SparseMatrix* model_hessian() const { return nullptr; }
  int factorizations() const { return 0; }
};

using SpringObjective = decltype(make_problem(std::declval<const SpringNet&>()));
static_assert(DirectionStrategy<SteepestDescent, SpringObjective>);
static_assert(InitialInverseHessian<DiagonalInverse, SpringObjective>);
static_assert(InitialInverseHessian<DecomposedInverse<SpringObjective>, SpringObjective>);
static_assert(!InitialInverseHessian<SteepestDescent, SpringObjective>);
static_assert(!DirectionStrategy<DiagonalInverse, SpringObjective>);

}  // namespace

TEST_CASE("a user-written direction strategy (steepest descent) runs in the shared loop and lowers the energy") {
  SpringNet net(6, 5);
  const auto obj = make_problem(net);
  SteepestDescent strategy;
  SolverOptions options;
  options.stopping.max_iterations = 50;
  Vector x = net.rest_positions;
  const SolverSummary s = run_descent_loop(obj, x, strategy, options, "steepest-descent");
  CHECK(s.solver == "steepest-descent");
  CHECK(s.iterations == 50);
  CHECK(s.final_energy < s.initial_energy);
  for (size_t k = 1; k < s.records.size(); ++k) CHECK(s.records[k].energy <= s.records[k - 1].energy);
}

TEST_CASE("a user-written initial inverse (the Hessian's diagonal) plugs into L-BFGS and converges to PN's minimum") {
  SpringNet net(8, 6);
  const auto obj = make_problem(net);
  Vector x = net.rest_positions, g;
  SparseMatrix H;
  obj.value_gradient_hessian(x, g, H);
  DiagonalInverse op{H.diagonal()};
  LbfgsOptions options;
  options.stopping.gradient_tolerance = 1e-9;
  const SolverSummary s = solve_lbfgs(obj, x, op, options);
  REQUIRE(s.converged());
  CHECK(s.solver == "L-BFGS(diagonal)");
  Vector x_pn = net.rest_positions;
  ProjectedNewtonOptions pn;
  pn.stopping.gradient_tolerance = 1e-11;
  REQUIRE(solve_projected_newton(obj, x_pn, pn).converged());
  CHECK((x - x_pn).cwiseAbs().maxCoeff() < 1e-6);
}

TEST_CASE("DOT and its L-BFGS loop run every subdomain loop, merge and inner product on the given backend") {
  SpringNet net(14, 10);
  const auto obj = make_problem(net);
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-8;

  const CountingBackend counting;
  auto counted = make_operator(obj, net, counting, 1);
  const BackendCalls& calls = counting.calls();
  // The set-up: growing the overlap and extracting the subdomain patterns, one loop each.
  CHECK(calls.subdomain_loops == 2);
  CHECK(calls.subdomain_tasks == 2 * 4);

  Vector x_counted = net.rest_positions;
  const SolverSummary s_counted = solve_lbfgs(obj, x_counted, counted, options, "DOT");
  REQUIRE(s_counted.termination == TerminationType::kConverged);
  REQUIRE(s_counted.iterations > 3);

  auto plain = make_operator(obj, net, SharedMemoryBackend{}, 1);
  Vector x_plain = net.rest_positions;
  const SolverSummary s_plain = solve_lbfgs(obj, x_plain, plain, options, "DOT");
  CHECK(s_plain.iterations == s_counted.iterations);
  CHECK(x_plain == x_counted);  // bit for bit

  // One refresh (factorizations) and one back-solve round per direction, each merged once; a
  // direction is computed once per iteration, or twice after a restart of the history.
  const int directions = calls.range_loops;
  CHECK(directions >= s_counted.iterations);
  CHECK(directions <= 2 * s_counted.iterations);
  CHECK(calls.merges == directions);
  CHECK(calls.subdomain_loops == 2 + 1 + directions);
  CHECK(calls.subdomain_tasks == 4 * (2 + 1 + directions));
  // Per iteration at least gᵀp, pᵀBp (the first step's model) and sᵀy, yᵀy (the curvature
  // guard), plus two per stored pair in each two-loop.
  CHECK(calls.dots >= 4 * s_counted.iterations);
}

TEST_CASE("GSDD's sweep takes its gradient norms from the operator's backend") {
  SpringNet net(10, 8);
  const auto obj = make_problem(net);
  const CountingBackend counting;
  auto op = make_operator(obj, net, counting, 0);
  GsddOptions options;
  options.stopping.max_iterations = 5;
  Vector x = net.rest_positions;
  const SolverSummary s = solve_gsdd(obj, x, op, options);
  REQUIRE(s.iterations >= 1);
  // Two per sweep (before and after); the refresh's factorizations as one subdomain loop.
  CHECK(counting.calls().dots == 2 * s.iterations);
  CHECK(counting.calls().subdomain_loops == 1 + 1);  // the patterns at construction, one refresh
}
