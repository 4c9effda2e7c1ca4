// The memory floor of `dd_opt bench` (apps/dd_opt/bench_floor.hpp): the bytes it counts for a
// summary whose figures are chosen by hand, which methods get one, and the bandwidth probe
// (bench/memory_bandwidth.hpp) it divides by.
#include "bench_floor.hpp"
#include "memory_bandwidth.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

using dd_opt::cli::iteration_traffic;

namespace {

/// One frame of 3 iterations on 10 nodes in 3D (30 DOFs), 20 elements of 96 bytes, a Hessian
/// of 500 lower entries, factors of 1000 entries, history 2.
nlohmann::json hand_made_summary() {
  return nlohmann::json::parse(R"({
    "mesh": {"nodes": 10, "dimension": 3, "elements": 20, "element_data_bytes": 96, "hessian_entries": 500},
    "solver_options": {"history": 2, "initial_step": "quadratic_model"},
    "frames": [{"iterations": 3, "evaluations": {"value": 1, "gradient": 4, "hessian": 1}, "factor_entries": 1000}]
  })");
}

}  // namespace

TEST_CASE("the memory floor counts each array an L-BFGS iteration must stream, per iteration") {
  const auto t = iteration_traffic(hand_made_summary());
  REQUIRE(t.has_value());
  CHECK(t->evaluations == doctest::Approx(5.0 / 3));
  CHECK(t->elements == doctest::Approx(5 * 20 * 96 / 3.0));
  // Energy only: x and x̃ (30 each) and the 10 masses; with a gradient also g (30), 8 bytes each.
  CHECK(t->vectors == doctest::Approx((1 * 8 * 70 + 4 * 8 * 100) / 3.0));
  CHECK(t->factors == doctest::Approx(16 * 1000));
  CHECK(t->model == doctest::Approx(12 * 500));
  // Iterations 1, 2, 3 hold 0, 1, 2 pairs; each pair's s and y are read twice.
  CHECK(t->history == doctest::Approx(32 * 30 * (0 + 1 + 2) / 3.0));
  CHECK(t->total() == doctest::Approx(t->elements + t->vectors + t->factors + t->model + t->history));
  CHECK(t->working_set == doctest::Approx(20 * 96 + 8 * 100 + 8 * 1000 + 12 * 500 + 16 * 30 * 2));

  nlohmann::json unit_step = hand_made_summary();
  unit_step["solver_options"]["initial_step"] = "unit";
  CHECK(iteration_traffic(unit_step)->model == 0.0);
}

TEST_CASE("the memory floor is for L-BFGS runs with iterations only, and names a missing field") {
  nlohmann::json newton = hand_made_summary();
  newton["solver_options"].erase("history");
  CHECK_FALSE(iteration_traffic(newton).has_value());
  nlohmann::json idle = hand_made_summary();
  idle["frames"][0]["iterations"] = 0;
  CHECK_FALSE(iteration_traffic(idle).has_value());
  nlohmann::json old = hand_made_summary();
  old["frames"][0].erase("evaluations");  // a summary.json written before the counts existed
  CHECK_THROWS_WITH(iteration_traffic(old), doctest::Contains("evaluations"));
}

TEST_CASE("the bandwidth probe measures a finite positive rate and refuses impossible settings by name") {
  using namespace dd_opt::bench;
  BandwidthProbeOptions o;
  o.threads = 2;
  o.rounds = 2;
  o.min_round_s = 0.002;
  for (BandwidthKernel k : {BandwidthKernel::kRead, BandwidthKernel::kCopy, BandwidthKernel::kTriad}) {
    const double gb_s = measure_bandwidth(k, std::size_t{1} << 20, o);
    CHECK(std::isfinite(gb_s));
    CHECK(gb_s > 0.0);
  }
  CHECK_THROWS_WITH_AS(measure_bandwidth(BandwidthKernel::kRead, 0, o), doctest::Contains("working set"),
                       std::invalid_argument);
  o.threads = 0;
  CHECK_THROWS_WITH_AS(measure_bandwidth(BandwidthKernel::kRead, 1024, o), doctest::Contains("threads"),
                       std::invalid_argument);
  o.threads = 1;
  o.rounds = 0;
  CHECK_THROWS_WITH_AS(measure_bandwidth(BandwidthKernel::kRead, 1024, o), doctest::Contains("rounds"),
                       std::invalid_argument);
  o.rounds = 1;
  o.min_round_s = -1.0;
  CHECK_THROWS_WITH_AS(measure_bandwidth(BandwidthKernel::kRead, 1024, o), doctest::Contains("min_round_s"),
                       std::invalid_argument);
}
