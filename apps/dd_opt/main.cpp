// dd_opt: command-line front end of the dd_opt library and its problems.
#include "commands.hpp"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  CLI::App app{"dd_opt: domain-decomposed quasi-Newton optimization on meshes"};
  app.require_subcommand(1);
  dd_opt::cli::add_simulate_commands(app);
  dd_opt::cli::add_bench_command(app);
  dd_opt::cli::add_deform_command(app);
  dd_opt::cli::add_uv_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dd_opt: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
