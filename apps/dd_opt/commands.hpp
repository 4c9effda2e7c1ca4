#pragma once
// Subcommands of the dd_opt tool.
#include <CLI/CLI.hpp>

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
}  // namespace dd_opt::cli
