#pragma once
// Subcommands of the dd_opt tool.
#include <CLI/CLI.hpp>

namespace dd_opt::cli {
/// Registers `simulate` and `demo` on `app`.
void add_simulate_commands(CLI::App& app);
/// Registers `bench`.
void add_bench_command(CLI::App& app);
/// Registers `deform`.
void add_deform_command(CLI::App& app);
/// Registers `uv`.
void add_uv_command(CLI::App& app);
}  // namespace dd_opt::cli
