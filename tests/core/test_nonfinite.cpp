// Non-finite figures never count as converged: the solve bookkeeping shared by every solver
// (solve_book.hpp) ends a solve whose start energy, gradient, gradient norm or gradient target
// is not finite, or whose accepted point has a non-finite energy or gradient norm, with
// kNonFiniteValue and a message naming what was not finite.
#include "spring_net.hpp"

#include "dd_opt/solvers/registry.hpp"
#include "dd_opt/solvers/solve_book.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <string>

using namespace dd_opt;
using test_support::SpringNet;
using test_support::Springs;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Problem = ElementObjective<NodalQuadratic<2>, Springs>;

Problem make_net_problem(const SpringNet& net) { return Problem(net.num_nodes(), net.pull(1.0, 0.3, 0.2), net.springs); }

/// Every method of the registry on `obj` from `x0` with `stopping`.
void check_every_method(const Problem& obj, const SpringNet& net, const Vector& x0, const StoppingCriteria& stopping,
                        const std::string& expected_message) {
  const auto registry = MethodRegistry<Problem>::with_defaults();
  MethodContext<Problem> context;
  context.objective = &obj;
  context.options.stopping = stopping;
  context.incidence = incidence_of(obj.term<1>(), net.num_nodes());
  context.parts = PartCount{2, 0};
  Vector g;
  SparseMatrix H;
  obj.value_gradient_hessian(net.rest_positions, g, H);
  context.constant_matrix = H;
  for (const std::string& name : registry.names()) {
    CAPTURE(name);
    Vector x = x0;
    MethodContext<Problem> c = context;
    c.options = registry.default_options(name);  // each method from its own defaults
    c.options.stopping = stopping;
    if (registry.uses(name, "bcqn")) c.bcqn.blend_scale = 1.0;  // any positive scale: a spring net has no rest measure
    const SolverSummary s = registry.create(name, c)->solve(x);
    INFO(s.brief_report());
    CHECK(s.termination == TerminationType::kNonFiniteValue);
    CHECK_FALSE(s.converged());
    CHECK(s.iterations == 0);
    CHECK(s.message.find(expected_message) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("a non-finite gradient target ends every solver's solve as non-finite, not converged") {
  SpringNet net(5, 4);
  const Problem obj = make_net_problem(net);
  for (double target : {kInf, kNaN}) {
    CAPTURE(target);
    StoppingCriteria stopping;
    stopping.gradient_tolerance = target;
    check_every_method(obj, net, net.rest_positions, stopping, "the gradient target is not finite");
  }
  // A negative tolerance stays an option error.
  StoppingCriteria negative;
  negative.gradient_tolerance = -1.0;
  std::string error;
  CHECK_FALSE(negative.validate(&error));
  CHECK(error == "gradient_tolerance must be >= 0");
}

TEST_CASE("a start point whose energy overflows ends every solver's solve as non-finite") {
  SpringNet net(5, 4);
  const Problem obj = make_net_problem(net);
  Vector x0 = net.rest_positions;
  x0[3] = 1e300;  // a spring of length 1e300: ½k s² overflows
  StoppingCriteria stopping;
  stopping.gradient_tolerance = 1e-8;
  check_every_method(obj, net, x0, stopping, "the energy at the starting point is not finite");
}

TEST_CASE("SolveBook: the start, the gradient test and the callback refuse non-finite figures") {
  struct Scaled {  // energy c·½‖x‖², gradient c·x
    double c;
    Index num_dofs() const { return 4; }
    double value(const Vector& x) const { return 0.5 * c * x.squaredNorm(); }
    double value_gradient(const Vector& x, Vector& g) const {
      g = c * x;
      return value(x);
    }
  };
  StoppingCriteria stopping;
  stopping.gradient_tolerance = 1e-6;
  IterationCallback none;
  Vector g;
  double f;
  {  // an iteration whose gradient norm overflows ends the solve; the old test inf <= target was false
    SolveBook book("test", stopping, none, true);
    CHECK(book.start(Scaled{1.0}, Vector::Constant(4, 1e-200), g, f));
    IterationRecord rec;
    rec.iteration = 1;
    CHECK(book.record(rec, 1.0, kInf, 0.0));  // ended, not converged
    CHECK(book.summary.termination == TerminationType::kNonFiniteValue);
    CHECK(book.summary.message == "the gradient norm after iteration 1 is not finite (inf)");
    CHECK_FALSE(book.summary.converged());
  }
  {
    SolveBook book("test", stopping, none, true);
    CHECK(book.start(Scaled{1.0}, Vector::Constant(4, 1.0), g, f));
    IterationRecord rec;
    rec.iteration = 2;
    CHECK(book.record(rec, kNaN, 0.0, 0.0));  // a NaN energy with a zero gradient is not convergence
    CHECK(book.summary.termination == TerminationType::kNonFiniteValue);
    CHECK(book.summary.message == "the energy after iteration 2 is not finite (nan)");
  }
  {  // a start gradient whose entries are finite but whose norm overflows
    SolveBook book("test", stopping, none, true);
    Vector x = Vector::Constant(4, 1e308);
    struct Flat {  // energy 0, gradient x
      Index num_dofs() const { return 4; }
      double value(const Vector&) const { return 0.0; }
      double value_gradient(const Vector& x, Vector& g) const {
        g = x;
        return 0.0;
      }
    };
    CHECK_FALSE(book.start(Flat{}, x, g, f));
    CHECK(book.summary.termination == TerminationType::kNonFiniteValue);
    CHECK(book.summary.message == "the gradient norm at the starting point is not finite (inf)");
  }
  {  // the callback cannot turn a non-finite end into a success
    IterationCallback success = [](const IterationRecord&, const Vector&) { return CallbackResult::kStopSuccess; };
    SolveBook book("test", stopping, success, true);
    const Vector x = Vector::Constant(4, 1.0);
    CHECK(book.start(Scaled{1.0}, x, g, f));
    IterationRecord rec;
    rec.iteration = 1;
    book.record(rec, kInf, 1.0, 0.0);
    book.notify(rec, x);
    CHECK(book.summary.termination == TerminationType::kNonFiniteValue);
  }
}
