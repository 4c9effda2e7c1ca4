// Fuzzes the checkpoint reader of the elastodynamics simulations (as Simulation::load_checkpoint
// calls it: 4 nodes in 3D and 3 nodes in 2D, scenes of 10 frames). Every rejection must be a
// std::runtime_error.
#include "fuzz_support.hpp"

#include "checkpoint.hpp"

#include <stdexcept>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dd_opt::elastodynamics::detail;
  const std::string_view bytes = dd_opt::fuzz::as_text(data, size);
  for (auto [nodes, dim] : {std::pair{4, 3}, std::pair{3, 2}}) {
    try {
      (void)parse_checkpoint(bytes, "fuzz.ckpt", nodes, dim, 10);
    } catch (const std::runtime_error&) {
    }
  }
  return 0;
}
