#pragma once
// The memory floor of an L-BFGS iteration of a `dd_opt simulate` run: the bytes its iterations
// cannot avoid moving, from the run's summary.json, and the time those take at the bandwidth
// this machine reaches over the iteration's working set (bench/memory_bandwidth.hpp).

#include <nlohmann/json.hpp>

#include <optional>

namespace dd_opt::cli {

/// Bytes per iteration, averaged over a run's iterations. Each array an iteration must read or
/// write is counted once per pass over it; whatever stays in registers or a cache between
/// passes (the two-loop's q and r, the per-element locals) is not counted, so this is a lower
/// bound on the traffic of any implementation of the same iterations.
struct IterationTraffic {
  double elements = 0;     ///< per-element data (stencil, D_m⁻¹, rest measure) read by every evaluation
  double vectors = 0;      ///< every evaluation reads x, x̃ and the masses; one with a gradient writes it
  double factors = 0;      ///< the direction's back-solves read each factor entry twice (8 B each)
  double model = 0;        ///< the quadratic-model first step multiplies by the lagged Hessian (12 B per entry)
  double history = 0;      ///< the two-loop reads each held pair's s and y twice
  double working_set = 0;  ///< bytes of all of these arrays together: the memory level they stream from
  double evaluations = 0;  ///< objective evaluations per iteration (energy only, or with a gradient)
  double total() const { return elements + vectors + factors + model + history; }
};

/// The traffic of the run whose summary.json is `summary`, for a method whose iterations are
/// L-BFGS ones (its solver options have a `history`); nullopt for others (PN, ADMM) or a run
/// without iterations. Excludes the Hessian evaluations and factorizations of refreshes. Two
/// counts read the options rather than the iterations: the model product is counted when they
/// ask for the quadratic-model step (DOT's default, on operators that all have a lagged
/// Hessian), and the history as if no restart dropped it (a restart overstates the history
/// bytes of the iterations after it until the history is full again).
/// @throws nlohmann::json::exception when a field it needs is missing or mistyped.
std::optional<IterationTraffic> iteration_traffic(const nlohmann::json& summary);

}  // namespace dd_opt::cli
