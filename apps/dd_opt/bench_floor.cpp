#include "bench_floor.hpp"

#include <algorithm>

namespace dd_opt::cli {

std::optional<IterationTraffic> iteration_traffic(const nlohmann::json& summary) {
  if (!summary.contains("solver_options") || !summary["solver_options"].contains("history")) return std::nullopt;
  const nlohmann::json& options = summary["solver_options"];
  const nlohmann::json& mesh = summary.at("mesh");
  const double nodes = mesh.at("nodes").get<double>();
  const double n = nodes * mesh.at("dimension").get<double>();  // DOFs
  const double element_bytes = mesh.at("elements").get<double>() * mesh.at("element_data_bytes").get<double>();
  const double hessian_entries = mesh.at("hessian_entries").get<double>();
  const long long pairs = options.at("history").get<long long>();
  const bool model_step = options.value("initial_step", std::string()) == "quadratic_model";

  IterationTraffic t;
  double iterations = 0, factor_entries_max = 0;
  for (const auto& f : summary.at("frames")) {
    const long long its = f.at("iterations").get<long long>();
    const auto& e = f.at("evaluations");
    const double values = e.at("value").get<double>(), gradients = e.at("gradient").get<double>();
    const double factor_entries = f.at("factor_entries").get<double>();
    iterations += static_cast<double>(its);
    t.evaluations += values + gradients;
    t.elements += (values + gradients) * element_bytes;
    t.vectors += values * 8.0 * (2 * n + nodes) + gradients * 8.0 * (3 * n + nodes);
    t.factors += static_cast<double>(its) * 16.0 * factor_entries;
    if (model_step) t.model += static_cast<double>(its) * 12.0 * hessian_entries;
    // Iteration i (1-based) of a solve holds min(pairs, i − 1) pairs: the history starts empty.
    for (long long i = 1; i <= its; ++i) t.history += 32.0 * n * static_cast<double>(std::min(pairs, i - 1));
    factor_entries_max = std::max(factor_entries_max, factor_entries);
  }
  if (iterations <= 0) return std::nullopt;
  for (double* v : {&t.elements, &t.vectors, &t.factors, &t.model, &t.history, &t.evaluations}) *v /= iterations;
  t.working_set = element_bytes + 8.0 * (3 * n + nodes) + 8.0 * factor_entries_max +
                  (model_step ? 12.0 * hessian_entries : 0.0) + 16.0 * n * static_cast<double>(pairs);
  return t;
}

}  // namespace dd_opt::cli
