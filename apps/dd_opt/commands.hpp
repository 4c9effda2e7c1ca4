#pragma once
// Subcommands of the dd_opt tool.
#include "dd_opt/solvers/bcqn_settings.hpp"

#include <CLI/CLI.hpp>

#include <stdexcept>
#include <string>

namespace dd_opt::cli {
/// Registers `simulate` and `demo` on `app`.
void add_simulate_commands(CLI::App& app);
/// Registers `bench`.
void add_bench_command(CLI::App& app);
/// Registers `deform`.
void add_deform_command(CLI::App& app);
/// Registers `uv`.
void add_uv_command(CLI::App& app);

/// "a, b, c": the method names a problem reports (its registry's), for help texts.
template <class Names>
std::string join_names(const Names& names) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

/// BCQN's two ablation switches, on the distortion commands (`uv`, `deform`).
inline void add_bcqn_options(CLI::App& cmd, std::string& cure, std::string& blend) {
  cmd.add_option("--bcqn-cure", cure, "bcqn: the barrier-aware cure of directions, on (default) or off");
  cmd.add_option("--bcqn-blend", blend,
                 "bcqn: secant pairs blended toward the proxy adaptively (default), never (lbfgs: Laplacian-initialized "
                 "L-BFGS) or fully (sobolev: Sobolev gradient descent)");
}
inline bool parse_bcqn_cure(const std::string& value) {
  if (value != "on" && value != "off") throw std::invalid_argument("--bcqn-cure must be on or off, got \"" + value + "\"");
  return value == "on";
}
inline BcqnBlend parse_bcqn_blend(const std::string& value) {
  if (auto b = bcqn_blend_from_string(value)) return *b;
  throw std::invalid_argument("--bcqn-blend must be adaptive, lbfgs or sobolev, got \"" + value + "\"");
}
}  // namespace dd_opt::cli
